#pragma once
/// @file
/// The ROS nodes' private parameters, declared once (src/node_params.cpp: name, type, default,
/// range or choices, description, with the same visit() as every configuration): the nodes read
/// them through readPlannerNodeParams / readSimNodeParams, which refuse an unknown `~` parameter,
/// a wrong type and a value out of range naming the parameter, and docs/ros.md's tables are
/// generated from the same declarations. C++17-clean, like messages.hpp: the nodes include it.

#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace fruitcover::ros_bridge {

/// A parameter's value as the ROS parameter server holds it (the XmlRpc types a node may get).
using ParamValue = std::variant<bool, int, double, std::string, std::vector<std::string>>;

/// A node's private parameters as it found them on the server: name (relative to the node's
/// namespace, "dry_run") and value.
using ParamList = std::vector<std::pair<std::string, ParamValue>>;

/// A parameter the node cannot take: unknown, of the wrong type or out of range. The message
/// names the node and the parameter; the nodes exit with status 2 on it.
class ParamError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// fruitcover_ros_planner's parameters (docs/ros.md, "The planner node").
struct PlannerNodeParams {
  std::string config;                  ///< the run configuration file, as `fruitcover run --config`
  std::vector<std::string> overrides;  ///< "section.key=value", as `run --set`
  std::string structure_world;         ///< static structure the arm must avoid (world file) ...
  std::string structure_scenario;      ///< ... or a built-in scenario's
  std::vector<std::string> model_paths;
  std::string world_frame = "world";
  std::string base_frame = "base_link";  ///< the arm's base (a static base's pose comes from tf)
  std::string trajectory_topic = "scaled_pos_joint_traj_controller/command";
  double trajectory_period = 0.05;   ///< s between trajectory points
  double joint_tolerance = 0.01;     ///< rad (m for gantry axes): arrived when every joint is this close
  double arrival_timeout = 10.0;     ///< s allowed beyond the trajectory's duration
  double settle_time = 0.1;          ///< s after arrival before an image counts as an observation
  double observation_timeout = 5.0;  ///< s to wait for images (and tf) after the request
  bool dry_run = false;              ///< publish plans on ~planned_trajectory only, never command the arm
  bool auto_start = true;            ///< start planning at once (else wait for ~start)
  bool exit_when_finished = false;   ///< exit (status 0) when the plan-duration budget is spent
  std::string output_dir;            ///< map.ot, fruits.csv, steps.csv, latency.json, configuration.yaml
  std::string record_bag;            ///< record the session to this rosbag ("" = no recording)
  std::string map_file = "fruitcover_map.ot";  ///< what ~save_map writes (.ot or .bt), read at each call
  std::string cloud_topic;           ///< an organized PointCloud2 instead of colour + depth + info ("" = images)
  bool lazy_subscriptions = true;    ///< subscribe to the images only while observing
};

/// fruitcover_ros_sim's parameters (docs/ros.md, "The simulator node").
struct SimNodeParams {
  std::string config;                  ///< trial configuration file ("" = defaults: scenario paper-1)
  std::vector<std::string> overrides;  ///< "section.key=value", as `run --set`
  std::string clock = "wall";          ///< wall | sim (publishes /clock)
  double real_time_factor = 1.0;       ///< sim clock: simulated seconds per wall second
  double joint_state_rate = 100.0;     ///< Hz, also the tf rate and the simulation tick
  double rgbd_rate = 15.0;             ///< Hz
  double array_rate = 5.0;             ///< Hz, 0 = no array
  bool render_while_moving = true;     ///< false: no images while the arm moves (saves CPU)
  std::string write_config;            ///< where to write the resolved configuration for the planner
  std::string world_frame = "world";
  std::string base_frame = "base_link";
  std::string camera_frame = "camera_color_optical_frame";
  std::string array_frame = "array_center_optical_frame";
  std::string trajectory_topic = "scaled_pos_joint_traj_controller/command";
};

/// Reads the planner node's parameters: each one found must be declared, of its type (an int is
/// taken for a number; `overrides` and `model_paths` also as the YAML text of a list, as
/// `_overrides:="['a=b']"` gives it) and in its range. `node` names the node in messages
/// ("/fruitcover_planner: dryrun: unknown field (expected one of: ...)"); ParamError otherwise.
PlannerNodeParams readPlannerNodeParams(const std::string& node, const ParamList& params);
/// The same for the simulator node (also rgbd_rate and array_rate at most joint_state_rate).
SimNodeParams readSimNodeParams(const std::string& node, const ParamList& params);

/// docs/ros.md's parameter tables: "| parameter | default | allowed | what |" rows with their header.
std::string plannerNodeParamsMarkdown();
std::string simNodeParamsMarkdown();

}  // namespace fruitcover::ros_bridge
