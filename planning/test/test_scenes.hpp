#pragma once
// Scenes and maps shared by the planning tests.

#include "fruitcover/fruits/fruit_map.hpp"
#include "fruitcover/map/roi_map.hpp"
#include "fruitcover/perception/scan_builder.hpp"
#include "fruitcover/perception/roi_detector.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/scene/scenarios.hpp"
#include "fruitcover/renderer/renderer.hpp"

#include <vector>

namespace fruitcover::planning::testing {

// A red sphere (r = 3.5 cm) 40 cm in front of a camera at (0, 0, 1) looking +x; with
// `occluded`, a green board 20 cm in front of the camera hides the sphere's left half (+y).
// A plant that is one red fruit of 3.5 cm radius at `centre`.
inline scene::Model redFruitPlant(const std::string& name, const Vec3& centre) {
  const scene::Material red{"fruit_red", "", Eigen::Vector3f(0.89f, 0.35f, 0.09f), nullptr};
  scene::Model fruit;
  fruit.name = name;
  fruit.is_plant = true;
  fruit.world_from_model = poseFromXyzRpy(centre.x(), centre.y(), centre.z(), 0, 0, 0);
  scene::Element sphere;
  sphere.shape.kind = scene::ShapeKind::Sphere;
  sphere.shape.radius = 0.035;
  sphere.shape.mesh = scene::tessellate(sphere.shape, red);
  fruit.visuals.push_back(sphere);
  return fruit;
}

inline scene::Scene fruitScene(bool occluded) {
  scene::Scene s;
  s.name = "move-to-see test";
  const scene::Material green{"leaf", "", Eigen::Vector3f(0.24f, 0.32f, 0.08f), nullptr};
  s.models.push_back(redFruitPlant("plant", Vec3(0.4, 0.0, 1.0)));
  if (occluded) {
    scene::Model board;
    board.name = "board";
    board.world_from_model = poseFromXyzRpy(0.2, 0.05, 1.0, 0, 0, 0);
    scene::Element box;
    box.shape.kind = scene::ShapeKind::Box;
    box.shape.size = Vec3(0.005, 0.1, 0.2);  // y from 0 to 0.1: the left half
    box.shape.mesh = scene::tessellate(box.shape, green);
    board.visuals.push_back(box);
    s.models.push_back(board);
  }
  return s;
}

// paper-1 mapped from the first `views` of three views onto the plant row.
inline fruits::FruitMap renderedPaper1Map(int views) {
  const scene::Scene s = scene::builtInScenario("paper-1");
  const sensor::Renderer renderer(s, scene::extractGroundTruth(s));
  const perception::ScanBuilder scans(perception::RoiDetectorParams::globalPlanner(), 0.01);
  fruits::FruitMap m;
  const std::vector<Vec3> eyes = {Vec3(0.2, 0.0, 0.7), Vec3(-0.3, 0.05, 0.6), Vec3(0.6, 0.1, 0.6)};
  for (int i = 0; i < views && i < static_cast<int>(eyes.size()); ++i) {
    const sensor::RgbdFrame frame = renderer.renderRgbd(lookAtPose(eyes[static_cast<std::size_t>(i)], Vec3(0.0, 0.56, 0.4))).frame;
    m.insert(scans.build(frame));
  }
  return m;
}

}  // namespace fruitcover::planning::testing
