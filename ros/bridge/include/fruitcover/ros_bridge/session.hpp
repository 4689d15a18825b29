#pragma once
/// @file
/// A planner session driven from outside fruitcover: the ROS planner node (C++17) owns one and
/// reaches the arm and the cameras through the hooks it gives. Inside, the session is a
/// `planning::ViewpointPlanner` with a `session::PlannedArm` whose planned motions go out through
/// `RobotHooks::execute`, exactly as trials drive the simulator. C++17-clean, like messages.hpp.

#include "fruitcover/ros_bridge/messages.hpp"

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace fruitcover::ros_bridge {

/// The nine colour images of one camera-array capture, in array order (index 4 = centre), and
/// the centre camera's optical frame in the world; the other cameras' poses follow from the
/// array layout.
struct ArrayMsg {
  std::array<ImageMsg, 9> color;
  TransformMsg world_from_center_optical;
};

/// How a session reaches the robot. Each hook blocks until it has its answer.
struct RobotHooks {
  /// Sends a trajectory to the arm and waits until it arrived (or failed): "" on arrival, else why not.
  std::function<std::string(const JointTrajectoryMsg&)> execute;
  /// The arm's latest joint state (it must name every joint of `PlannerSession::jointNames()`).
  std::function<JointStateMsg()> joint_state;
  /// An RGB-D observation taken after the call (the arm at rest).
  std::function<RgbdMsg()> observe;
  /// The camera array's images after the call; empty when the robot has no array.
  std::function<std::optional<ArrayMsg>()> observe_array;
};

/// What a session is made of.
struct SessionOptions {
  /// A configuration file as `fruitcover run --config` takes it ("" = the defaults); its scene
  /// and simulator sections are the simulator's and are ignored.
  std::string config_file;
  /// "section.key=value" overrides after the file, as `run --set` takes them.
  std::vector<std::string> overrides;
  /// The static structure the arm must avoid, as a world file or a built-in scenario's name
  /// (both "" = none), with the world's model folders.
  std::string structure_world;
  std::string structure_scenario;
  std::vector<std::string> model_paths;
  /// The static base's `base_link` in the world (from tf); a gantry's comes from its joints.
  TransformMsg world_from_base_link;
  /// Spacing of the trajectory points sent to the arm (s).
  double trajectory_period = 0.05;
};

/// A viewpoint the global planner scored: where the camera's optical frame would be, the point
/// it looks at and its score.
struct ViewpointMsg {
  TransformMsg camera_optical;
  std::array<double, 3> target{};
  std::string kind;  ///< roi | exploration
  double gain = 0.0;
  double utility = 0.0;
};

/// What one step did.
struct StepMsg {
  bool moved = false;
  std::string kind;     ///< roi | exploration | m2s | random
  std::string message;  ///< the planner's one-line account
  double motion_duration_s = 0.0;
  double plan_duration_s = 0.0;  ///< summed over the session
  double integrate_ms = 0.0;     ///< wall time integrating the step's new observation into the map
  TransformMsg camera_optical;   ///< the camera's optical frame after the step
  bool has_chosen = false;       ///< a global-planner viewpoint was reached (`chosen` holds it)
  ViewpointMsg chosen;
  std::vector<ViewpointMsg> candidates;  ///< the list the global planner tried from, best first
};

/// One fruit instance of the map.
struct FruitMsg {
  int id = 0;
  std::array<double, 3> center{};
  std::array<double, 3> axes{};          ///< semi-axes (m) along the rotation's columns
  std::array<double, 4> rotation_xyzw{};
  double volume_m3 = 0.0;
  int voxels = 0;
  double surface_seen = 0.0;
};

/// A planner session. Construction checks the configuration (std::runtime_error naming the file
/// and the field) and computes or loads the arm's workspace.
class PlannerSession {
 public:
  PlannerSession(const SessionOptions& options, RobotHooks hooks);
  ~PlannerSession();
  PlannerSession(const PlannerSession&) = delete;
  PlannerSession& operator=(const PlannerSession&) = delete;

  /// Reads and checks the options' configuration alone (std::runtime_error naming the file and the
  /// field), so that a node reports bad input before it waits for the robot's tf.
  static void checkConfiguration(const SessionOptions& options);

  /// The arm's joints as the hooks name them (gantry axes first when it has them).
  std::vector<std::string> jointNames() const;
  /// The configured RGB-D camera's intrinsics (what a cloud-only camera's images are read with).
  CameraInfoMsg cameraInfo() const;
  /// The planner reads the camera array (3D Move to See): the observe_array hook is called.
  bool usesCameraArray() const;
  /// The configuration the session runs, as YAML (what config.yaml holds for a trial).
  std::string configurationYaml() const;
  /// Observes at the current pose and integrates it; call once before `step`.
  void start();
  /// One planner step: at most one motion, then its observation integrated.
  StepMsg step();
  /// Starts over: an empty map, no plan duration, the seed's first choices again; call `start` next.
  void reset();
  /// The summed plan duration reached the configured budget.
  bool finished() const;
  double planDuration() const;

  std::vector<MapPointMsg> mapCloud() const;
  std::vector<FruitMsg> fruits() const;
  /// Centres of the map's ROI frontier voxels (free voxels beside unknown next to fruit).
  std::vector<std::array<float, 3>> roiFrontiers() const;
  /// The map's voxel edge (m).
  double resolution() const;
  /// fruits.csv of the map's fruit instances (as `fruitcover run` writes it, without ground truth).
  std::string fruitsCsv() const;
  /// Saves the map: .ot (occupancy and ROI log-odds) or .bt (occupancy, for octovis), atomically.
  void saveMap(const std::string& path) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fruitcover::ros_bridge
