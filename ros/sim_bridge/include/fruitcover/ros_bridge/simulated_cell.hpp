#pragma once
/// @file
/// The simulator as a robot for the ROS simulator node (C++17-clean, like messages.hpp): a UR arm
/// on its base in a scene, with an RGB-D camera and the camera array, that executes joint
/// trajectories in time and renders what its cameras see at its current joints.

#include "fruitcover/ros_bridge/messages.hpp"
#include "fruitcover/ros_bridge/session.hpp"

#include <memory>
#include <string>
#include <vector>

namespace fruitcover::ros_bridge {

/// What a simulated cell is made of: a trial configuration, as `fruitcover run --config` takes it.
struct CellOptions {
  std::string config_file;             ///< "" = the defaults (scenario paper-1)
  std::vector<std::string> overrides;  ///< "section.key=value", as `run --set`
};

/// The simulated robot cell. Time is the caller's (simulated or wall clock), in seconds.
class SimulatedCell {
 public:
  /// Loads the scene and the arm; std::runtime_error naming the file and field on bad input.
  explicit SimulatedCell(const CellOptions& options);
  ~SimulatedCell();
  SimulatedCell(const SimulatedCell&) = delete;
  SimulatedCell& operator=(const SimulatedCell&) = delete;

  std::vector<std::string> jointNames() const;
  /// The configuration the cell runs after resolving it against its scene (base, sampling region):
  /// what the planner node should read to plan for this cell.
  std::string configurationYaml() const;

  /// Starts executing `trajectory` at time `now` (its points' times count from `now`); a
  /// trajectory whose joints, sizes or times do not fit is refused with std::runtime_error and
  /// leaves the arm where it is. A new trajectory replaces one under way.
  void execute(const JointTrajectoryMsg& trajectory, double now);
  /// Moves the arm to where its trajectory puts it at `now` (cubic Hermite between points).
  void advance(double now);
  bool moving() const;
  JointStateMsg jointState() const;

  /// The RGB-D camera's and the array's images at the current joints.
  RgbdMsg renderRgbd();
  ArrayMsg renderArray() const;
  /// tf: the static base's base_link in the world, and the RGB-D camera's optical frame.
  TransformMsg worldFromBaseLink() const;
  TransformMsg worldFromOptical() const;
  /// The RGB-D camera's optical frame in base_link (what the arm's tf chain gives); the array's
  /// centre camera is there too.
  TransformMsg baseLinkFromOptical() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fruitcover::ros_bridge
