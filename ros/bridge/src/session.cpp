#include "fruitcover/ros_bridge/session.hpp"

#include "fruitcover/core/error.hpp"
#include "fruitcover/core/yaml_fields.hpp"
#include "fruitcover/eval/metrics.hpp"
#include "fruitcover/planning/viewpoint_planner.hpp"
#include "fruitcover/robot/collision.hpp"
#include "fruitcover/robot/workspace.hpp"
#include "fruitcover/ros_bridge/convert.hpp"
#include "fruitcover/scene/scenarios.hpp"
#include "fruitcover/session/planned_arm.hpp"
#include "fruitcover/session/run_config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace fruitcover::ros_bridge {
namespace {

// The file's sections a session reads; a trial's scene and simulator sections are skipped, so
// that one configuration file serves the simulator and the robot.
session::RunConfig readRunConfig(const SessionOptions& options) {
  session::RunConfig config;
  std::string source = "defaults";
  if (!options.config_file.empty()) {
    const YamlField file = YamlField::loadFile(options.config_file);
    if (!file.node().IsMap()) file.fail("expected a map of configuration sections");
    YAML::Node sections = YAML::Clone(file.node());
    sections.remove("scene");
    sections.remove("simulator");
    ConfigReader::read(YamlField(sections, options.config_file, ""), config);
    source = options.config_file;
  }
  for (const std::string& text : options.overrides) {
    const std::string what = fmt::format("override {}", text);
    ConfigReader::read(YamlField::fromString(assignmentAsYaml(text, "override"), what), config);
  }
  ConfigChecker::check(config, source);
  config.validate(source);
  if (!config.planner.global.sampling_region) {
    throw InputError(fmt::format("{}: global_planner.sampling_region: a robot session must set the box where general "
                                 "frontiers count (the plants' row), e.g. [xmin, ymin, zmin, xmax, ymax, zmax]",
                                 source));
  }
  return config;
}

robot::RobotModel robotModelFor(const session::RunConfig& config, const SessionOptions& options) {
  session::RobotConfig robot_config = config.robot;
  if (robot_config.base == "scene") robot_config.base = "static";
  if (robot_config.aisleCount() > 1) {
    throw InputError("planner session: robot.aisles: a ROS session drives one arm on one rail; expected 1, got 2");
  }
  robot::BaseConfig base = robot_config.baseConfig("planner session");
  if (base.type == robot::BaseType::StaticPole) {
    base.world_from_base_link = poseFrom(options.world_from_base_link, "world_from_base_link");
  }
  return robot::RobotModel(robot::UrParams::byName(config.robot.arm, "robot.arm"), base);
}

robot::ObstacleGrid structureFor(const SessionOptions& options, const robot::RobotModel& model) {
  scene::Scene structure;
  if (!options.structure_world.empty() || !options.structure_scenario.empty()) {
    scene::SceneRequest request;
    if (!options.structure_world.empty()) request.file = options.structure_world;
    if (!options.structure_scenario.empty()) request.scenario = options.structure_scenario;
    for (const std::string& folder : options.model_paths) request.model_path.emplace_back(folder);
    scene::MeshLibrary meshes;
    structure = scene::loadScene(request, meshes);
  }
  return robot::structureObstacles(structure, model);
}

}  // namespace

// Named (not anonymous) namespace: PlannerSession::Impl holds these as members.
namespace detail {

// The arm as the hooks reach it: it plans like every PlannedArm and sends the plan out.
class HookedArm : public session::PlannedArm {
 public:
  HookedArm(robot::RobotModel model, robot::Workspace workspace, robot::ObstacleGrid structure, robot::PlannerSettings settings,
            std::uint64_t seed, const RobotHooks& hooks, double period)
      : PlannedArm(model, std::move(workspace), std::move(structure), settings, seed),
        hooks_(hooks),
        joint_names_(defaultJointNames(model)),
        period_(period) {}

  robot::Configuration configuration() const override {
    const JointStateMsg state = hooks_.joint_state();
    return configurationFrom(state.names, state.positions, joint_names_, "joint states");
  }
  const std::vector<std::string>& jointNames() const { return joint_names_; }

 protected:
  std::string execute(const robot::MotionPlan& plan) override {
    return hooks_.execute(trajectoryMessageFrom(plan.trajectory, joint_names_, period_));
  }

 private:
  const RobotHooks& hooks_;
  std::vector<std::string> joint_names_;
  double period_;
};

// The cameras as the hooks reach them.
class HookedCameras : public planning::ObservationSource {
 public:
  HookedCameras(const RobotHooks& hooks, const sensor::CameraIntrinsics& camera, bool with_array)
      : hooks_(hooks), camera_(camera), with_array_(with_array), layout_(sensor::CameraArray::paperLayout()) {}

