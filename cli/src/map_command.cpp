#include "common.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/map/roi_map.hpp"
#include "fruitcover/perception/scan_builder.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/sensor/renderer.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <fstream>

namespace fruitcover::cli {
namespace {

std::vector<Pose> readViews(const std::string& path) { return parseViews(readFile(path), path); }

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
  command->add_option("--views", *views_file, "text file with one camera \"ex ey ez tx ty tz\" per line")->required();
  command->add_option("--out", *out, "output map (.ot: occupancy and ROI log-odds)")->required();
  command->add_option("--ply", *ply, "also write the occupied voxels as PLY (ROI voxels red)");
  command->add_option("--bt", *bt, "also write a standard OctoMap binary tree (.bt) for octovis");
  command->add_option("--resolution", *resolution, "voxel size in metres")->capture_default_str()->check(
      finiteRange(0.001, 1.0));
  command->add_option("--map-config", *config,
                      "YAML with map parameters (resolution, prob_hit, prob_miss, clamp_min, clamp_max, roi_hit, "
                      "roi_miss, roi_threshold, proximity_max_distance, proximity_resolution); its resolution overrides --resolution");
  return [=]() {
    const std::vector<Pose> views = readViews(*views_file);
    for (const std::string* file : {out.get(), ply.get(), bt.get()}) {
      if (!file->empty()) requireWritableFile(*file);
    }
    scene::MeshLibrary meshes;
    const scene::Scene s = scene::loadScene(options->request(), meshes);
    const scene::GroundTruth truth = scene::extractGroundTruth(s);
    const sensor::Renderer renderer(s, truth);
    map::MapParams params;
    params.resolution = *resolution;
    if (!config->empty()) {
      ConfigReader::read(YamlField::loadFile(*config), params);
      params.validate(*config);
    }
    map::RoiMap roi_map(params);
    const perception::ScanBuilder scans(perception::RoiDetectorParams::globalPlanner(), roi_map.resolution());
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
    const map::MapCounts counts = roi_map.counts();
    const std::vector<map::RoiCluster> clusters = roi_map.clusters(10);
    fmt::print("known voxels {}, occupied {}, ROI voxels {}, clusters {} (ground truth: {} fruits)\n",
               counts.known_voxels, counts.occupied_voxels, counts.roi_voxels, clusters.size(), truth.fruits.size());
    roi_map.save(*out);
    if (!ply->empty()) {
      roi_map.exportPly(*ply);
    }
    if (!bt->empty()) {
      roi_map.exportBinaryOcTree(*bt);
    }
    spdlog::info("wrote {}", *out);
    return 0;
  };
}

}  // namespace fruitcover::cli
