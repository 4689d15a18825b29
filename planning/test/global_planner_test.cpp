#include "fruitcover/core/error.hpp"
#include "fruitcover/perception/roi_detector.hpp"
#include "fruitcover/planning/global_planner.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/scene/scenarios.hpp"
#include "fruitcover/renderer/renderer.hpp"
#include "test_scenes.hpp"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <stdexcept>

namespace fruitcover::planning {
namespace {

const sensor::CameraIntrinsics kIntrinsics = sensor::CameraIntrinsics::paperCamera();

// A robot for unit tests of the selection logic: its workspace is a box, every pose is reachable
// unless told otherwise, and its first `failures` motions fail (or throw). It records each try.
class ScriptedRobot : public RobotInterface {
 public:
  Pose camera = lookAtPose(Vec3(0.0, 0.0, 0.7), Vec3(0.0, 0.56, 0.4));
  Aabb workspace{Vec3(-1.0, -0.6, 0.1), Vec3(1.0, 1.5, 1.4)};
  int failures = 0;
  bool throw_on_move = false;
  bool everything_unreachable = false;
  std::vector<Pose> tried;

  Pose cameraPose() const override { return camera; }
  bool inWorkspace(const Vec3& p) const override { return workspace.contains(p); }
  bool reachable(const Pose&) const override { return !everything_unreachable; }
  MotionResult moveTo(const Pose& pose) override {
    tried.push_back(pose);
    if (throw_on_move) {
      throw std::runtime_error("driver fault");
    }
    if (failures > 0) {
      --failures;
      return {false, "timed out", 0.0, 0.0, 0.0};
    }
    const double distance = (pose.translation() - camera.translation()).norm();
    camera = pose;
    return {true, "", distance, distance, 0.001};
  }
  MotionResult moveStraight(const Pose& pose) override { return moveTo(pose); }
  void updateObstacles(const map::RoiMap&) override {}
  // Retreats (when `can_retreat`) to `retreat_pose` in 2 s, whatever failed before.
  bool can_retreat = false;
  int retreats = 0;
  Pose retreat_pose = lookAtPose(Vec3(0.0, -0.3, 1.2), Vec3(0.0, 0.56, 0.4));
  MotionResult retreat() override {
    if (!can_retreat) return RobotInterface::retreat();
    ++retreats;
    camera = retreat_pose;
    return {true, "", 2.0, 2.0, 0.001};
  }
};

const fruits::FruitMap& mapped() {
  static const fruits::FruitMap instance = testing::renderedPaper1Map(2);
  return instance;
}

GlobalPlannerParams paper1Params() {
  GlobalPlannerParams p;
  p.sampling_region = Aabb{Vec3(-0.6, 0.2, 0.0), Vec3(0.9, 0.95, 0.9)};
  return p;
}

Viewpoint withUtility(double u, ViewpointKind kind) {
  Viewpoint v;
  v.utility = u;
  v.kind = kind;
  return v;
}

TEST(GlobalPlanner, RoiListOnlyAboveTheThreshold) {
  CandidateSet set;
  set.roi = {withUtility(0.2, ViewpointKind::Roi)};
  set.exploration = {withUtility(0.1, ViewpointKind::Exploration)};
  EXPECT_EQ(&set.chosen(0.2), &set.exploration);  // equal is not above
  set.roi.front().utility = 0.2000001;
  EXPECT_EQ(&set.chosen(0.2), &set.roi);
  set.roi.clear();
  EXPECT_EQ(&set.chosen(0.2), &set.exploration);
}

TEST(GlobalPlanner, CandidatesAreScoredAndSorted) {
  ScriptedRobot robot;
  GlobalPlanner planner(paper1Params(), kIntrinsics, 3);
  const CandidateSet set = planner.sample(mapped(), robot);
  ASSERT_GT(set.roi_frontiers, 0U);
  ASSERT_GT(set.general_frontiers, 0U);
  ASSERT_FALSE(set.roi.empty());
  ASSERT_FALSE(set.exploration.empty());
  for (const auto* list : {&set.roi, &set.exploration}) {
    for (std::size_t i = 0; i < list->size(); ++i) {
      const Viewpoint& v = (*list)[i];
      EXPECT_NEAR(v.utility, v.gain - 0.2 * (v.pose.translation() - robot.camera.translation()).norm(), 1e-12);
      const double distance = (v.pose.translation() - v.target).norm();
      EXPECT_GE(distance, 0.3 - 1e-9);
      EXPECT_LE(distance, 0.5 + 1e-9);
      EXPECT_TRUE(robot.workspace.contains(v.pose.translation()));
      EXPECT_TRUE(lineOfSightFree(mapped().roi(), v.pose.translation(), v.target));
      // Upright: the image's horizontal axis is level.
      EXPECT_NEAR(v.pose.linear().col(1).z(), 0.0, 1e-9);
      if (i > 0) {
        EXPECT_GE((*list)[i - 1].utility, v.utility);
      }
    }
  }
  EXPECT_EQ(set.roi.front().kind, ViewpointKind::Roi);
  EXPECT_EQ(set.exploration.front().kind, ViewpointKind::Exploration);
}

TEST(GlobalPlanner, FailedMotionFallsThroughToTheNextCandidate) {
  ScriptedRobot reference_robot;
  GlobalPlanner reference(paper1Params(), kIntrinsics, 5);
  const CandidateSet set = reference.sample(mapped(), reference_robot);
  const std::vector<Viewpoint>& list = set.chosen(0.2);
  ASSERT_GE(list.size(), 3U);
  ScriptedRobot robot;
  robot.failures = 2;
  GlobalPlanner planner(paper1Params(), kIntrinsics, 5);
  const StepReport report = planner.step(mapped(), robot);
  EXPECT_EQ(report.outcome, StepOutcome::Moved);
  EXPECT_EQ(report.motions_failed, 2U);
  ASSERT_EQ(robot.tried.size(), 3U);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(robot.tried[i].isApprox(list[i].pose)) << i;
  }
  ASSERT_TRUE(report.chosen.has_value());
  EXPECT_TRUE(report.chosen->pose.isApprox(list[2].pose));
}

TEST(GlobalPlanner, SameSeedSameChoiceWithOneOrTwoThreads) {
  std::vector<Pose> chosen;
  for (const int threads : {1, 2, 1}) {
    tbb::task_arena(threads).execute([&] {
      ScriptedRobot robot;
      GlobalPlanner planner(paper1Params(), kIntrinsics, 11);
      const StepReport report = planner.step(mapped(), robot);
      ASSERT_EQ(report.outcome, StepOutcome::Moved) << report.message;
      chosen.push_back(report.chosen->pose);
    });
  }
  ASSERT_EQ(chosen.size(), 3U);
  EXPECT_TRUE(chosen[0].isApprox(chosen[1], 0.0));
  EXPECT_TRUE(chosen[0].isApprox(chosen[2], 0.0));
  ScriptedRobot robot;
  GlobalPlanner other(paper1Params(), kIntrinsics, 12);
  EXPECT_FALSE(other.step(mapped(), robot).chosen->pose.isApprox(chosen[0]));
}

TEST(GlobalPlanner, EmptyMapNoReachableCandidateAndFailingRobotAreReported) {
  ScriptedRobot robot;
  GlobalPlanner planner(paper1Params(), kIntrinsics, 1);
  const fruits::FruitMap empty;
  StepReport report = planner.step(empty, robot);
  EXPECT_EQ(report.outcome, StepOutcome::NoCandidates);
  EXPECT_EQ(report.rounds, 6);  // max_rounds near, then max_rounds farther (persist)
  EXPECT_FALSE(report.message.empty());
  EXPECT_TRUE(robot.tried.empty());

  robot.everything_unreachable = true;
  report = planner.step(mapped(), robot);
  EXPECT_EQ(report.outcome, StepOutcome::NoCandidates) << report.message;

  robot.everything_unreachable = false;
  robot.failures = 1000000;
  report = planner.step(mapped(), robot);
  EXPECT_EQ(report.outcome, StepOutcome::AllMotionsFailed);
  EXPECT_EQ(report.motions_failed, report.motions_tried);
  EXPECT_GT(report.motions_tried, 0U);

  robot.failures = 0;
  robot.throw_on_move = true;
  EXPECT_NO_THROW(report = planner.step(mapped(), robot));
  EXPECT_EQ(report.outcome, StepOutcome::AllMotionsFailed);
  EXPECT_NE(report.motion.failure.find("driver fault"), std::string::npos);
}

// When no candidate is worth its cost, the paper's rule ends the step without a motion; `persist`
// takes a view that still sees something (the trials that ended with unseen space left, issue 35).
TEST(GlobalPlanner, PersistLooksFartherWhenNoCandidateIsWorthItsCost) {
  GlobalPlannerParams params = paper1Params();
  params.alpha = 1000.0;  // every candidate costs more than it gains
  params.persist = false;
  ScriptedRobot paper_robot;
  StepReport report = GlobalPlanner(params, kIntrinsics, 4).step(mapped(), paper_robot);
  EXPECT_EQ(report.outcome, StepOutcome::NoCandidates) << report.message;
  EXPECT_TRUE(paper_robot.tried.empty());

  params.persist = true;
  ScriptedRobot robot;
  report = GlobalPlanner(params, kIntrinsics, 4).step(mapped(), robot);
  ASSERT_EQ(report.outcome, StepOutcome::Moved) << report.message;
  EXPECT_EQ(report.stage, StepStage::Farther);
  ASSERT_TRUE(report.chosen.has_value());
  EXPECT_LT(report.chosen->utility, 0.0);
  EXPECT_GT(report.chosen->gain, params.persist_min_gain);
  // The best utility among the views that see something: nothing in the list it tried beats it.
  for (const Viewpoint& v : report.candidates) {
    EXPECT_GT(v.gain, params.persist_min_gain);
    EXPECT_LE(v.utility, report.chosen->utility);
  }
  EXPECT_NE(report.message.find("farther"), std::string::npos);

  // A map with nothing left above the gain floor: the step says so and does not move.
  params.persist_min_gain = 1.0;
  ScriptedRobot done_robot;
  report = GlobalPlanner(params, kIntrinsics, 4).step(mapped(), done_robot);
  EXPECT_EQ(report.outcome, StepOutcome::NoCandidates);
  EXPECT_NE(report.message.find("nothing left to see"), std::string::npos) << report.message;
  EXPECT_TRUE(done_robot.tried.empty());
}

// When no view can be reached, near or far, `persist` retreats to the robot's clear posture (and
// only when there was a view to reach); the paper's rule gives up.
TEST(GlobalPlanner, PersistRetreatsWhenNoViewCanBeReached) {
  GlobalPlannerParams params = paper1Params();
  ScriptedRobot robot;
  robot.failures = 1000000;
  robot.can_retreat = true;
  GlobalPlanner planner(params, kIntrinsics, 6);
  StepReport report = planner.step(mapped(), robot);
  ASSERT_EQ(report.outcome, StepOutcome::Retreated) << report.message;
  EXPECT_EQ(report.stage, StepStage::Retreat);
  EXPECT_EQ(robot.retreats, 1);
  EXPECT_TRUE(robot.camera.isApprox(robot.retreat_pose));
  EXPECT_DOUBLE_EQ(report.motion_duration_s, 2.0);
  EXPECT_GT(report.motions_failed, 0U);
  EXPECT_NE(report.message.find("timed out"), std::string::npos) << report.message;

  // No retreat left (the robot refuses): the step names the end for what it is.
  ScriptedRobot cornered;
  cornered.failures = 1000000;
  report = GlobalPlanner(params, kIntrinsics, 6).step(mapped(), cornered);
  EXPECT_EQ(report.outcome, StepOutcome::AllMotionsFailed);
  EXPECT_NE(report.message.find("explored as far as this arm reaches"), std::string::npos) << report.message;
  EXPECT_NE(report.message.find("no retreat (this robot has no retreat posture)"), std::string::npos) << report.message;

  ScriptedRobot no_views;
  no_views.can_retreat = true;
  no_views.everything_unreachable = true;  // no candidate at all: nothing to retreat for
  EXPECT_EQ(GlobalPlanner(params, kIntrinsics, 6).step(mapped(), no_views).outcome, StepOutcome::NoCandidates);
  EXPECT_EQ(no_views.retreats, 0);

  params.persist = false;
  ScriptedRobot paper_robot;
  paper_robot.failures = 1000000;
  paper_robot.can_retreat = true;
  EXPECT_EQ(GlobalPlanner(params, kIntrinsics, 6).step(mapped(), paper_robot).outcome, StepOutcome::AllMotionsFailed);
  EXPECT_EQ(paper_robot.retreats, 0);
}

// A camera goal the motion planner did not reach is not tried again for failed_goal_steps steps.
TEST(GlobalPlanner, FailedGoalsAreNotTriedAgainForAWhile) {
  const auto retried = [](int failed_goal_steps) {
    GlobalPlannerParams params = paper1Params();
    params.persist = false;
    params.failed_goal_radius = 0.2;  // wide, so that the next step's candidates surely come near
    params.failed_goal_steps = failed_goal_steps;
    GlobalPlanner planner(params, kIntrinsics, 8);
    ScriptedRobot robot;
    robot.failures = 1000000;
    (void)planner.step(mapped(), robot);
    const std::vector<Pose> failed = robot.tried;
    EXPECT_FALSE(failed.empty());
    robot.tried.clear();
    robot.failures = 0;
    robot.camera = ScriptedRobot().camera;
    EXPECT_EQ(planner.step(mapped(), robot).outcome, StepOutcome::Moved);
    std::size_t near_failed = 0;
    for (const Pose& p : robot.tried) {
      for (const Pose& f : failed) near_failed += (p.translation() - f.translation()).norm() <= 0.2 ? 1 : 0;
    }
    return near_failed;
  };
  EXPECT_GT(retried(0), 0U);  // remembered for no step: the next step comes back to them
  EXPECT_EQ(retried(10), 0U);
}

// Frontiers count within the window around the camera; an empty window doubles until it holds
// some; unbounded (~), the whole map counts. Two patches 10 m apart along a row.
TEST(GlobalPlanner, FrontiersComeFromTheWindowAroundTheCamera) {
  map::RoiMap m;
  const auto set = [&](const Vec3& p, map::VoxelState state, bool roi = false) {
    map::Key key;
    ASSERT_TRUE(m.keyOf(p, key));
    m.setVoxel(key, state, roi);
  };
  for (const double x : {0.0, 10.0}) {
    set(Vec3(x + 0.005, 0.005, 0.505), map::VoxelState::Occupied, true);  // ROI voxel ...
    set(Vec3(x + 0.015, 0.005, 0.505), map::VoxelState::Free);  // ... a free neighbour with unknown ones
  }
  GlobalPlannerParams params;
  params.sampling_region = Aabb{Vec3(-1, -1, 0), Vec3(11, 1, 1)};
  const auto xs = [&](const GlobalPlanner::Frontiers& f) {
    std::vector<long> result;
    for (const map::Key& k : f.roi) result.push_back(std::lround(m.centerOf(k).x()));
    for (const map::Key& k : f.general) result.push_back(std::lround(m.centerOf(k).x()));
    std::sort(result.begin(), result.end());
    result.erase(std::unique(result.begin(), result.end()), result.end());
    return result;
  };
  params.frontier_radius = 4.0;
  const GlobalPlanner near(params, kIntrinsics, 1);
  const GlobalPlanner::Frontiers at_start = near.frontiers(m, Vec3(0.5, -0.5, 0.5));
  EXPECT_EQ(at_start.roi.size(), 1U);
  EXPECT_EQ(at_start.general.size(), 1U);  // the free voxel: unknown and occupied neighbours
  EXPECT_EQ(xs(at_start), (std::vector<long>{0}));
  EXPECT_EQ(xs(near.frontiers(m, Vec3(9.0, -0.5, 0.5))), (std::vector<long>{10}));
  params.frontier_radius = 1.0;  // 1, 2, 4 m around x = 5 hold nothing; 8 m holds both
  EXPECT_EQ(xs(GlobalPlanner(params, kIntrinsics, 1).frontiers(m, Vec3(5.0, 0.0, 0.5))), (std::vector<long>{0, 10}));
  params.frontier_radius.reset();
  EXPECT_EQ(xs(GlobalPlanner(params, kIntrinsics, 1).frontiers(m, Vec3(0.5, 0.0, 0.5))), (std::vector<long>{0, 10}));

  // A focus (the row planner's stretch) holds the frontiers to its box wherever the camera is,
  // without the window's doubling: the patch at x = 10 only, from a camera at the other one.
  GlobalPlanner focused(params, kIntrinsics, 1);
  focused.setFocus(Aabb{Vec3(9.5, -1, 0), Vec3(10.5, 1, 1)});
  EXPECT_EQ(xs(focused.frontiers(m, Vec3(0.5, 0.0, 0.5))), (std::vector<long>{10}));
  focused.setFocus(Aabb{Vec3(4.0, -1, 0), Vec3(6.0, 1, 1)});
  EXPECT_TRUE(focused.frontiers(m, Vec3(5.0, 0.0, 0.5)).roi.empty());
  EXPECT_TRUE(focused.frontiers(m, Vec3(5.0, 0.0, 0.5)).general.empty());
  focused.setFocus(std::nullopt);
  EXPECT_EQ(xs(focused.frontiers(m, Vec3(0.5, 0.0, 0.5))), (std::vector<long>{0, 10}));
}

TEST(Samplers, ShapeAwareCamerasFaceTheFruitsUnseenSide) {
  // Two views of paper-1 leave every fruit seen from one side; a shape-aware camera lies beyond
  // the fitted surface within 45° of the mean direction of its unseen part, looking at the centre.
  const std::vector<fruits::FruitInstance> fruits = mapped().fruitInstances();
  std::size_t open = 0;
  for (const fruits::FruitInstance& f : fruits) open += f.surface_seen <= 0.9 && f.unseen_direction.norm() >= 0.1 ? 1 : 0;
  ASSERT_GT(open, 0U);
  ScriptedRobot robot;
  robot.workspace = Aabb{Vec3(-3, -3, -3), Vec3(3, 3, 3)};
  SamplingParams params;
  params.shape_attempts = 200;
  Rng rng(7);
  SamplingStats stats;
  const std::vector<Viewpoint> views = sampleShapeAware(mapped().roi(), fruits, robot, params, rng, &stats);
  EXPECT_EQ(stats.drawn, 200);
  ASSERT_GT(views.size(), 10U);
  for (const Viewpoint& v : views) {
    const auto fruit = std::find_if(fruits.begin(), fruits.end(), [&](const fruits::FruitInstance& f) { return f.center() == v.target; });
    ASSERT_NE(fruit, fruits.end());
    const Vec3 out = (v.pose.translation() - fruit->center()).normalized();
    EXPECT_GE(out.dot(fruit->unseen_direction.normalized()), 0.7071 - 1e-9);
    EXPECT_GT((v.pose.translation() - fruit->center()).norm(), params.min_distance);
    const Vec3 forward = v.pose.linear().col(0);  // a body frame: the camera looks along x
    EXPECT_GT(forward.dot(-out), 1.0 - 1e-9);
  }
  Rng again(7);
  const std::vector<Viewpoint> repeated = sampleShapeAware(mapped().roi(), fruits, robot, params, again);
  ASSERT_EQ(repeated.size(), views.size());
  for (std::size_t i = 0; i < views.size(); ++i) EXPECT_TRUE(repeated[i].pose.isApprox(views[i].pose, 0.0));
  params.shape_max_seen = 0.0;  // no fruit qualifies
  EXPECT_TRUE(sampleShapeAware(mapped().roi(), fruits, robot, params, rng).empty());
}

TEST(GlobalPlanner, ParamsFromYamlAreChecked) {
  const GlobalPlannerParams p = GlobalPlannerParams::fromYaml(YamlField::fromString(
      "alpha: 0.5\ngain: single-ray\nrays_x: 8\nsampling_region: [-1, -1, 0, 1, 1, 1]\n", "planner.yaml"));
  EXPECT_EQ(p.alpha, 0.5);
  EXPECT_EQ(p.gain.model, GainModel::SingleRay);
  EXPECT_EQ(p.gain.rays_x, 8);
  const auto message = [](const std::string& yaml) {
    try {
      GlobalPlannerParams::fromYaml(YamlField::fromString(yaml, "planner.yaml"));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("gain: cone\n").find("gain"), std::string::npos);
  EXPECT_NE(message("min_distance: 0.6\n").find("min_distance"), std::string::npos);
  EXPECT_NE(message("sampling_region: [0, 0, 0, 0, 1, 1]\n").find("sampling_region"), std::string::npos);
  EXPECT_NE(message("alpha: -1\n").find("alpha"), std::string::npos);
  EXPECT_NE(message("frontier_radius: 0\n").find("frontier_radius"), std::string::npos);
  EXPECT_EQ(GlobalPlannerParams::fromYaml(YamlField::fromString("frontier_radius: ~\n", "p.yaml")).frontier_radius, std::nullopt);
  EXPECT_NE(message("alfa: 1\n").find("alfa"), std::string::npos);
  EXPECT_NE(message("persist_min_gain: -0.1\n").find("persist_min_gain"), std::string::npos);
  EXPECT_NE(message("persist: maybe\n").find("persist"), std::string::npos);
}

}  // namespace
}  // namespace fruitcover::planning