  planning::Observation observe() override {
    const RgbdMsg message = hooks_.observe();
    checkIntrinsics(message.info);
    planning::Observation observation{rgbdFrameFrom(message, camera_, "rgbd"), std::nullopt};
    if (with_array_ && hooks_.observe_array) {
      if (const std::optional<ArrayMsg> array = hooks_.observe_array()) observation.array = arrayImagesFrom(*array);
    }
    return observation;
  }

 private:
  // The planner scores views with the configured camera; images of another camera would be
  // integrated right (their own intrinsics) but planned for wrongly, so they are refused.
  void checkIntrinsics(const CameraInfoMsg& info) const {
    const auto differs = [](double a, double b) { return std::abs(a - b) > 0.005 * std::max(std::abs(b), 1.0); };
    const std::array<std::pair<const char*, std::pair<double, double>>, 6> fields{{
        {"width", {info.width, camera_.width}},
        {"height", {info.height, camera_.height}},
        {"fx", {info.k[0], camera_.fx}},
        {"fy", {info.k[4], camera_.fy}},
        {"cx", {info.k[2], camera_.cx}},
        {"cy", {info.k[5], camera_.cy}},
    }};
    for (const auto& [name, values] : fields) {
      if (differs(values.first, values.second)) {
        throw InputError(fmt::format("rgbd camera_info: {} is {}, but the configuration's camera.{} is {}: set the camera "
                                     "section to the camera's intrinsics (within 0.5 %)",
                                     name, values.first, name, values.second));
      }
    }
  }

  sensor::ArrayImages arrayImagesFrom(const ArrayMsg& message) const {
    sensor::ArrayImages images;
    const Pose center = poseFrom(message.world_from_center_optical, "array: centre camera pose") * opticalFromBody();
    for (int i = 0; i < sensor::kArrayCameras; ++i) {
      const auto index = static_cast<std::size_t>(i);
      const ImageMsg& color = message.color[index];
      if (color.width != static_cast<std::uint32_t>(camera_.width) || color.height != static_cast<std::uint32_t>(camera_.height)) {
        throw InputError(fmt::format("array image {}: {}×{} pixels, expected the camera's {}×{}", i, color.width, color.height,
                                     camera_.width, camera_.height));
      }
      images.color[index] = bgrImageFrom(color, fmt::format("array image {}", i), "color");
      images.poses[index] = layout_.cameraPose(center, i);
    }
    return images;
  }

  const RobotHooks& hooks_;
  sensor::CameraIntrinsics camera_;
  bool with_array_;
  sensor::CameraArray layout_;
};

}  // namespace detail

struct PlannerSession::Impl {
  Impl(const SessionOptions& options, RobotHooks robot_hooks)
      : hooks(std::move(robot_hooks)),
        config(readRunConfig(options)),
        model(robotModelFor(config, options)),
        arm(model, loadWorkspace(model), structureFor(options, model), config.motion, config.trial.seed, hooks,
            options.trajectory_period),
        cameras(hooks, config.camera, planning::findPlanner(config.trial.planner, "trial.planner").uses_camera_array),
        planner(makePlanner()) {}

  std::unique_ptr<planning::ViewpointPlanner> makePlanner() const {
    const planning::PlannerInfo& info = planning::findPlanner(config.trial.planner, "trial.planner");
    if (info.needs_rail && model.base().type != robot::BaseType::Rail) {
      throw InputError(fmt::format("robot.base: the {} planner plans along a rail; expected robot.base: rail, got '{}'",
                                   info.name, model.base().name()));
    }
    auto made = std::make_unique<planning::ViewpointPlanner>(config.trial.planner, config.planner, config.camera,
                                                             sensor::CameraArray::paperLayout(), config.trial.seed);
    // The session ends at the budget (finished()): the row planner paces itself by it.
    made->setPlanBudget(config.trial.budget);
    return made;
  }

  static robot::Workspace loadWorkspace(const robot::RobotModel& model) {
    return robot::Workspace::loadOrCompute(model, model.base().workspace_resolution, model.base().workspace_step,
                                           robot::Workspace::defaultCacheDir());
  }

  RobotHooks hooks;  // before the arm and the cameras, which hold references to it
  session::RunConfig config;
  robot::RobotModel model;
  detail::HookedArm arm;
  detail::HookedCameras cameras;
  std::unique_ptr<planning::ViewpointPlanner> planner;
  double plan_duration_s = 0.0;
};

