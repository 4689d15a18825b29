// Per-pixel precision and recall of the ROI detector against the renderer's label images, on the
// paper authors' world and on a generated scenario, from a ring of viewpoints around each plant
// with fruit. The figures are printed (and recorded as test properties) for docs/perception.md.
#include "fruitcover/perception/roi_detector.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/scene/scenarios.hpp"
#include "fruitcover/scene/sdf_loader.hpp"
#include "fruitcover/renderer/renderer.hpp"
#include "fruitcover/core/constants.hpp"
#include "fruitcover/testsupport/shared_data.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <iostream>
#include <set>

namespace fruitcover::perception {
namespace {

// Eight views per fruit-bearing plant: 45° apart around it, 45 cm from a point 40 cm up its stem.
PixelScore scoreScene(const scene::Scene& scene, const RoiDetector& detector) {
  const scene::GroundTruth truth = scene::extractGroundTruth(scene);
  const sensor::Renderer renderer(scene, truth);
  std::set<std::string> plants;
  for (const scene::Fruit& f : truth.fruits) plants.insert(f.plant);
  PixelScore total;
  for (const std::string& name : plants) {
    const Vec3 base = scene.models[static_cast<std::size_t>(scene.findModel(name))].world_from_model.translation();
    const Vec3 target = base + Vec3(0.0, 0.0, 0.4);
    for (int k = 0; k < 8; ++k) {
      const double a = k * kPi / 4.0;
      const Vec3 eye = target + Vec3(0.45 * std::cos(a), 0.45 * std::sin(a), 0.1);
      const sensor::RenderedFrame rendered = renderer.renderRgbd(lookAtPose(eye, target));
      const cv::Mat truth_mask = rendered.labels > 0;
      total += scorePixels(detector.mask(rendered.frame.color), truth_mask);
    }
  }
  return total;
}

void report(const std::string& what, const PixelScore& s) {
  std::cout << fmt::format("{}: precision {:.4f}, recall {:.4f} ({} true, {} false positives, {} missed pixels)\n",
                           what, s.precision(), s.recall(), s.true_positives, s.false_positives, s.false_negatives);
  ::testing::Test::RecordProperty(what + " precision", fmt::format("{:.4f}", s.precision()));
  ::testing::Test::RecordProperty(what + " recall", fmt::format("{:.4f}", s.recall()));
}

TEST(DetectionQuality, World14) {
  FRUITCOVER_REQUIRE_SHARED_DATA();
  scene::MeshLibrary meshes;
  const scene::Scene world = scene::loadSdfWorld(fruitcover::testing::worldFile("world14"),
                                                 scene::ModelPath{{fruitcover::testing::modelsDir()}}, meshes);
  const PixelScore global = scoreScene(world, RoiDetector(RoiDetectorParams::globalPlanner()));
  report("world14, global planner's detector", global);
  const PixelScore m2s = scoreScene(world, RoiDetector(RoiDetectorParams::moveToSee()));
  report("world14, 3D Move to See's detector", m2s);
  const PixelScore red = scoreScene(world, RoiDetector(RoiDetectorParams::redOnly()));
  report("world14, red-only detector", red);
  EXPECT_GE(global.recall(), 0.95);
  EXPECT_GE(global.precision(), 0.95);
}

TEST(DetectionQuality, GeneratedScenario) {
  const scene::Scene generated = scene::builtInScenario("paper-3");
  const PixelScore global = scoreScene(generated, RoiDetector(RoiDetectorParams::globalPlanner()));
  report("paper-3, global planner's detector", global);
  EXPECT_GE(global.recall(), 0.95);
  EXPECT_GE(global.precision(), 0.95);
  // The same red fruits with a yellow and a green distractor on every plant: the label image
  // holds only the red fruits, so every distractor pixel detected is a false positive.
  const scene::Scene distracted = scene::builtInScenario("paper-3-distractors");
  const PixelScore with = scoreScene(distracted, RoiDetector(RoiDetectorParams::globalPlanner()));
  report("paper-3-distractors, global planner's detector", with);
  const PixelScore red = scoreScene(distracted, RoiDetector(RoiDetectorParams::redOnly()));
  report("paper-3-distractors, red-only detector", red);
  EXPECT_GE(with.recall(), 0.95);
}

}  // namespace
}  // namespace fruitcover::perception
