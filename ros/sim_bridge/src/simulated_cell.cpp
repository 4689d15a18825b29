#include "fruitcover/ros_bridge/simulated_cell.hpp"

#include "fruitcover/core/error.hpp"
#include "fruitcover/core/yaml_fields.hpp"
#include "fruitcover/robot/robot_model.hpp"
#include "fruitcover/ros_bridge/convert.hpp"
#include "fruitcover/scene/scenarios.hpp"
#include "fruitcover/renderer/renderer.hpp"
#include "fruitcover/sim/trial.hpp"
#include "fruitcover/sim/trial_cell.hpp"

#include <fmt/format.h>

#include <cmath>

namespace fruitcover::ros_bridge {
namespace {

sim::TrialConfig readCellConfig(const CellOptions& options) {
  sim::TrialConfig config;
  if (!options.config_file.empty()) sim::readTrialConfig(options.config_file, config);
  for (const std::string& text : options.overrides) {
    sim::readTrialConfigText(assignmentAsYaml(text, "override"), fmt::format("override {}", text), config);
  }
  return config;
}

}  // namespace

// Named (not anonymous): SimulatedCell::Impl holds one.
namespace detail {

// A received trajectory, checked: one position (and velocity, when given) per joint, times from 0
// and strictly increasing.
struct TimedTrajectory {
  std::vector<double> times;
  std::vector<Eigen::VectorXd> positions;
  std::vector<Eigen::VectorXd> velocities;  // zero where the message gave none
  double start = 0.0;
};

TimedTrajectory checkedTrajectory(const JointTrajectoryMsg& message, const std::vector<std::string>& joints, double now) {
  if (message.points.empty()) throw InputError("trajectory: no points");
  std::vector<std::size_t> column(joints.size());
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const auto it = std::find(message.joint_names.begin(), message.joint_names.end(), joints[j]);
    if (it == message.joint_names.end()) throw InputError(fmt::format("trajectory: joint_names: no '{}'", joints[j]));
    column[j] = static_cast<std::size_t>(it - message.joint_names.begin());
  }
  TimedTrajectory out;
  out.start = now;
  for (std::size_t i = 0; i < message.points.size(); ++i) {
    const TrajectoryPointMsg& p = message.points[i];
    if (p.positions.size() != message.joint_names.size()) {
      throw InputError(fmt::format("trajectory: points[{}].positions: {} values for {} joints", i, p.positions.size(),
                                   message.joint_names.size()));
    }
    if (!p.velocities.empty() && p.velocities.size() != message.joint_names.size()) {
      throw InputError(fmt::format("trajectory: points[{}].velocities: {} values for {} joints", i, p.velocities.size(),
                                   message.joint_names.size()));
    }
    if (!std::isfinite(p.time_from_start) || p.time_from_start < 0.0 ||
        (i > 0 && p.time_from_start <= out.times.back())) {
      throw InputError(fmt::format("trajectory: points[{}].time_from_start: {} s, expected ≥ 0 and after the point before",
                                   i, p.time_from_start));
    }
    Eigen::VectorXd q(static_cast<Eigen::Index>(joints.size()));
    Eigen::VectorXd dq = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(joints.size()));
    for (std::size_t j = 0; j < joints.size(); ++j) {
      q[static_cast<Eigen::Index>(j)] = p.positions[column[j]];
      if (!p.velocities.empty()) dq[static_cast<Eigen::Index>(j)] = p.velocities[column[j]];
    }
    if (!q.allFinite() || !dq.allFinite()) throw InputError(fmt::format("trajectory: points[{}]: not finite", i));
    out.times.push_back(p.time_from_start);
    out.positions.push_back(q);
    out.velocities.push_back(dq);
  }
  return out;
}

}  // namespace detail

using detail::checkedTrajectory;
using detail::TimedTrajectory;

namespace {

// The cell's configuration resolved against its scene and put through every check a trial makes.
sim::TrialConfig checkedConfig(const scene::Scene& scene, const sim::TrialConfig& requested) {
  sim::TrialConfig config = sim::resolveTrialConfig(scene, requested);
  sim::checkTrial(scene, config);
  if (config.robot.aisleCount() > 1) {
    throw InputError(fmt::format("{}: robot.aisles: the ROS simulator moves one arm on one rail; expected 1, got 2 "
                                 "(a row-N-both scene: set robot.aisles: 1)",
                                 scene.source));
  }
  return config;
}

}  // namespace