PlannerSession::PlannerSession(const SessionOptions& options, RobotHooks hooks) {
  if (!hooks.execute || !hooks.joint_state || !hooks.observe) {
    throw std::invalid_argument("PlannerSession: the execute, joint_state and observe hooks are required");
  }
  impl_ = std::make_unique<Impl>(options, std::move(hooks));
}

PlannerSession::~PlannerSession() = default;

std::vector<std::string> PlannerSession::jointNames() const { return impl_->arm.jointNames(); }

void PlannerSession::checkConfiguration(const SessionOptions& options) { (void)readRunConfig(options); }

CameraInfoMsg PlannerSession::cameraInfo() const { return cameraInfoFrom(impl_->config.camera); }

bool PlannerSession::usesCameraArray() const {
  return planning::findPlanner(impl_->config.trial.planner, "trial.planner").uses_camera_array;
}

std::string PlannerSession::configurationYaml() const { return toYaml(ConfigWriter::tree(impl_->config)); }

void PlannerSession::start() { impl_->planner->start(impl_->arm, impl_->cameras); }

void PlannerSession::reset() {
  impl_->planner = impl_->makePlanner();
  impl_->plan_duration_s = 0.0;
  impl_->arm.reseedMotionPlanning(impl_->config.trial.seed);
}

namespace {

ViewpointMsg viewpointMessageFrom(const planning::Viewpoint& viewpoint) {
  return {transformFrom(viewpoint.pose * opticalFromBody().inverse()),
          {viewpoint.target.x(), viewpoint.target.y(), viewpoint.target.z()},
          planning::toString(viewpoint.kind),
          viewpoint.gain,
          viewpoint.utility};
}

}  // namespace

StepMsg PlannerSession::step() {
  const planning::PlannerStep step = impl_->planner->step(impl_->arm, impl_->cameras);
  if (step.moved) impl_->plan_duration_s += step.motion.duration_s;
  StepMsg out;
  out.moved = step.moved;
  out.kind = planning::toString(step.kind);
  out.message = step.message;
  out.motion_duration_s = step.moved ? step.motion.duration_s : 0.0;
  out.plan_duration_s = impl_->plan_duration_s;
  out.integrate_ms = step.moved ? impl_->planner->lastIntegrateMs() : 0.0;
  out.camera_optical = transformFrom(step.camera * opticalFromBody().inverse());
  out.has_chosen = step.chosen.has_value();
  if (step.chosen) out.chosen = viewpointMessageFrom(*step.chosen);
  out.candidates.reserve(step.candidates.size());
  for (const planning::Viewpoint& v : step.candidates) out.candidates.push_back(viewpointMessageFrom(v));
  return out;
}

bool PlannerSession::finished() const { return impl_->plan_duration_s >= impl_->config.trial.budget; }

double PlannerSession::planDuration() const { return impl_->plan_duration_s; }

std::vector<MapPointMsg> PlannerSession::mapCloud() const {
  return mapCloudFrom(impl_->planner->fruitMap(), impl_->planner->fruitMap().fruitInstances());
}

std::vector<FruitMsg> PlannerSession::fruits() const {
  std::vector<FruitMsg> out;
  for (const fruits::FruitInstance& f : impl_->planner->fruitMap().fruitInstances()) {
    const Eigen::Quaterniond q(f.shape.rotation);
    out.push_back({f.id,
                   {f.shape.center.x(), f.shape.center.y(), f.shape.center.z()},
                   {f.shape.axes.x(), f.shape.axes.y(), f.shape.axes.z()},
                   {q.x(), q.y(), q.z(), q.w()},
                   f.volume,
                   static_cast<int>(f.voxels.size()),
                   f.surface_seen});
  }
  return out;
}

std::vector<std::array<float, 3>> PlannerSession::roiFrontiers() const {
  const map::RoiMap& map = impl_->planner->map();
  std::vector<std::array<float, 3>> out;
  for (const map::Key& key : map.roiFrontiers()) {
    const Vec3 c = map.centerOf(key);
    out.push_back({static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z())});
  }
  return out;
}

double PlannerSession::resolution() const { return impl_->planner->map().resolution(); }

std::string PlannerSession::fruitsCsv() const {
  return eval::fruitsCsv(impl_->planner->fruitMap().fruitInstances());
}

void PlannerSession::saveMap(const std::string& path) const {
  const std::string extension = std::filesystem::path(path).extension().string();
  if (extension == ".ot") {
    impl_->planner->map().save(path);
  } else if (extension == ".bt") {
    impl_->planner->map().exportBinaryOcTree(path);
  } else {
    throw InputError(fmt::format("{}: expected a .ot or .bt file name", path));
  }
}

}  // namespace fruitcover::ros_bridge
