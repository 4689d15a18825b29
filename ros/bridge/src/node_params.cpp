#include "fruitcover/ros_bridge/node_params.hpp"

#include "fruitcover/core/config.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/core/yaml_fields.hpp"

#include <fmt/format.h>

#include <yaml-cpp/yaml.h>

namespace fruitcover::ros_bridge {
namespace {

// The declarations: one visit per parameter, as every configuration section declares its keys.
struct DeclaredPlannerParams {
  PlannerNodeParams p;

  template <class Archive>
  void serialize(Archive& a) {
    a.visit("config", p.config,
            "the run configuration (as `fruitcover run --config`; `fruitcover config` prints a commented one); it must "
            "set `global_planner.sampling_region`");
    a.visit("overrides", p.overrides, "`section.key=value` strings, as `run --set` (a list, or its YAML text)");
    a.visit("structure_world", p.structure_world, "static structure the arm must avoid besides the map: a world file");
    a.visit("structure_scenario", p.structure_scenario, "... or a built-in scenario's structure");
    a.visit("model_paths", p.model_paths, "Gazebo model folders for the structure world's model:// URIs");
    a.visit("world_frame", p.world_frame, "the map's frame");
    a.visit("base_frame", p.base_frame, "the arm's base; a static base's pose in the world is looked up once at start");
    a.visit("trajectory_topic", p.trajectory_topic, "where motions go (the UR driver's default controller)");
    a.visit("trajectory_period", p.trajectory_period, "s between trajectory points", Range{0.001, 1.0});
    a.visit("joint_tolerance", p.joint_tolerance, "rad (m for gantry axes): arrived when every joint is this close to the end",
            Range{1e-6, 0.5});
    a.visit("arrival_timeout", p.arrival_timeout, "s allowed beyond the trajectory's duration; then the motion counts as failed",
            Range{1e-3, 600.0});
    a.visit("settle_time", p.settle_time, "s after arrival before an image counts as an observation", Range{0.0, 10.0});
    a.visit("observation_timeout", p.observation_timeout, "s to wait for images and tf", Range{1e-3, 600.0});
    a.visit("dry_run", p.dry_run, "publish plans on `~planned_trajectory` only, never command the arm");
    a.visit("auto_start", p.auto_start, "start at once (else wait for `~start`)");
    a.visit("exit_when_finished", p.exit_when_finished, "exit with status 0 when the budget is spent");
    a.visit("output_dir", p.output_dir,
            "folder for configuration.yaml (at start), map.ot, fruits.csv, steps.csv, latency.json (at the end)");
    a.visit("record_bag", p.record_bag, "record the session to this rosbag (\"\" = no recording)");
    a.visit("map_file", p.map_file,
            "what `~save_map` writes (.ot with ROI log-odds, .bt standard OctoMap; read again at each call)");
    a.visit("cloud_topic", p.cloud_topic,
            "an organized `sensor_msgs/PointCloud2` (x, y, z in the camera's optical frame, packed `rgb`, one point per pixel "
            "of the configured camera) instead of the colour, depth and camera-info topics (\"\" = the images)");
    a.visit("lazy_subscriptions", p.lazy_subscriptions,
            "subscribe to the images only while observing: no image traffic (tens of MB/s) while the planner computes; "
            "false keeps them subscribed (for drivers slow to start a stream)");
  }
};

struct DeclaredSimParams {
  SimNodeParams p;

