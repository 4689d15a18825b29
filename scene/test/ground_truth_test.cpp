#include "fruitcover/core/error.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/scene/sdf_loader.hpp"
#include "fruitcover/testsupport/shared_data.hpp"

#include <yaml-cpp/yaml.h>

#include <gtest/gtest.h>

#include <algorithm>

namespace fruitcover::scene {
namespace {

using fruitcover::testing::gazeboDir;
using fruitcover::testing::modelsDir;
using fruitcover::testing::worldFile;

std::vector<Aabb> referenceBoxes() {
  const YAML::Node doc = YAML::LoadFile((gazeboDir() / "ground_truth/VG07_6_rois.yaml").string());
  std::vector<Aabb> boxes;
  for (const auto& entry : doc) {
    Aabb box;
    box.extend(Vec3(entry["min"][0].as<double>(), entry["min"][1].as<double>(), entry["min"][2].as<double>()));
    box.extend(Vec3(entry["max"][0].as<double>(), entry["max"][1].as<double>(), entry["max"][2].as<double>()));
    boxes.push_back(box);
  }
  return boxes;
}

// Every fruit of `plant` matches one reference box (shifted by the plant position) within `tol` per bound.
void expectMatchesReference(const GroundTruth& truth, const Scene& scene, const std::string& plant, double tol) {
  const Vec3 offset = scene.models[static_cast<std::size_t>(scene.findModel(plant))].world_from_model.translation();
  const std::vector<const Fruit*> fruits = truth.fruitsOf(plant);
  const std::vector<Aabb> reference = referenceBoxes();
  ASSERT_EQ(fruits.size(), reference.size()) << plant;
  for (const Aabb& ref : reference) {
    const auto error = [&](const Fruit* f) {
      return std::max((f->box.min - ref.min - offset).cwiseAbs().maxCoeff(),
                      (f->box.max - ref.max - offset).cwiseAbs().maxCoeff());
    };
    const Fruit* best = *std::min_element(fruits.begin(), fruits.end(),
                                          [&](const Fruit* a, const Fruit* b) { return error(a) < error(b); });
    EXPECT_LE(error(best), tol) << plant << " reference box at " << formatVec(ref.center());
  }
}

TEST(GroundTruth, World14Has14FruitsMatchingReferenceBoxes) {
  FRUITCOVER_REQUIRE_SHARED_DATA();
  MeshLibrary meshes;
  const Scene scene = loadSdfWorld(worldFile("world14"), ModelPath{{modelsDir()}}, meshes);
  const GroundTruth truth = extractGroundTruth(scene);
  EXPECT_EQ(truth.fruits.size(), 14U);
  expectMatchesReference(truth, scene, "capsicum_plant_6", 0.005);
  expectMatchesReference(truth, scene, "capsicum_plant_6_0", 0.005);
  EXPECT_TRUE(truth.fruitsOf("capsicum_plant_6_no_fruits").empty());
  for (const Fruit& fruit : truth.fruits) {
    const double size = fruit.box.size().maxCoeff();
    EXPECT_GT(size, 0.045);
    EXPECT_LT(size, 0.095);
  }
}

TEST(GroundTruth, World19Has28Fruits) {
  FRUITCOVER_REQUIRE_SHARED_DATA();
  MeshLibrary meshes;
  const Scene scene = loadSdfWorld(worldFile("world19"), ModelPath{{modelsDir()}}, meshes);
  const GroundTruth truth = extractGroundTruth(scene);
  EXPECT_EQ(truth.fruits.size(), 28U);
  expectMatchesReference(truth, scene, "capsicum_plant_6_0_clone", 0.005);
}

TEST(GroundTruth, PatternExcludesYellowFruitTexture) {
  const FruitMaterialPattern pattern;
  Material red;
  red.texture_name = "VG07frt2.tga";
  Material yellow;
  yellow.texture_name = "VG07frt0.tga";
  Material named;
  named.name = "Pepper_Red";
  EXPECT_TRUE(pattern.matches(red));
  EXPECT_FALSE(pattern.matches(yellow));
  EXPECT_TRUE(pattern.matches(named));
  EXPECT_THROW(FruitMaterialPattern("(unclosed"), InputError);
}

TEST(GroundTruth, ComponentsSplitDisjointFruits) {
  Scene scene;
  Model model;
  model.name = "p";
  model.is_plant = true;
  Element visual;
  visual.shape.kind = ShapeKind::Mesh;
  Material fruit;
  fruit.name = "fruit";
  TriangleMesh mesh = makeSphere(0.03, fruit);
  mesh.append(makeSphere(0.03, fruit), Eigen::Affine3f(Eigen::Translation3f(0.2f, 0, 0)));
  mesh.append(makeBox(Vec3(0.1, 0.1, 0.1), neutralGrey()), Eigen::Affine3f(Eigen::Translation3f(0, 0.5f, 0)));
  visual.shape.mesh = std::make_shared<const TriangleMesh>(mesh);
  model.visuals.push_back(visual);
  model.world_from_model = poseFromXyzRpy(1, 0, 0, 0, 0, 0);
  scene.models.push_back(model);
  const GroundTruth truth = extractGroundTruth(scene);
  ASSERT_EQ(truth.fruits.size(), 2U);
  EXPECT_TRUE(truth.fruits[0].center.isApprox(Vec3(1, 0, 0), 1e-6));
  EXPECT_TRUE(truth.fruits[1].center.isApprox(Vec3(1.2, 0, 0), 1e-6));
  EXPECT_EQ(truth.triangle_fruit[0].back(), 0);  // the box is not fruit
}

TEST(GroundTruth, TriangleBoxOverlapIsExact) {
  const Vec3 half(0.5, 0.5, 0.5);
  // A triangle through the box centre overlaps; one just past a face does not.
  EXPECT_TRUE(triangleIntersectsBox({Vec3(-1, -1, 0), Vec3(1, -1, 0), Vec3(0, 1, 0)}, Vec3::Zero(), half));
  EXPECT_FALSE(triangleIntersectsBox({Vec3(-1, -1, 0.51), Vec3(1, -1, 0.51), Vec3(0, 1, 0.51)}, Vec3::Zero(), half));
  // A vertical triangle in the plane x + y = c passes the box's vertical edge at x = y = 0.5 when
  // c < 1 and misses it when c > 1, although its AABB overlaps the box in both cases.
  EXPECT_FALSE(
      triangleIntersectsBox({Vec3(0.9, 0.2, -1), Vec3(0.2, 0.9, -1), Vec3(0.55, 0.55, 1)}, Vec3::Zero(), half));
  EXPECT_TRUE(triangleIntersectsBox({Vec3(0.7, 0.2, -1), Vec3(0.2, 0.7, -1), Vec3(0.45, 0.45, 1)}, Vec3::Zero(), half));
  // A triangle far in a corner direction whose plane still cuts the box: an edge-axis test separates.
  EXPECT_FALSE(triangleIntersectsBox({Vec3(0.6, 0.6, 2.0), Vec3(2.0, 0.6, 0.6), Vec3(0.6, 2.0, 0.6)}, Vec3::Zero(), half));
}

TEST(GroundTruth, SurfaceVoxelsOfASquare) {
  Fruit fruit;
  // A 2 cm × 2 cm square at z = 0.005 covers exactly 2 × 2 voxels of 1 cm.
  fruit.triangles.push_back({Vec3(0.001, 0.001, 0.005), Vec3(0.019, 0.001, 0.005), Vec3(0.019, 0.019, 0.005)});
  fruit.triangles.push_back({Vec3(0.001, 0.001, 0.005), Vec3(0.019, 0.019, 0.005), Vec3(0.001, 0.019, 0.005)});
  const auto voxels = fruit.surfaceVoxels(0.01);
  ASSERT_EQ(voxels.size(), 4U);
  EXPECT_EQ(voxels[0], VoxelIndex(0, 0, 0));
  EXPECT_EQ(voxels[3], VoxelIndex(1, 1, 0));
  EXPECT_NEAR(fruit.surfaceArea(), 0.018 * 0.018, 1e-12);
}

}  // namespace
}  // namespace fruitcover::scene
