#include "fruitcover/planning/viewpoint_planner.hpp"

namespace fruitcover::planning {

ViewpointPlanner::ViewpointPlanner(const std::string& planner, PlannerParams params,
                                   const sensor::CameraIntrinsics& camera, sensor::CameraArray layout, std::uint64_t seed)
    : info_(&findPlanner(planner, "planner")),
      core_(std::move(params), camera, layout, seed),
      policy_(info_->make()) {}

void ViewpointPlanner::start(RobotInterface& robot, ObservationSource& cameras) { core_.integrate(robot, cameras); }

PlannerStep ViewpointPlanner::step(RobotInterface& robot, ObservationSource& cameras) {
  return policy_->step(core_, robot, cameras);
}

}  // namespace fruitcover::planning
