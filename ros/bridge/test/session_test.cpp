// A planner session driven through the facade's hooks, with the simulator's renderer behind them
// as the robot: it must run the very trial `fruitcover run` runs in-process (same motions, same
// camera poses), so that whatever differs over ROS is the transport's, not the bridge's.

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/ros_bridge/convert.hpp"
#include "fruitcover/ros_bridge/session.hpp"
#include "fruitcover/scene/scenarios.hpp"
#include "fruitcover/renderer/renderer.hpp"
#include "fruitcover/sim/trial.hpp"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

namespace fruitcover::ros_bridge {
namespace {

// The simulated robot as a ROS driver would present it: trajectories jump to their end, images
// come as messages.
struct RenderedRobot {
  RenderedRobot(const scene::Scene& scene, const robot::RobotModel& robot_model)
      : model(robot_model), renderer(scene, scene::extractGroundTruth(scene), {}), q(robot_model.base().start) {}

  RobotHooks hooks() {
    RobotHooks h;
    h.execute = [this](const JointTrajectoryMsg& trajectory) {
      const std::vector<double>& end = trajectory.points.back().positions;
      q = Eigen::Map<const Eigen::VectorXd>(end.data(), static_cast<Eigen::Index>(end.size()));
      ++motions;
      return std::string();
    };
    h.joint_state = [this] {
      // As a driver publishes it: its own joint order (reversed here), the bridge reorders by name.
      JointStateMsg state{defaultJointNames(model), std::vector<double>(q.data(), q.data() + q.size())};
      std::reverse(state.names.begin(), state.names.end());
      std::reverse(state.positions.begin(), state.positions.end());
      return state;
    };
    h.observe = [this] { return rgbdMessageFrom(renderer.renderRgbd(model.cameraPose(q), observations++).frame); };
    h.observe_array = [this]() -> std::optional<ArrayMsg> {
      const sensor::ArrayImages images = renderer.renderArray(model.cameraPose(q));
      ArrayMsg array;
      for (std::size_t i = 0; i < array.color.size(); ++i) array.color[i] = colorImageFrom(images.color[i]);
      array.world_from_center_optical = transformFrom(model.cameraPose(q) * opticalFromBody().inverse());
      return array;
    };
    return h;
  }

