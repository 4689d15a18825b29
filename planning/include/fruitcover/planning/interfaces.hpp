#pragma once
/// @file
/// The only ways the planners see the world: a robot that moves the camera and a source of
/// observations. The simulator implements both; a real arm and camera driver can implement them
/// the same way, so the planner core never depends on the simulator.

#include "fruitcover/core/geometry.hpp"
#include "fruitcover/map/roi_map.hpp"
#include "fruitcover/sensor/frame.hpp"

#include <exception>
#include <optional>
#include <string>

namespace fruitcover::planning {

/// What one executed (or refused) motion cost.
struct MotionResult {
  bool ok = false;
  std::string failure;        ///< why not, when !ok (e.g. "unreachable", "timed out")
  double duration_s = 0.0;    ///< trajectory duration: what the plan-length budget counts
  /// Of duration_s, the time beyond what the arm's joints alone take: the rail or gantry moving
  /// (0 on a static base, and for a robot that does not tell them apart).
  double base_s = 0.0;
  double transfer_s = 0.0;    ///< of base_s, a change of aisle's (0 unless the motion changed aisles)
  double joint_length = 0.0;  ///< L1 joint-space length (rad, plus m for a gantry)
  double planning_s = 0.0;    ///< wall time spent planning
  bool timed_out = false;     ///< the motion planner ran out of its time limit (no path found)
};

/// Runs one of the robot's motions (`[&] { return robot.moveTo(pose); }`, a retreat, …) and turns
/// an exception into a refused motion: a robot implementation that throws must not end a
/// planner's loop.
template <class Motion>
MotionResult withoutThrowing(Motion&& motion) {
  try {
    return motion();
  } catch (const std::exception& e) {
    MotionResult refused;
    refused.failure = std::string("robot error: ") + e.what();
    return refused;
  }
}

/// The arm carrying the cameras, as the planner may use it.
class RobotInterface {
 public:
  virtual ~RobotInterface() = default;
  /// Where the RGB-D camera (and the array's centre camera) is now.
  virtual Pose cameraPose() const = 0;
  /// Fast test: the camera position lies in the arm's sampled workspace.
  virtual bool inWorkspace(const Vec3& camera_position) const = 0;
  /// Some arm configuration within the limits puts the camera at `camera` (collisions not checked).
  virtual bool reachable(const Pose& camera) const = 0;
  /// Plans a collision-free motion to `camera` and, when one exists, executes it (changing aisles
  /// when only the other aisle reaches it).
  virtual MotionResult moveTo(const Pose& camera) = 0;
  /// A short straight camera move to `camera` (3D Move to See), falling back to planning.
  virtual MotionResult moveStraight(const Pose& camera) = 0;
  /// A small camera step as a servoing arm makes it: the configuration nearest the arm's now,
  /// reached on one straight joint-space segment, no search; refused when that configuration is
  /// more than `max_joint_step` away on a joint or the segment collides. A robot that cannot
  /// servo makes the straight move instead (the default).
  virtual MotionResult servoTo(const Pose& camera, double /*max_joint_step*/) { return moveStraight(camera); }
  /// The aisles of the row the arm's trolley works in (2: a rail on each side of the row), and
  /// the one it is in now (0: the plants' −y side, 1: the +y side). A robot that is not on a
  /// rail has one.
  virtual int aisles() const { return 1; }
  virtual int aisle() const { return 0; }
  /// Plan duration a motion to `camera` spends changing aisles (s): 0 when the arm reaches it
  /// from the aisle it is in, or cannot reach it at all.
  virtual double transferSeconds(const Pose& /*camera*/) const { return 0.0; }
  /// The map changed: motion planning must avoid its occupied voxels from now on.
  virtual void updateObstacles(const map::RoiMap& map) = 0;
  /// Plans a motion to a posture clear of the plants (the arm's start posture, e.g.) and executes
  /// it: the planner's last resort when it reaches no view from where the arm is. A robot without
  /// such a posture says so (the default).
  virtual MotionResult retreat() {
    MotionResult none;
    none.failure = "this robot has no retreat posture";
    return none;
  }
};

/// One observation at the camera's current pose.
struct Observation {
  sensor::RgbdFrame frame;                  ///< RGB-D camera
  std::optional<sensor::ArrayImages> array;  ///< the 3×3 array's colour images, when it has them
};

/// The cameras, as the planner may use them.
class ObservationSource {
 public:
  virtual ~ObservationSource() = default;
  /// The images taken at the camera's current pose.
  virtual Observation observe() = 0;
};

}  // namespace fruitcover::planning
