#include "common.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/map/roi_map.hpp"
#include "fruitcover/perception/scan_builder.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/renderer/renderer.hpp"
#include "fruitcover/session/run_config.hpp"
#include "fruitcover/sim/trial.hpp"
#ifdef FRUITCOVER_HAVE_ROS_BAG
#include "fruitcover/ros_bridge/convert.hpp"
#include "fruitcover/ros_nodes/rgbd_bag.hpp"
#endif

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <chrono>
#include <fstream>
#include <sstream>

namespace fruitcover::cli {
namespace {

std::vector<Pose> readViews(const std::string& path) { return parseViews(readFile(path), path); }

// What `map --bag` reads besides the bag.
struct BagOptions {
  std::string bag;
  std::string topics;  // COLOR,DEPTH,INFO
  std::string world_frame = "world";
  std::string configuration_topic = "/fruitcover_planner/configuration";
  std::vector<std::string> config_files;
  std::vector<std::string> sets;
  std::string fruits;
  std::string metrics;
  double min_interval = 0.0;
};

#ifdef FRUITCOVER_HAVE_ROS_BAG
// The run configuration a recorded map is built with: the one the planner recorded in the bag
// (so that a replay gives the live map), else the defaults; then --config files, then --set.
session::RunConfig bagRunConfig(const BagOptions& o, const std::string& recorded) {
  session::RunConfig config;
  std::string source = "defaults";
  if (!recorded.empty()) {
    ConfigReader::read(YamlField::fromString(recorded, fmt::format("{} {}", o.bag, o.configuration_topic)), config);
    source = fmt::format("{} {}", o.bag, o.configuration_topic);
  }
  for (const std::string& file : o.config_files) {
    const YamlField field = YamlField::loadFile(file);
    if (!field.node().IsMap()) field.fail("expected a map of configuration sections");
    YAML::Node sections = YAML::Clone(field.node());
    sections.remove("scene");
    sections.remove("simulator");
    ConfigReader::read(YamlField(sections, file, ""), config);
    source = file;
  }
  for (const std::string& text : o.sets) {
    ConfigReader::read(YamlField::fromString(assignmentAsYaml(text, "--set"), fmt::format("--set {}", text)), config);
  }
  ConfigChecker::check(config, source);
  config.validate(source);
  return config;
}
#endif

int readBagIntoMap(const BagOptions& o, const SceneOptions& scene_options, bool scene_given, const std::string& out,
                   const std::string& ply, const std::string& bt);

// A bag the reader cannot use (not a bag, cut, no such topic) is a file the user gave: exit 2.
int runMapFromBag(const BagOptions& o, const SceneOptions& scene_options, bool scene_given, const std::string& out,
                  const std::string& ply, const std::string& bt) {
#ifdef FRUITCOVER_HAVE_ROS_BAG
  try {
    return readBagIntoMap(o, scene_options, scene_given, out, ply, bt);
  } catch (const ros_nodes::BagError& e) {
    throw InputError(e.what());
  }
#else
  return readBagIntoMap(o, scene_options, scene_given, out, ply, bt);
#endif
}

int readBagIntoMap(const BagOptions& o, const SceneOptions& scene_options, bool scene_given, const std::string& out,
                   const std::string& ply, const std::string& bt) {
#ifdef FRUITCOVER_HAVE_ROS_BAG
  requireReadableFile(o.bag);
  for (const std::string* file : {&out, &ply, &bt, &o.fruits, &o.metrics}) {
    if (!file->empty()) requireWritableFile(*file);
  }
  ros_nodes::RgbdBagTopics topics;
  if (!o.topics.empty()) {
    std::vector<std::string> names;
    std::stringstream list(o.topics);
    for (std::string name; std::getline(list, name, ',');) names.push_back(name);
    if (names.size() != 3) throw InputError(fmt::format("--topics {}: expected COLOR,DEPTH,CAMERA_INFO", o.topics));
    topics.color = names[0];
    topics.depth = names[1];
    topics.info = names[2];
  }
  topics.world_frame = o.world_frame;
  topics.min_interval_s = o.min_interval;
  const std::string recorded = ros_nodes::readBagString(o.bag, o.configuration_topic);
  const session::RunConfig config = bagRunConfig(o, recorded);
  spdlog::info("{}: map and perception parameters from {}", o.bag,
               recorded.empty() ? "the defaults (no recorded configuration)" : o.configuration_topic);
  fruits::FruitMap roi_map(config.planner.map);
  const perception::ScanBuilder scans(config.planner.detector, config.planner.map.resolution, config.planner.segmentation);
  fmt::print("{:>5} {:>14} {:>9} {:>9} {:>10}\n", "frame", "stamp", "points", "roi pts", "insert ms");
  int frames = 0;
  const ros_nodes::RgbdBagSummary summary = ros_nodes::readRgbdBag(
      o.bag, topics, [&](const ros_bridge::RgbdMsg& message, double stamp) {
        const auto t0 = std::chrono::steady_clock::now();
        const sensor::RgbdFrame frame = ros_bridge::rgbdFrameFrom(message, config.camera, fmt::format("{} frame", o.bag));
        const LabelledScan cloud = scans.build(frame);
        roi_map.insert(cloud);
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        fmt::print("{:>5} {:>14.3f} {:>9} {:>9} {:>10.1f}\n", ++frames, stamp, cloud.size(), cloud.roiCount(), ms);
      });
  if (summary.frames == 0) {
    throw InputError(fmt::format("{}: no observation: {} colour images without depth or camera info within {} s, {} "
                                 "without a camera pose in {} (tf)", o.bag, summary.unmatched, topics.max_skew_s,
                                 summary.no_tf, topics.world_frame));
  }
  const std::vector<fruits::FruitInstance> fruits = roi_map.fruitInstances();
  const map::MapCounts counts = roi_map.roi().counts();
  fmt::print("{} observations ({} unmatched, {} without tf, {} thinned); known voxels {}, occupied {}, ROI voxels {}, "
             "fruits {}\n", summary.frames, summary.unmatched, summary.no_tf, summary.thinned, counts.known_voxels,
             counts.occupied_voxels, counts.roi_voxels, fruits.size());
  std::vector<eval::InstanceScore> scores;
  if (scene_given) {
    scene::MeshLibrary meshes;
    const scene::Scene s = scene::loadScene(scene_options.request(), meshes);
    const eval::Metrics metrics = eval::Evaluator(scene::extractGroundTruth(s), roi_map.roi().resolution()).evaluate(roi_map);
    scores = metrics.instance_scores;
    const std::string json = sim::metricsJson(metrics).dump(2) + "\n";
    fmt::print("{}", json);
    if (!o.metrics.empty()) writeFileAtomic(o.metrics, json);
  } else if (!o.metrics.empty()) {
    throw InputError("--metrics needs the scene the bag was recorded in (--world or --scenario)");
  }
  roi_map.roi().save(out);
  if (!ply.empty()) roi_map.exportPly(ply);
  if (!bt.empty()) roi_map.roi().exportBinaryOcTree(bt);
  if (!o.fruits.empty()) writeFileAtomic(o.fruits, eval::fruitsCsv(fruits, scores));
  spdlog::info("wrote {}", out);
  return 0;
#else
  (void)o, (void)scene_options, (void)scene_given, (void)out, (void)ply, (void)bt;
  throw InputError("--bag: this fruitcover was built without ROS 1 (rosbag); configure with -DFRUITCOVER_ROS=ON");
#endif
}

}  // namespace

CommandRunner addMapCommand(CLI::App& app) {
  CLI::App* command = app.add_subcommand(
      "map", "Render each view of a views file, insert it into the ROI octree and save the map (.ot)");
  auto options = std::make_shared<SceneOptions>();
  auto views_file = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto ply = std::make_shared<std::string>();
  auto bt = std::make_shared<std::string>();
  auto resolution = std::make_shared<double>(0.01);
  auto config = std::make_shared<std::string>();
  options->add(*command);
  auto bag = std::make_shared<BagOptions>();
  CLI::Option* views_option =
      command->add_option("--views", *views_file, "text file with one camera \"ex ey ez tx ty tz\" per line (rendered in the scene)");
  CLI::Option* bag_option = command->add_option(
      "--bag", bag->bag, "build the map from a rosbag's RGB-D images instead (recorded by fruitcover_ros_planner or on a robot); "
                         "a scene given too evaluates the map against its ground truth");
  views_option->excludes(bag_option);
  command->add_option("--topics", bag->topics,
                      "with --bag: COLOR,DEPTH,CAMERA_INFO topics (default: the planner's /fruitcover_planner/observation/*)")
      ->needs(bag_option);
  command->add_option("--world-frame", bag->world_frame, "with --bag: the tf frame the map is built in")
      ->capture_default_str()->needs(bag_option);
  command->add_option("--min-interval", bag->min_interval,
                      "with --bag: skip frames closer in time than this to the last one used (s; a raw camera recording "
                      "at 15 Hz needs far fewer frames)")
      ->capture_default_str()->check(finiteRange(0.0, 3600.0))->needs(bag_option);
  command->add_option("--config", bag->config_files,
                      "with --bag: run configuration(s) for the map and perception parameters (default: the one recorded in the bag)")
      ->check(CLI::ExistingFile)->needs(bag_option);
  command->add_option("--set", bag->sets, "with --bag: override one value, SECTION.KEY=VALUE; repeatable")->needs(bag_option);
  command->add_option("--fruits", bag->fruits, "with --bag: write the fruit list (fruits.csv as `run` writes it)")->needs(bag_option);
  command->add_option("--metrics", bag->metrics, "with --bag and a scene: write the metrics as JSON")->needs(bag_option);
  command->add_option("--out", *out, "output map (.ot: occupancy and ROI log-odds)")->required();
  command->add_option("--ply", *ply, "also write the occupied voxels as PLY (ROI voxels red)");
  command->add_option("--bt", *bt, "also write a standard OctoMap binary tree (.bt) for octovis");
  command->add_option("--resolution", *resolution, "voxel size in metres")->capture_default_str()->check(
      finiteRange(0.001, 1.0));
  command->add_option("--map-config", *config,
                      "YAML with map parameters (resolution, prob_hit, prob_miss, clamp_min, clamp_max, roi_hit, "
                      "roi_miss, roi_threshold, proximity_max_distance, proximity_resolution); its resolution overrides --resolution");
  return [=]() {
    if (!bag->bag.empty()) {
      if (!config->empty()) {
        throw InputError("--map-config: with --bag the map parameters come from the run configuration (--config, --set)");
      }
      const bool scene_given = !options->world.empty() || !options->scenario.empty();
      return runMapFromBag(*bag, *options, scene_given, *out, *ply, *bt);
    }
    if (views_file->empty()) throw InputError("give --views FILE (render views in a scene) or --bag FILE (recorded images)");
    const std::vector<Pose> views = readViews(*views_file);
    for (const std::string* file : {out.get(), ply.get(), bt.get()}) {
      if (!file->empty()) requireWritableFile(*file);
    }
    scene::MeshLibrary meshes;
    const scene::Scene s = scene::loadScene(options->request(), meshes);
    const scene::GroundTruth truth = scene::extractGroundTruth(s);
    const sensor::Renderer renderer(s, truth);
    fruits::FruitMapParams params;
    params.resolution = *resolution;
    if (!config->empty()) {
      ConfigReader::read(YamlField::loadFile(*config), params);
      params.validate(*config);
    }
    fruits::FruitMap roi_map(params);
    const perception::ScanBuilder scans(perception::RoiDetectorParams::globalPlanner(), roi_map.roi().resolution());
    fmt::print("{:>5} {:>9} {:>9} {:>10} {:>10} {:>10} {:>10}\n", "view", "points", "roi pts", "render ms",
               "insert ms", "raycast ms", "update ms");
    for (std::size_t i = 0; i < views.size(); ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      const sensor::RgbdFrame frame = renderer.renderRgbd(views[i]).frame;
      const auto t1 = std::chrono::steady_clock::now();
      const LabelledScan cloud = scans.build(frame);
      const map::InsertStats stats = roi_map.insert(cloud);
      const auto t2 = std::chrono::steady_clock::now();
      fmt::print("{:>5} {:>9} {:>9} {:>10.1f} {:>10.1f} {:>10.1f} {:>10.1f}\n", i + 1, cloud.size(), cloud.roiCount(),
                 std::chrono::duration<double, std::milli>(t1 - t0).count(),
                 std::chrono::duration<double, std::milli>(t2 - t1).count(), stats.raycast_ms, stats.update_ms);
    }
    const map::MapCounts counts = roi_map.roi().counts();
    const std::vector<map::RoiCluster> clusters = roi_map.roi().clusters(10);
    fmt::print("known voxels {}, occupied {}, ROI voxels {}, clusters {} (ground truth: {} fruits)\n",
               counts.known_voxels, counts.occupied_voxels, counts.roi_voxels, clusters.size(), truth.fruits.size());
    roi_map.roi().save(*out);
    if (!ply->empty()) {
      roi_map.exportPly(*ply);
    }
    if (!bt->empty()) {
      roi_map.roi().exportBinaryOcTree(*bt);
    }
    spdlog::info("wrote {}", *out);
    return 0;
  };
}

}  // namespace fruitcover::cli