  template <class Archive>
  void serialize(Archive& a) {
    a.visit("config", p.config, "a trial configuration as `fruitcover run` takes it (\"\" = defaults: scenario paper-1)");
    a.visit("overrides", p.overrides, "`section.key=value` strings, as `run --set` (a list, or its YAML text)");
    a.visit("clock", p.clock, "`wall`, or `sim`: publishes `/clock` and sets `/use_sim_time` (start the simulator first)",
            Choices{{"wall", "sim"}});
    a.visit("real_time_factor", p.real_time_factor, "simulated seconds per wall second (sim clock)", Range{1e-3, 100.0});
    a.visit("joint_state_rate", p.joint_state_rate, "Hz of the joint states, tf and the simulation tick", Range{1.0, 1000.0});
    a.visit("rgbd_rate", p.rgbd_rate, "Hz of the RGB-D images (at most joint_state_rate)", Range{1e-3, 1000.0});
    a.visit("array_rate", p.array_rate, "Hz of the camera array's images (0: no array; at most joint_state_rate)",
            Range{0.0, 1000.0});
    a.visit("render_while_moving", p.render_while_moving, "false: no images while the arm moves (saves CPU)");
    a.visit("write_config", p.write_config, "write the configuration resolved against the scene here, for the planner's `config`");
    a.visit("world_frame", p.world_frame, "tf name of the world");
    a.visit("base_frame", p.base_frame, "tf name of the arm's base");
    a.visit("camera_frame", p.camera_frame, "tf name of the RGB-D camera's optical frame");
    a.visit("array_frame", p.array_frame, "tf name of the camera array's centre optical frame");
    a.visit("trajectory_topic", p.trajectory_topic, "where the simulated arm takes its motions");
  }
};

// The parameters as a YAML map, so that ConfigReader checks them as it checks a file: names,
// types, ranges. A list parameter given as text (`_overrides:="['a=b']"`) is read as YAML.
YamlField asYaml(const std::string& node, const ParamList& params, const ConfigNode& declared) {
  YAML::Node map(YAML::NodeType::Map);
  for (const auto& [name, value] : params) {
    const ConfigNode* declaration = declared.find(name);
    const bool list = declaration != nullptr && declaration->kind == ConfigNode::Kind::StringList;
    std::visit(
        [&](const auto& v) {
          using V = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<V, std::vector<std::string>>) {
            YAML::Node sequence(YAML::NodeType::Sequence);
            for (const std::string& item : v) sequence.push_back(item);
            map[name] = sequence;
          } else if constexpr (std::is_same_v<V, std::string>) {
            if (list) {
              try {
                map[name] = YamlField::fromString(v, node + ": " + name).node();  // bounded (aliases)
              } catch (const InputError&) {
                throw ParamError(fmt::format("{}: {}: expected a list of strings or its YAML text, got '{}'", node, name, v));
              }
            } else {
              map[name] = v;
            }
          } else {
            map[name] = v;  // bool, int, double
          }
        },
        value);
  }
  return YamlField(map, node, "");
}

template <class Declared>
auto readParams(const std::string& node, const ParamList& params) {
  Declared declared;
  const ConfigNode tree = ConfigWriter::tree(declared);
  try {
    ConfigReader::read(asYaml(node, params, tree), declared);
  } catch (const InputError& e) {
    throw ParamError(e.what());
  }
  return declared.p;
}

template <class Declared>
std::string markdown() {
  return "| parameter | default | allowed | what |\n|---|---|---|---|\n" + toMarkdownRows(ConfigWriter::tree(Declared{}), "");
}

}  // namespace

PlannerNodeParams readPlannerNodeParams(const std::string& node, const ParamList& params) {
  return readParams<DeclaredPlannerParams>(node, params);
}

SimNodeParams readSimNodeParams(const std::string& node, const ParamList& params) {
  SimNodeParams p = readParams<DeclaredSimParams>(node, params);
  if (p.rgbd_rate > p.joint_state_rate) {
    throw ParamError(fmt::format("{}: rgbd_rate: expected at most joint_state_rate ({} Hz), got {}", node, p.joint_state_rate,
                                 p.rgbd_rate));
  }
  if (p.array_rate > p.joint_state_rate) {
    throw ParamError(fmt::format("{}: array_rate: expected at most joint_state_rate ({} Hz), got {}", node, p.joint_state_rate,
                                 p.array_rate));
  }
  return p;
}

std::string plannerNodeParamsMarkdown() { return markdown<DeclaredPlannerParams>(); }
std::string simNodeParamsMarkdown() { return markdown<DeclaredSimParams>(); }

}  // namespace fruitcover::ros_bridge
