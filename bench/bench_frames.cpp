// Frames shared by the map and planning benchmarks.

#include "bench_frames.hpp"

#include "fruitcover/core/constants.hpp"
#include "fruitcover/perception/scan_builder.hpp"
#include "fruitcover/perception/roi_detector.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/scene/sdf_loader.hpp"
#include "fruitcover/renderer/renderer.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <numbers>

namespace fruitcover::bench {
namespace {

// Ten views around the fruit plants of a shared world, at 0.4–0.6 m.
Frames renderFrames(const std::string& world_name) {
  const std::filesystem::path shared(FRUITCOVER_SHARED_DIR);
  if (!std::filesystem::is_directory(shared / "gazebo")) {
    std::fprintf(stderr, "benchmark: shared test data missing at %s\n", (shared / "gazebo").c_str());
    std::exit(2);
  }
  scene::MeshLibrary meshes;
  const scene::Scene world = scene::loadSdfWorld(shared / "gazebo/worlds" / (world_name + ".world"),
                                                 scene::ModelPath{{shared / "gazebo/models"}}, meshes);
  const scene::GroundTruth truth = scene::extractGroundTruth(world);
  const sensor::Renderer renderer(world, truth);
  const perception::ScanBuilder scans(perception::RoiDetectorParams::globalPlanner(), 0.01);
  Frames frames;
  frames.plants = world.plantBounds();
  std::vector<Vec3> targets;
  for (const scene::Model& model : world.models) {
    if (model.is_plant && !truth.fruitsOf(model.name).empty()) {
      targets.push_back(model.world_from_model.translation() + Vec3(-0.07, 0.03, 0.38));
    }
  }
  for (int i = 0; i < 10; ++i) {
    const Vec3 target = targets[static_cast<std::size_t>(i) % targets.size()];
    const double a = 2.0 * kPi * i / 10.0;
    const Vec3 eye = target + Vec3((0.4 + 0.02 * i) * std::cos(a), (0.4 + 0.02 * i) * std::sin(a), 0.1 * std::sin(3.0 * a));
    const sensor::RgbdFrame frame = renderer.renderRgbd(lookAtPose(eye, target)).frame;
    frames.clouds.push_back(scans.build(frame));
  }
  return frames;
}

}  // namespace

const Frames& frames(const std::string& world) {
  static std::map<std::string, Frames> cache;
  auto it = cache.find(world);
  if (it == cache.end()) {
    it = cache.emplace(world, renderFrames(world)).first;
  }
  return it->second;
}

}  // namespace fruitcover::bench
