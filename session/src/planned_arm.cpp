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

planning::MotionResult PlannedArm::carryOut(const robot::MotionPlan& plan, bool forward) {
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
    result.base_s = result.duration_s - planner_.armDuration(plan.trajectory);
    result.joint_length = plan.jointLength();
    if (forward) {
      came_by_.push_back(plan.trajectory);
      if (came_by_.size() > kRetraceDepth) came_by_.pop_front();
    }
  }
  return result;
}

planning::MotionResult PlannedArm::moveTo(const Pose& camera) { return carryOut(planner_.planToCamera(configuration(), camera)); }

planning::MotionResult PlannedArm::moveStraight(const Pose& camera) {
  return carryOut(planner_.straightCameraMove(configuration(), camera));
}

planning::MotionResult PlannedArm::servoTo(const Pose& camera, double max_joint_step) {
  return carryOut(planner_.servoCameraMove(configuration(), camera, max_joint_step));
}

planning::MotionResult PlannedArm::retreat() {
  const robot::Configuration here = configuration();
  planning::MotionResult result;
  double planning_s = 0.0;
  if (!came_by_.empty()) {
    const robot::Trajectory way_back = came_by_.back();
    came_by_.pop_back();
    result = carryOut(planner_.retrace(way_back, here), false);
    planning_s += result.planning_s;
    // Taken: the arm is where the motion before it ended, and the next retreat continues from
    // there. Blocked: the older motions lead nowhere from here.
    if (result.ok) return result;
    came_by_.clear();
  }
  result.failure = "the arm is at its retreat posture already";
  for (const robot::Configuration& goal : model_.retreatConfigurations(here)) {
    if ((goal - here).cwiseAbs().maxCoeff() < 1e-9) continue;  // there already: that one is no way out
    result = carryOut(planner_.planToConfiguration(here, goal), false);
    planning_s += result.planning_s;
    if (result.ok) {
      came_by_.clear();  // the way the arm came leads from where it was, not from here
      break;
    }
  }
  result.planning_s = planning_s;
  return result;
}

void PlannedArm::settledElsewhere() {
  came_by_.clear();
  obstacles_ = map_obstacles_;
  robot::clearAroundArm(obstacles_, planner_.collision(), configuration());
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
