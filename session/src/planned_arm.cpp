#include "fruitcover/session/planned_arm.hpp"

#include <optional>

namespace fruitcover::session {

PlannedArm::PlannedArm(robot::RobotModel model, robot::Workspace workspace, robot::ObstacleGrid structure,
                       robot::PlannerSettings settings, std::uint64_t seed)
    : model_(std::move(model)),
      workspace_(std::move(workspace)),
      structure_(std::move(structure)),
      map_obstacles_(structure_),
      obstacles_(structure_),
      planner_(model_, settings, seed) {
  planner_.setObstacles(&obstacles_);
}

Pose PlannedArm::cameraPose() const { return model_.cameraPose(configuration()); }

bool PlannedArm::inWorkspace(const Vec3& camera_position) const { return workspace_.contains(camera_position); }

bool PlannedArm::reachable(const Pose& camera) const { return !model_.inverseCamera(camera, configuration()).empty(); }

planning::MotionResult PlannedArm::carryOut(const robot::MotionPlan& plan) {
  planning::MotionResult result;
  result.planning_s = plan.planning_seconds;
  result.timed_out = plan.failure == robot::PlanFailure::TimedOut;
  if (!plan.ok()) {
    result.failure = robot::toString(plan.failure);
    if (!plan.message.empty()) {
      result.failure += ": " + plan.message;
    }
    return result;
  }
  result.failure = execute(plan);
  result.ok = result.failure.empty();
  if (result.ok) {
    result.duration_s = plan.duration();
    result.joint_length = plan.jointLength();
  }
  return result;
}

planning::MotionResult PlannedArm::moveTo(const Pose& camera) { return carryOut(planner_.planToCamera(configuration(), camera)); }

planning::MotionResult PlannedArm::moveStraight(const Pose& camera) {
  return carryOut(planner_.straightCameraMove(configuration(), camera));
}

planning::MotionResult PlannedArm::retreat() {
  const robot::Configuration here = configuration();
  planning::MotionResult result;
  result.failure = "the arm is at its retreat posture already";
  double planning_s = 0.0;
  for (const robot::Configuration& goal : model_.retreatConfigurations(here)) {
    if ((goal - here).cwiseAbs().maxCoeff() < 1e-9) continue;  // there already: that one is no way out
    result = carryOut(planner_.planToConfiguration(here, goal));
    planning_s += result.planning_s;
    if (result.ok) break;
  }
  result.planning_s = planning_s;
  return result;
}

void PlannedArm::updateObstacles(const map::RoiMap& map) {
  if (const std::optional<Aabb> changed = map_changes_.advance(map)) {
    map_obstacles_.replaceOccupiedVoxels(map, *changed);
  } else {
    map_obstacles_ = structure_;
    map_obstacles_.addOccupiedVoxels(map);
  }
  obstacles_ = map_obstacles_;
  robot::clearAroundArm(obstacles_, planner_.collision(), configuration());
}

}  // namespace fruitcover::session
