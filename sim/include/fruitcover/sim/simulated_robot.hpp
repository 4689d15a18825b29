#pragma once
/// @file
/// The simulator's side of the planning interfaces: a UR arm on its base that plans with OMPL
/// around the scene's structure and the map's occupied voxels (session::PlannedArm) and
/// "executes" a motion by moving to the trajectory's end, and cameras that render what it sees.

#include "fruitcover/core/phase_times.hpp"
#include "fruitcover/planning/interfaces.hpp"
#include "fruitcover/session/planned_arm.hpp"
#include "fruitcover/robot/motion_planner.hpp"
#include "fruitcover/robot/workspace.hpp"
#include "fruitcover/scene/scene.hpp"
#include "fruitcover/renderer/renderer.hpp"

#include <vector>

namespace fruitcover::sim {

/// One executed motion, as a trial logs it.
struct ExecutedMotion {
  robot::Trajectory trajectory;
  double planning_s = 0.0;
};

/// The simulated arm. Its state is the configuration; a successful motion moves it to the
/// trajectory's end and is kept in `history`. Planning is the PlannedArm's, as on a real arm.
class SimulatedRobot : public session::PlannedArm {
 public:
  /// `scene` gives the static structure (not the plants: the planner learns them from the map);
  /// `seed` seeds the motion planner (a trial's trial.seed).
  SimulatedRobot(const scene::Scene& scene, robot::RobotModel model, robot::Workspace workspace,
                 robot::PlannerSettings settings, std::uint64_t seed);

  robot::Configuration configuration() const override { return configuration_; }
  const std::vector<ExecutedMotion>& history() const { return history_; }

 protected:
  std::string execute(const robot::MotionPlan& plan) override;

 private:
  robot::Configuration configuration_;
  std::vector<ExecutedMotion> history_;
};

/// The simulated RGB-D camera and camera array, rendering at the robot's current camera pose.
class SimulatedCameras : public planning::ObservationSource {
 public:
  /// `with_array`: also render the 3×3 array (3D Move to See needs it; the global planner does not).
  SimulatedCameras(const sensor::Renderer& renderer, const planning::RobotInterface& robot, bool with_array);

  planning::Observation observe() override;
  std::size_t observations() const { return count_; }
  /// The latest RGB-D frame with its ground-truth labels (for the simulator's own checks, which
  /// the planner never sees); empty before the first.
  const sensor::RenderedFrame& lastFrame() const { return last_frame_; }
  /// Wall time of the renders so far (render, array render).
  const PhaseTimes& phaseTimes() const { return times_; }

 private:
  const sensor::Renderer& renderer_;
  const planning::RobotInterface& robot_;
  bool with_array_;
  std::size_t count_ = 0;
  sensor::RenderedFrame last_frame_;
  PhaseTimes times_;
};

}  // namespace fruitcover::sim
