#include "fruitcover/sim/simulated_robot.hpp"

namespace fruitcover::sim {

SimulatedRobot::SimulatedRobot(const scene::Scene& scene, robot::RobotModel model, robot::Workspace workspace,
                               robot::PlannerSettings settings)
    : model_(std::move(model)),
      workspace_(std::move(workspace)),
      structure_(robot::structureObstacles(scene, model_)),
      obstacles_(structure_),
      planner_(model_, settings),
      configuration_(model_.base().start) {
  planner_.setObstacles(&obstacles_);
}

Pose SimulatedRobot::cameraPose() const { return model_.cameraPose(configuration_); }

bool SimulatedRobot::inWorkspace(const Vec3& camera_position) const { return workspace_.contains(camera_position); }

bool SimulatedRobot::reachable(const Pose& camera) const {
  return !model_.inverseCamera(camera, configuration_).empty();
}

planning::MotionResult SimulatedRobot::execute(const robot::MotionPlan& plan) {
  planning::MotionResult result;
  result.planning_s = plan.planning_seconds;
  if (!plan.ok()) {
    result.failure = robot::toString(plan.failure);
    if (!plan.message.empty()) {
      result.failure += ": " + plan.message;
    }
    return result;
  }
  result.ok = true;
  result.duration_s = plan.duration();
  result.joint_length = plan.jointLength();
  configuration_ = plan.goal();
  history_.push_back({plan.trajectory, plan.planning_seconds});
  return result;
}

planning::MotionResult SimulatedRobot::moveTo(const Pose& camera) {
  return execute(planner_.planToCamera(configuration_, camera));
}

planning::MotionResult SimulatedRobot::moveStraight(const Pose& camera) {
  return execute(planner_.straightCameraMove(configuration_, camera));
}

void SimulatedRobot::updateObstacles(const map::RoiMap& map) {
  obstacles_ = structure_;
  obstacles_.addOccupiedVoxels(map);
  robot::clearAroundArm(obstacles_, planner_.collision(), configuration_);
}

SimulatedCameras::SimulatedCameras(const sensor::Renderer& renderer, const planning::RobotInterface& robot,
                                   bool with_array)
    : renderer_(renderer), robot_(robot), with_array_(with_array) {}

planning::Observation SimulatedCameras::observe() {
  const Pose pose = robot_.cameraPose();
  last_frame_ = renderer_.renderRgbd(pose, count_);
  planning::Observation observation{last_frame_.frame, std::nullopt};  // shares the image buffers; each frame renders into new ones
  if (with_array_) {
    observation.array = renderer_.renderArray(pose);
  }
  ++count_;
  return observation;
}

}  // namespace fruitcover::sim
