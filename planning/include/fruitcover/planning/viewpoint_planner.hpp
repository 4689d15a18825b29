#pragma once
/// @file
/// A planner by name with its map: what a trial, the ROS node and Python drive. It reaches the arm
/// and the cameras only through the planning interfaces.

#include "fruitcover/planning/planner.hpp"
#include "fruitcover/planning/planner_registry.hpp"

#include <memory>
#include <string>

namespace fruitcover::planning {

/// A registered planner with its core (map, global planner, 3D Move to See). Call `start` once at
/// the start pose, then `step` until the trial's budget is spent.
class ViewpointPlanner {
 public:
  /// `planner` is a registered name (planner_registry.hpp); throws InputError otherwise.
  ViewpointPlanner(const std::string& planner, PlannerParams params, const sensor::CameraIntrinsics& camera,
                   sensor::CameraArray layout, std::uint64_t seed);

  /// The plan duration the session may spend, for planners that pace themselves (the row
  /// planner); call before `start`. None: no end.
  void setPlanBudget(std::optional<double> seconds) { core_.setPlanBudget(seconds); }
  /// Observes at the current pose and integrates it.
  void start(RobotInterface& robot, ObservationSource& cameras);
  /// One iteration of the planner: at most one executed motion, then its observation integrated.
  /// Never throws for planning failures; they are reported.
  PlannerStep step(RobotInterface& robot, ObservationSource& cameras);

  /// A view chosen outside the planner: moved to and observed (PlannerCore::moveAndObserve).
  MotionResult moveAndObserve(RobotInterface& robot, ObservationSource& cameras, const Pose& camera) {
    return core_.moveAndObserve(robot, cameras, camera);
  }
  /// The global planner's scored candidates at the current state (a sampling round).
  CandidateSet sampleCandidates(const RobotInterface& robot) { return core_.sampleCandidates(robot); }

  const PlannerInfo& info() const { return *info_; }
  const map::RoiMap& map() const { return core_.map(); }
  /// The map with its fruit instances.
  const fruits::FruitMap& fruitMap() const { return core_.fruitMap(); }
  /// Moves the map out (at the end of a trial); the planner must not be stepped afterwards.
  fruits::FruitMap takeMap() { return core_.takeMap(); }
  const PlannerParams& params() const { return core_.params(); }
  /// The latest observation (after `start`).
  const Observation& lastObservation() const { return core_.lastObservation(); }
  /// Wall time of the last observation's integration into the map (ms; timing, not results).
  double lastIntegrateMs() const { return core_.lastIntegrateMs(); }
  /// Wall time by phase of everything the planner did so far (timing, not results).
  const PhaseTimes& phaseTimes() const { return core_.phaseTimes(); }

 private:
  const PlannerInfo* info_;
  PlannerCore core_;
  std::unique_ptr<PlannerPolicy> policy_;
};

}  // namespace fruitcover::planning
