#include "fruitcover/sim/simulated_robot.hpp"

namespace fruitcover::sim {

SimulatedRobot::SimulatedRobot(const scene::Scene& scene, robot::RobotModel model, robot::Workspace workspace,
                               robot::PlannerSettings settings, std::uint64_t seed)
    : PlannedArm(model, std::move(workspace), robot::structureObstacles(scene, model), settings, seed),
      configuration_(model.base().start) {}

std::string SimulatedRobot::execute(const robot::MotionPlan& plan) {
  configuration_ = plan.goal();
  history_.push_back({plan.trajectory, plan.planning_seconds});
  return "";
}

SimulatedCameras::SimulatedCameras(const sensor::Renderer& renderer, const planning::RobotInterface& robot,
                                   bool with_array)
    : renderer_(renderer), robot_(robot), with_array_(with_array) {}

planning::Observation SimulatedCameras::observe() {
  const Pose pose = robot_.cameraPose();
  {
    const ScopedPhase timer(times_, Phase::Render);
    last_frame_ = renderer_.renderRgbd(pose, count_);
  }
  planning::Observation observation{last_frame_.frame, std::nullopt};  // shares the image buffers; each frame renders into new ones
  if (with_array_) {
    const ScopedPhase timer(times_, Phase::ArrayRender);
    observation.array = renderer_.renderArray(last_frame_.frame);
  }
  ++count_;
  return observation;
}

}  // namespace fruitcover::sim
