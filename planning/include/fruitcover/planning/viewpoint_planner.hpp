#pragma once
/// @file
/// The planners a trial runs, selectable by name, and the paper's Algorithm 1 (combined 3D Move to
/// See and global planning). A planner owns the map it builds from the observations; it reaches the
/// arm and the cameras only through the planning interfaces.

#include "fruitcover/core/rng.hpp"
#include "fruitcover/map/roi_map.hpp"
#include "fruitcover/perception/roi_detector.hpp"
#include "fruitcover/planning/global_planner.hpp"
#include "fruitcover/planning/interfaces.hpp"
#include "fruitcover/planning/move_to_see.hpp"

#include <string>

namespace fruitcover::planning {

/// The planners of the experiments.
enum class PlannerKind {
  Combined,   ///< Algorithm 1: 3DMTS while it improves the view (≤ max_moves), else global
  Global,     ///< the global planner alone
  Random,     ///< random reachable viewpoints looking into the sampling region (a floor)
  MoveToSee,  ///< ablation: 3DMTS whenever it has a step, else global *exploration* sampling only
};

/// "combined", "global", "random", "m2s"; throws InputError naming `what` otherwise.
PlannerKind parsePlannerKind(const std::string& text, const std::string& what);
std::string toString(PlannerKind kind);

/// Everything a planner is configured by.
struct PlannerParams {
  PlannerKind kind = PlannerKind::Combined;
  GlobalPlannerParams global;
  MoveToSeeParams move_to_see;
  map::MapParams map;
  int random_attempts = 200;  ///< draws per random step before giving up
};

/// What one planner step executed (or why nothing).
struct PlannerStep {
  bool moved = false;
  ViewpointKind kind = ViewpointKind::Roi;  ///< roi | exploration | m2s | random
  MotionResult motion;                      ///< the executed motion (or the last failure)
  Pose camera = Pose::Identity();           ///< camera pose after the step
  double m2s_delta = 0.0;                   ///< 3DMTS delta asked this step (0 when not asked)
  double m2s_area_before = 0.0;             ///< centre target area (image fraction) before a 3DMTS step
  double m2s_area_after = 0.0;              ///< the same after it (the largest target in the new centre image)
  std::string message;
};

/// A viewpoint planner with its map. Call `start` once at the start pose, then `step` until the
/// trial's budget is spent.
class ViewpointPlanner {
 public:
  ViewpointPlanner(PlannerParams params, const sensor::CameraIntrinsics& camera, sensor::CameraArray layout,
                   std::uint64_t seed);

  /// Observes at the current pose and integrates it.
  void start(RobotInterface& robot, ObservationSource& cameras);
  /// One iteration of the selected planner: at most one executed motion, then its observation
  /// integrated. Never throws for planning failures; they are reported.
  PlannerStep step(RobotInterface& robot, ObservationSource& cameras);

  const map::RoiMap& map() const { return map_; }
  /// Moves the map out (at the end of a trial); the planner must not be stepped afterwards.
  map::RoiMap takeMap() { return std::move(map_); }
  const PlannerParams& params() const { return params_; }
  /// The latest observation (after `start`).
  const Observation& lastObservation() const { return last_; }

 private:
  void integrate(RobotInterface& robot, ObservationSource& cameras);
  bool tryMoveToSee(RobotInterface& robot, ObservationSource& cameras, PlannerStep& out);
  PlannerStep globalStep(RobotInterface& robot, ObservationSource& cameras, bool exploration_only);
  PlannerStep randomStep(RobotInterface& robot, ObservationSource& cameras);

  PlannerParams params_;
  sensor::CameraIntrinsics camera_;
  sensor::CameraArray layout_;
  map::RoiMap map_;
  GlobalPlanner global_;
  perception::RoiDetector detector_;
  Rng rng_;
  Observation last_;
  int m2s_moves_ = 0;
};

}  // namespace fruitcover::planning