struct SimulatedCell::Impl {
  explicit Impl(const CellOptions& options)
      : requested(readCellConfig(options)),
        scene(scene::loadScene(requested.scene.request(options.config_file.empty() ? "defaults" : options.config_file), meshes)),
        config(checkedConfig(scene, requested)),
        model(sim::trialRobot(config)),
        renderer(scene, scene::extractGroundTruth(scene), sim::renderOptionsFor(config, config.trial.seed)),
        joints(defaultJointNames(model)),
        q(model.base().start) {}

  // Cubic Hermite between the points around `t` (positions and velocities as sent), which is what
  // a joint trajectory controller's spline does with them.
  Eigen::VectorXd positionAt(const TimedTrajectory& tr, double t) const {
    const double s = t - tr.start;
    if (s <= tr.times.front()) return tr.positions.front();
    if (s >= tr.times.back()) return tr.positions.back();
    const auto upper = static_cast<std::size_t>(std::upper_bound(tr.times.begin(), tr.times.end(), s) - tr.times.begin());
    const std::size_t lower = upper - 1;
    const double h = tr.times[upper] - tr.times[lower];
    const double u = (s - tr.times[lower]) / h;
    const double h00 = 2 * u * u * u - 3 * u * u + 1, h10 = u * u * u - 2 * u * u + u;
    const double h01 = -2 * u * u * u + 3 * u * u, h11 = u * u * u - u * u;
    return h00 * tr.positions[lower] + h10 * h * tr.velocities[lower] + h01 * tr.positions[upper] +
           h11 * h * tr.velocities[upper];
  }

  scene::MeshLibrary meshes;  // before the scene, which it loads
  sim::TrialConfig requested;
  scene::Scene scene;
  sim::TrialConfig config;
  robot::RobotModel model;
  sensor::Renderer renderer;
  std::vector<std::string> joints;
  robot::Configuration q;
  std::optional<TimedTrajectory> trajectory;
  std::uint64_t frames = 0;
};

SimulatedCell::SimulatedCell(const CellOptions& options) : impl_(std::make_unique<Impl>(options)) {}
SimulatedCell::~SimulatedCell() = default;

std::vector<std::string> SimulatedCell::jointNames() const { return impl_->joints; }

std::string SimulatedCell::configurationYaml() const { return sim::trialConfigYaml(impl_->config); }

void SimulatedCell::execute(const JointTrajectoryMsg& trajectory, double now) {
  impl_->trajectory = checkedTrajectory(trajectory, impl_->joints, now);
}

void SimulatedCell::advance(double now) {
  if (!impl_->trajectory) return;
  impl_->q = impl_->positionAt(*impl_->trajectory, now);
  if (now - impl_->trajectory->start >= impl_->trajectory->times.back()) impl_->trajectory.reset();
}

bool SimulatedCell::moving() const { return impl_->trajectory.has_value(); }

JointStateMsg SimulatedCell::jointState() const {
  return {impl_->joints, std::vector<double>(impl_->q.data(), impl_->q.data() + impl_->q.size())};
}

RgbdMsg SimulatedCell::renderRgbd() {
  return rgbdMessageFrom(impl_->renderer.renderRgbd(impl_->model.cameraPose(impl_->q), impl_->frames++).frame);
}

ArrayMsg SimulatedCell::renderArray() const {
  const Pose center = impl_->model.cameraPose(impl_->q);
  const sensor::ArrayImages images = impl_->renderer.renderArray(center);
  ArrayMsg array;
  for (std::size_t i = 0; i < array.color.size(); ++i) array.color[i] = colorImageFrom(images.color[i]);
  array.world_from_center_optical = transformFrom(center * opticalFromBody().inverse());
  return array;
}

TransformMsg SimulatedCell::worldFromBaseLink() const { return transformFrom(impl_->model.base().world_from_base_link); }

TransformMsg SimulatedCell::worldFromOptical() const {
  return transformFrom(impl_->model.cameraPose(impl_->q) * opticalFromBody().inverse());
}

TransformMsg SimulatedCell::baseLinkFromOptical() const {
  return transformFrom(impl_->model.base().world_from_base_link.inverse() * impl_->model.cameraPose(impl_->q) *
                       opticalFromBody().inverse());
}

}  // namespace fruitcover::ros_bridge
