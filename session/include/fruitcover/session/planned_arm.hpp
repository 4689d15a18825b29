#pragma once
/// @file
/// The planner's view of an arm that plans its own motions: a UR arm on its base that plans with
/// OMPL around the static structure and the map's occupied voxels, as in every trial. Where the
/// arm is and how a planned motion is carried out is the subclass's: the simulator moves to the
/// trajectory's end, the ROS planner node sends it to the arm's controller and waits for arrival.

#include "fruitcover/planning/interfaces.hpp"
#include "fruitcover/robot/collision.hpp"
#include "fruitcover/robot/motion_planner.hpp"
#include "fruitcover/robot/workspace.hpp"

#include <cstdint>
#include <deque>
#include <string>

namespace fruitcover::session {

/// An arm behind the planning interface that plans its motions itself.
class PlannedArm : public planning::RobotInterface {
 public:
  /// `structure` holds the static obstacles (the plants are not among them: the planner learns
  /// them from the map); `seed` seeds the arm's motion planner.
  PlannedArm(robot::RobotModel model, robot::Workspace workspace, robot::ObstacleGrid structure,
             robot::PlannerSettings settings, std::uint64_t seed);

  Pose cameraPose() const override;
  bool inWorkspace(const Vec3& camera_position) const override;
  bool reachable(const Pose& camera) const override;
  planning::MotionResult moveTo(const Pose& camera) override;
  planning::MotionResult moveStraight(const Pose& camera) override;
  planning::MotionResult servoTo(const Pose& camera, double max_joint_step) override;
  void updateObstacles(const map::RoiMap& map) override;
  /// Back the way the arm came: the last motion retraced (no search, so no planning time limit
  /// spent on a way out that may not exist), which a later retreat continues one motion further
  /// back. When that way is blocked (the map has seen more since) or there is none, plans to the
  /// model's retreat configurations in turn (robot::RobotModel::retreatConfigurations) and
  /// executes the first one reached; refused when the arm is at all of them already.
  planning::MotionResult retreat() override;

  /// Plans a collision-free motion from where the arm is to `camera` without carrying it out, so
  /// that a caller can see it exists before committing to what comes before it (a change of aisle).
  robot::MotionPlan planTo(const Pose& camera) { return planner_.planToCamera(configuration(), camera); }
  /// Carries out `plan` (made by planTo from where the arm still is), kept as the way back.
  planning::MotionResult carryOutPlan(const robot::MotionPlan& plan) { return carryOut(plan); }
  /// Plans a motion to the configuration `goal` and carries it out (e.g. the trolley's travel
  /// posture before it changes aisle); not kept as a way back.
  planning::MotionResult moveToConfiguration(const robot::Configuration& goal) {
    return carryOut(planner_.planToConfiguration(configuration(), goal), false);
  }
  /// The arm was set down elsewhere without a motion (a trolley put into another aisle): clears
  /// the map's voxels around its new posture from the obstacles, as updateObstacles does, and
  /// forgets the way it came.
  void settledElsewhere();

  const robot::RobotModel& model() const { return model_; }
  /// Starts the motion planner's query sequence again from `seed` and forgets the way the arm
  /// came (a session reset: it then plans as a new arm would, from where it stands).
  void reseedMotionPlanning(std::uint64_t seed) {
    planner_.reseed(seed);
    came_by_.clear();
  }
  /// Where the arm is now.
  virtual robot::Configuration configuration() const = 0;

 protected:
  /// Carries out a planned motion; "" when the arm got to its end, else why not.
  virtual std::string execute(const robot::MotionPlan& plan) = 0;

 private:
  /// Executes `plan`; `forward` motions are kept as the way back.
  planning::MotionResult carryOut(const robot::MotionPlan& plan, bool forward = true);

  /// How many of the latest motions the arm remembers for retreats: far more than retreats in
  /// a row ever walk back, and a bound on memory in a long session.
  static constexpr std::size_t kRetraceDepth = 64;

  robot::RobotModel model_;
  robot::Workspace workspace_;
  robot::ObstacleGrid structure_;  ///< static boxes only
  /// Structure + the map's occupied voxels, kept up to date where the map changed (its change
  /// log): the whole map is walked only for a new map or a change everywhere.
  robot::ObstacleGrid map_obstacles_;
  map::MapChangeCursor map_changes_;  ///< what changed in the map since map_obstacles_ was made
  robot::ObstacleGrid obstacles_;  ///< map_obstacles_ with the arm's own surroundings cleared
  robot::MotionPlanner planner_;
  /// The latest forward motions, oldest first; a retreat retraces and drops the newest.
  std::deque<robot::Trajectory> came_by_;
};

}  // namespace fruitcover::session
