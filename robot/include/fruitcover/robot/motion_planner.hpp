#pragma once
/// @file
/// Collision-free motion planning for the robot with OMPL (RRTConnect in joint space) and a time
/// parameterisation within the joint velocity and acceleration limits.

#include "fruitcover/core/parameters.hpp"
#include "fruitcover/robot/collision.hpp"
#include "fruitcover/robot/robot_model.hpp"

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace fruitcover::robot {

/// Why a motion could not be planned.
enum class PlanFailure { None, InvalidInput, Unreachable, StartInCollision, GoalInCollision, TimedOut, Blocked };
std::string toString(PlanFailure failure);

/// A timed joint-space trajectory: straight joint-space segments, each with a synchronised
/// trapezoidal (rest-to-rest) velocity profile scaled so that every joint stays within its
/// velocity and acceleration limits; a dense path (straight camera moves) is one profile along
/// its arc length.
class Trajectory {
 public:
  Trajectory() = default;
  /// Rest-to-rest through every waypoint.
  static Trajectory throughWaypoints(const std::vector<Configuration>& waypoints, const Eigen::VectorXd& max_velocity,
                                     const Eigen::VectorXd& max_acceleration);
  /// One profile along the whole (dense, smooth) path.
  static Trajectory alongPath(const std::vector<Configuration>& path, const Eigen::VectorXd& max_velocity,
                              const Eigen::VectorXd& max_acceleration);

  double duration() const;
  /// Σ |Δq| over joints and segments (rad for the arm; gantry metres included).
  double jointLength() const;
  Configuration position(double t) const;
  Configuration velocity(double t) const;
  Configuration acceleration(double t) const;
  const std::vector<Configuration>& waypoints() const { return waypoints_; }
  bool empty() const { return waypoints_.empty(); }
  /// True for one profile along a dense path (alongPath), false for rest-to-rest waypoints.
  bool followsPath() const { return !arc_.empty(); }

 private:
  struct Profile {
    double duration = 0.0;
    double peak = 0.0;    // peak of ds/dt (s from 0 to 1)
    double accel = 0.0;   // d²s/dt² during ramps
    double ramp = 0.0;    // ramp duration
  };
  static Profile makeProfile(double max_rate, double max_accel);
  // Normalised progress s, ds/dt, d²s/dt² at time t of a profile.
  static void evaluate(const Profile& p, double t, double& s, double& ds, double& dds);
  std::size_t pieceAt(double& t) const;
  // Position, velocity and acceleration at t (any may be null).
  void sample(double t, Configuration* q, Configuration* dq, Configuration* ddq) const;

  std::vector<Configuration> waypoints_;
  std::vector<double> arc_;        // cumulative arc length at waypoints (alongPath), empty otherwise
  std::vector<Profile> profiles_;  // one per segment, or one for the whole path
};

/// A planned motion.
struct MotionPlan {
  PlanFailure failure = PlanFailure::None;
  std::string message;
  Trajectory trajectory;
  double planning_seconds = 0.0;

  bool ok() const { return failure == PlanFailure::None; }
  double duration() const { return trajectory.duration(); }
  double jointLength() const { return trajectory.jointLength(); }
  Configuration goal() const { return trajectory.waypoints().back(); }
};

/// Planner settings; defaults are REFERENCE §5.
struct PlannerSettings {
  double time_limit = 5.0;             ///< seconds per query (RRTConnect)
  double camera_step = 0.01;           ///< collision checks every ≤ 1 cm of camera motion
  double straight_step = 0.005;        ///< interpolation step of straight camera moves (m)
  std::size_t max_goal_candidates = 16; ///< valid IK solutions (with windings) given to RRTConnect, nearest first
  double rrt_range = 0.6;              ///< RRTConnect step in joint space (rad); OMPL's default is ~3 here
  /// Fractions of the joints' velocity and acceleration limits the trajectories use: below 1 on a
  /// real arm's first runs (as MoveIt's scaling factors), 1 in trials (the paper's timing).
  double velocity_scaling = 1.0;
  double acceleration_scaling = 1.0;

  template <class Archive>
  void serialize(Archive& a) {
    a.visit("time_limit", time_limit, "planning time limit per query (s); a safety net, results do not depend on it",
            Range{0.01, 3600.0});
    a.visit("camera_step", camera_step, "collision checks at most this far apart along the camera's path (m)",
            Range{0.0005, 0.5});
    a.visit("straight_step", straight_step, "interpolation step of straight camera moves (m)", Range{0.0005, 0.5});
    a.visit("max_goal_candidates", max_goal_candidates, "valid IK solutions given to RRTConnect, nearest first",
            Range{1, 1000});
    a.visit("rrt_range", rrt_range, "RRTConnect step in joint space (rad)", Range{0.001, 10.0});
    a.visit("velocity_scaling", velocity_scaling, "fraction of the joints' velocity limits trajectories use (below 1 on a real arm's first runs)",
            Range{0.01, 1.0});
    a.visit("acceleration_scaling", acceleration_scaling, "fraction of the joints' acceleration limits trajectories use",
            Range{0.01, 1.0});
  }
};

/// Plans motions of one robot among the obstacles. Every query is deterministic: its generators
/// are seeded from the planner's own seed and the number of queries it answered since it was
/// seeded, whatever ran before in the process (no process-wide state), and the time limit is
/// only a safety net.
class MotionPlanner {
 public:
  /// `seed` starts the planner's query sequence (a trial passes its trial.seed).
  MotionPlanner(const RobotModel& robot, PlannerSettings settings = {}, std::uint64_t seed = 1);
  ~MotionPlanner();
  MotionPlanner(const MotionPlanner&) = delete;
  MotionPlanner& operator=(const MotionPlanner&) = delete;

  /// Starts the query sequence again from `seed` (an episode or session reset): the queries after
  /// it plan as those of a new planner with that seed.
  void reseed(std::uint64_t seed);

  /// The obstacles are the caller's (scene structure + map voxels), rebuilt as the map grows.
  void setObstacles(const ObstacleGrid* obstacles) { obstacles_ = obstacles; }
  const CollisionModel& collision() const { return collision_; }

  bool valid(const Configuration& c) const;
  /// True when every check along the straight joint-space segment, at most `camera_step` of
  /// camera motion apart, is valid.
  bool motionValid(const Configuration& a, const Configuration& b) const;

  /// A collision-free motion from `start` to a configuration whose camera is at `camera`.
  MotionPlan planToCamera(const Configuration& start, const Pose& camera) const;
  /// A collision-free motion between two configurations.
  MotionPlan planToConfiguration(const Configuration& start, const Configuration& goal) const;
  /// Moves the camera on a straight line to `camera` (position and orientation interpolated),
  /// solving IK along the way; falls back to planning when the line is blocked or leaves reach.
  MotionPlan straightCameraMove(const Configuration& start, const Pose& camera) const;
  /// A small camera step as a servoing arm makes it (3D Move to See on a real arm): the IK
  /// solution nearest `start` (seeded at it), reached on one straight joint-space segment checked
  /// for collision, rest to rest; no search. Refused — Unreachable when no solution lies within
  /// `max_joint_step` (rad, m for prismatic axes) of `start` on every joint (the nearest is
  /// another branch: not a small step), Blocked when the segment collides.
  MotionPlan servoCameraMove(const Configuration& start, const Pose& camera, double max_joint_step) const;
  /// The way `came_by` went, backwards, from `here` (where the arm is, near the trajectory's
  /// end) to its start, timed as `came_by` was; no search. Fails (Blocked) when a segment is in
  /// collision among today's obstacles: the map has seen more since the arm came that way.
  MotionPlan retrace(const Trajectory& came_by, const Configuration& here) const;
  /// How long `trajectory` would take with the base's prismatic axes (rail, gantry) held where
  /// they start: the arm joints' own share of its duration. The rest is time the base's slower
  /// axes add (a row planner's rail time; VMP's plan duration counts no rail moves).
  double armDuration(const Trajectory& trajectory) const;

 private:
  struct Ompl;
  RobotModel robot_;
  // Appends `c` and its equivalents with the base and wrist joints turned by ±2π within the limits.
  void appendWindings(const Configuration& c, std::vector<Configuration>& out) const;
  // Plans from a valid start to whichever of the valid `goals` RRTConnect reaches first.
  MotionPlan planToAnyOf(const Configuration& start, const std::vector<Configuration>& goals) const;
  // Seeds of a servo step's IK: the arm's configuration, and with a moving base the same posture
  // carried along by the camera's shift (within the axes' limits).
  std::vector<Configuration> servoSeeds(const Configuration& start, const Pose& camera) const;
  // `waypoints` timed as `like` was: one profile along a dense path, or rest to rest.
  Trajectory timedLike(const Trajectory& like, const std::vector<Configuration>& waypoints) const;
  // The joints' limits as the settings scale them.
  Eigen::VectorXd maxVelocity() const { return settings_.velocity_scaling * robot_.maxVelocity(); }
  Eigen::VectorXd maxAcceleration() const { return settings_.acceleration_scaling * robot_.maxAcceleration(); }

  PlannerSettings settings_;
  CollisionModel collision_;
  const ObstacleGrid* obstacles_ = nullptr;
  ObstacleGrid empty_obstacles_;
  std::unique_ptr<Ompl> ompl_;
  std::uint64_t seed_;
  /// Queries answered since the last seed; atomic because the planner's queries are const.
  mutable std::atomic<std::uint64_t> queries_{0};
};

}  // namespace fruitcover::robot