  robot::RobotModel model;
  sensor::Renderer renderer;
  robot::Configuration q;
  std::uint64_t observations = 0;
  int motions = 0;
};

TEST(PlannerSession, RunsTheSameTrialAsTheSimulatorThroughItsHooks) {
  const scene::Scene scene = scene::builtInScenario("paper-1");
  sim::TrialConfig config;
  config.trial.planner = "combined";
  config.trial.seed = 3;
  config.trial.budget = 15.0;
  const sim::TrialConfig resolved = sim::resolveTrialConfig(scene, config);
  const sim::TrialResult trial = sim::runTrial(scene, resolved);

  const std::filesystem::path file = std::filesystem::temp_directory_path() / "fruitcover_session_test.yaml";
  writeFileAtomic(file, sim::trialConfigYaml(resolved));  // a trial's config.yaml, scene section and all
  const robot::RobotModel model(robot::UrParams::ur5(), robot::BaseConfig::staticPole());
  RenderedRobot robot(scene, model);
  SessionOptions options;
  options.config_file = file.string();
  options.structure_scenario = "paper-1";
  options.world_from_base_link = transformFrom(model.base().world_from_base_link);
  PlannerSession session(options, robot.hooks());
  EXPECT_EQ(session.jointNames().front(), "shoulder_pan_joint");
  session.start();
  std::vector<Pose> cameras;
  int idle = 0;
  while (!session.finished() && idle < resolved.trial.max_idle_steps) {
    const StepMsg step = session.step();
    idle = step.moved ? 0 : idle + 1;
    if (step.moved) cameras.push_back(poseFrom(step.camera_optical, "step") * opticalFromBody());
  }
  ASSERT_EQ(cameras.size() + 1, trial.rows.size());  // row 0 is the start view
  ASSERT_GE(cameras.size(), 3U);
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    // The images cross the facade unchanged and poses within rounding of the quaternions.
    EXPECT_TRUE(cameras[i].isApprox(trial.rows[i + 1].camera, 1e-9)) << "motion " << i + 1;
  }
  EXPECT_NEAR(session.planDuration(), trial.rows.back().plan_duration_s, 1e-9);
  EXPECT_FALSE(session.fruits().empty());
  EXPECT_FALSE(session.mapCloud().empty());
  std::filesystem::remove(file);
}

// A session on paper-1 with a sampling region, for the tests below.
SessionOptions paperSession(const robot::RobotModel& model, const std::vector<std::string>& extra = {}) {
  const sim::TrialConfig resolved = sim::resolveTrialConfig(scene::builtInScenario("paper-1"), sim::TrialConfig{});
  SessionOptions options;
  const Aabb& region = *resolved.planner.global.sampling_region;
  options.overrides = {fmt::format("global_planner.sampling_region=[{}, {}, {}, {}, {}, {}]", region.min.x(), region.min.y(),
                                   region.min.z(), region.max.x(), region.max.y(), region.max.z()),
                       "trial.planner=global"};
  options.overrides.insert(options.overrides.end(), extra.begin(), extra.end());
  options.structure_scenario = "paper-1";
  options.world_from_base_link = transformFrom(model.base().world_from_base_link);
  return options;
}

// The row planner plans along a rail: a session on an arm without one is refused by name.
TEST(PlannerSession, TheRowPlannerNeedsARail) {
  const robot::RobotModel model(robot::UrParams::ur5(), robot::BaseConfig::staticPole());
  RenderedRobot robot(scene::builtInScenario("paper-1"), model);
  try {
    PlannerSession session(paperSession(model, {"trial.planner=row"}), robot.hooks());
    FAIL() << "a row planner session on a static pole was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("robot.base: the row planner plans along a rail"), std::string::npos) << e.what();
  }
}

TEST(PlannerSession, AGlobalStepReportsItsCandidatesAndTheViewItReached) {
  const robot::RobotModel model(robot::UrParams::ur5(), robot::BaseConfig::staticPole());
  RenderedRobot robot(scene::builtInScenario("paper-1"), model);
  PlannerSession session(paperSession(model), robot.hooks());
  session.start();
  const StepMsg step = session.step();
  ASSERT_TRUE(step.moved) << step.message;
  ASSERT_TRUE(step.has_chosen);
  ASSERT_FALSE(step.candidates.empty());
  // Best first, and the one reached is among them where the camera ended up.
  for (std::size_t i = 1; i < step.candidates.size(); ++i) {
    EXPECT_GE(step.candidates[i - 1].utility, step.candidates[i].utility);
  }
  EXPECT_EQ(step.chosen.kind, step.kind);
  const Pose chosen = poseFrom(step.chosen.camera_optical, "chosen");
  EXPECT_TRUE(chosen.isApprox(poseFrom(step.camera_optical, "camera"), 1e-6));
  const bool listed = std::any_of(step.candidates.begin(), step.candidates.end(), [&](const ViewpointMsg& v) {
    return poseFrom(v.camera_optical, "candidate").isApprox(chosen, 1e-12);
  });
  EXPECT_TRUE(listed);
  EXPECT_FALSE(session.roiFrontiers().empty());
}

TEST(PlannerSession, ResetStartsOverWithTheSameChoices) {
  const robot::RobotModel model(robot::UrParams::ur5(), robot::BaseConfig::staticPole());
  RenderedRobot robot(scene::builtInScenario("paper-1"), model);
  PlannerSession session(paperSession(model), robot.hooks());
  const robot::Configuration start = robot.q;
  session.start();
  const StepMsg first = session.step();
  ASSERT_TRUE(first.moved);
  session.reset();
  EXPECT_EQ(session.planDuration(), 0.0);
  EXPECT_TRUE(session.mapCloud().empty());
  robot.q = start;  // the arm back where it began
  session.start();
  const StepMsg again = session.step();
  ASSERT_TRUE(again.moved);
  EXPECT_TRUE(poseFrom(again.camera_optical, "again").isApprox(poseFrom(first.camera_optical, "first"), 1e-12));
  EXPECT_EQ(again.motion_duration_s, first.motion_duration_s);
}

TEST(PlannerSession, ImagesOfAnotherCameraThanConfiguredAreRefused) {
  const robot::RobotModel model(robot::UrParams::ur5(), robot::BaseConfig::staticPole());
  RenderedRobot robot(scene::builtInScenario("paper-1"), model);
  RobotHooks hooks = robot.hooks();
  const auto render = hooks.observe;
  hooks.observe = [render] {
    RgbdMsg message = render();
    message.info.k[0] *= 1.02;  // fx 2 % off the configured camera's
    return message;
  };
  PlannerSession session(paperSession(model), hooks);
  try {
    session.start();
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("camera.fx"), std::string::npos) << e.what();
  }
}

TEST(PlannerSession, ARobotSessionMustSayWhereThePlantsAre) {
  const robot::RobotModel model(robot::UrParams::ur5(), robot::BaseConfig::staticPole());
  RenderedRobot robot(scene::builtInScenario("paper-1"), model);
  SessionOptions options;  // defaults: no sampling region
  EXPECT_THROW(PlannerSession::checkConfiguration(options), InputError);  // before any hook or tf
  try {
    PlannerSession session(options, robot.hooks());
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("global_planner.sampling_region"), std::string::npos) << e.what();
  }
  options.overrides = {"global_planner.sampling_region=[0, 0, 0, 1, 1, 1]", "trial.planner=nonsense"};
  try {
    PlannerSession session(options, robot.hooks());
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("trial.planner"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fruitcover::ros_bridge
