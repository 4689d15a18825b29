#include "fruitcover/testsupport/scratch_dir.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/scene/scenarios.hpp"
#include "fruitcover/testsupport/shared_data.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace fruitcover::scene {
namespace {

namespace fs = std::filesystem;

TEST(Scenarios, PaperLayouts) {
  struct Expect {
    const char* name;
    std::size_t plants;
    std::size_t fruits;
    BaseKind base;
  };
  for (const Expect& e : {Expect{"paper-1", 4, 14, BaseKind::StaticPole}, Expect{"paper-2", 4, 28, BaseKind::CeilingGantry},
                          Expect{"paper-3", 12, 42, BaseKind::CeilingGantry}}) {
    const Scene scene = builtInScenario(e.name);
    EXPECT_EQ(scene.plantCount(), e.plants) << e.name;
    EXPECT_EQ(extractGroundTruth(scene).fruits.size(), e.fruits) << e.name;
    EXPECT_EQ(scene.base, e.base) << e.name;
  }
}

// Glasshouse rows: N plants of 7 fruits, kRowSpacing apart along x from 0, for the rail; the
// same name and seed give the same row, other names are refused with the known ones listed.
TEST(Scenarios, GlasshouseRows) {
  for (const int n : {12, 48}) {
    const Scene row = builtInScenario(fmt::format("row-{}", n));
    EXPECT_EQ(row.plantCount(), static_cast<std::size_t>(n));
    EXPECT_EQ(extractGroundTruth(row).fruits.size(), static_cast<std::size_t>(7 * n));
    EXPECT_EQ(row.base, BaseKind::Rail);
    const Aabb plants = row.plantBounds();
    EXPECT_NEAR(0.5 * (plants.min.x() + plants.max.x()), 0.5 * kRowSpacing * (n - 1), 0.3);
    EXPECT_LT(plants.max.y() - plants.min.y(), 0.8) << "one row, not a field";
  }
  const Scene again = builtInScenario("row-12");
  EXPECT_EQ(extractGroundTruth(again).fruits.front().center, extractGroundTruth(builtInScenario("row-12")).fruits.front().center);
  EXPECT_NE(extractGroundTruth(builtInScenario("row-12", 2)).fruits.front().center,
            extractGroundTruth(again).fruits.front().center);
  EXPECT_EQ(builtInScenario("row-3").plantCount(), 3U);
  EXPECT_EQ(again.aisles, 1);
  for (const char* bad : {"row-0", "row-", "row-x1", "row-1001", "row-12a", "row-both", "row-0-both", "row-12-both-both"}) {
    try {
      builtInScenario(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("row-N and row-N-both for 1 ≤ N ≤ 1000"), std::string::npos) << e.what();
    }
  }
}

// row-N-both is row-N's row, plant for plant and fruit for fruit, with a rail in each aisle.
TEST(Scenarios, BothAislesRowIsTheSameRow) {
  const Scene one = builtInScenario("row-12", 3);
  const Scene both = builtInScenario("row-12-both", 3);
  EXPECT_EQ(both.aisles, 2);
  EXPECT_EQ(both.base, BaseKind::Rail);
  const GroundTruth a = extractGroundTruth(one);
  const GroundTruth b = extractGroundTruth(both);
  ASSERT_EQ(a.fruits.size(), b.fruits.size());
  for (std::size_t i = 0; i < a.fruits.size(); ++i) EXPECT_EQ(a.fruits[i].center, b.fruits[i].center) << i;
  EXPECT_EQ(builtInScenario("row-5-both-distractors").aisles, 2);
}

// The -distractors variants add a yellow and a green fruit to every plant, none of them ground
// truth, and keep the base scenario's red fruits exactly.
TEST(Scenarios, DistractorVariantsKeepTheRedFruits) {
  for (const char* base : {"paper-1", "paper-3"}) {
    const Scene plain = builtInScenario(base);
    const Scene with = builtInScenario(std::string(base) + "-distractors");
    const GroundTruth plain_truth = extractGroundTruth(plain);
    const GroundTruth with_truth = extractGroundTruth(with);
    ASSERT_EQ(with_truth.fruits.size(), plain_truth.fruits.size()) << base;
    for (std::size_t i = 0; i < plain_truth.fruits.size(); ++i) {
      EXPECT_EQ(with_truth.fruits[i].triangles, plain_truth.fruits[i].triangles) << base << " fruit " << i;
    }
    std::size_t distractors = 0;
    for (const Model& model : with.models) {
      for (const Element& visual : model.visuals) {
        for (const Material& m : visual.shape.mesh->materials) distractors += m.name.rfind("distractor_", 0) == 0 ? 1 : 0;
      }
    }
    EXPECT_EQ(distractors, 2 * with.plantCount()) << base;
  }
}

TEST(Scenarios, Paper3IsACheckerboard) {
  const Scene scene = builtInScenario("paper-3");
  const GroundTruth truth = extractGroundTruth(scene);
  for (const Model& model : scene.models) {
    if (!model.is_plant) {
      continue;
    }
    const Vec3 p = model.world_from_model.translation();
    const int i = p.x() < 0 ? 0 : 1;
    const int j = static_cast<int>(std::lround((p.y() + 1.25) / 0.5));
    EXPECT_EQ(truth.fruitsOf(model.name).size(), (i + j) % 2 == 0 ? 7U : 0U) << model.name;
  }
}

// The plants' leaf area (m², one side): what hides their fruit.
double leafArea(const Scene& scene) {
  double area = 0.0;
  for (const Model& model : scene.models) {
    if (!model.is_plant) continue;
    const TriangleMesh& mesh = *model.visuals.at(0).shape.mesh;
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      if (mesh.materials.at(mesh.triangle_materials.at(t)).name != "leaf") continue;
      const auto& [a, b, c] = mesh.triangles[t];
      area += 0.5 * (mesh.positions[b] - mesh.positions[a]).cross(mesh.positions[c] - mesh.positions[a]).norm();
    }
  }
  return area;
}

// The occlusion benchmark (issue 37): paper-3's layout and fruits, with the leaf area about 0.5,
// 1, 2 and 3 times occlusion-2's (paper-3's plants). The tolerance is the leaves' own spread: the
// side-shoot leaves are drawn per node, and a fruit's occluding leaf is at least its width.
TEST(Scenarios, OcclusionLevelsKeepPaper3sLayoutAndGrowTheLeaves) {
  const Scene paper3 = builtInScenario("paper-3");
  std::vector<double> areas;
  for (int level = 1; level <= 4; ++level) {
    const std::string name = fmt::format("occlusion-{}", level);
    const Scene scene = builtInScenario(name);
    EXPECT_EQ(scene.base, BaseKind::CeilingGantry) << name;
    ASSERT_EQ(scene.plantCount(), 12U) << name;
    EXPECT_EQ(extractGroundTruth(scene).fruits.size(), 42U) << name;
    for (const Model& model : scene.models) {
      if (!model.is_plant) continue;
      const int k = paper3.findModel(model.name);
      ASSERT_GE(k, 0) << model.name;
      EXPECT_TRUE(model.world_from_model.isApprox(paper3.models[static_cast<std::size_t>(k)].world_from_model)) << model.name;
    }
    areas.push_back(leafArea(scene));
  }
  const double factors[] = {0.5, 1.0, 2.0, 3.0};
  for (std::size_t i = 0; i < areas.size(); ++i) {
    EXPECT_NEAR(areas[i] / areas[1], factors[i], 0.3 * factors[i]) << "occlusion-" << i + 1 << ": " << areas[i] << " m²";
  }
  // occlusion-2 is paper-3, plant for plant.
  const Scene level2 = builtInScenario("occlusion-2");
  const auto mesh_of = [](const Scene& s, const std::string& name) { return s.models[static_cast<std::size_t>(s.findModel(name))].visuals[0].shape.mesh; };
  EXPECT_EQ(mesh_of(level2, "plant_0")->positions, mesh_of(paper3, "plant_0")->positions);
  EXPECT_THROW(occlusionPlantParams(5), InputError);
  EXPECT_THROW(builtInScenario("occlusion-5"), InputError);
}

TEST(Scenarios, PlantsDifferAndSeedsReproduce) {
  const Scene a = builtInScenario("paper-2", 5);
  const Scene b = builtInScenario("paper-2", 5);
  const auto plant_mesh = [](const Scene& s, int k) { return s.models[static_cast<std::size_t>(s.findModel("plant_" + std::to_string(k)))].visuals[0].shape.mesh; };
  EXPECT_EQ(plant_mesh(a, 0)->positions.size(), plant_mesh(b, 0)->positions.size());
  EXPECT_EQ(plant_mesh(a, 0)->positions, plant_mesh(b, 0)->positions);
  EXPECT_NE(plant_mesh(a, 0)->positions, plant_mesh(a, 1)->positions);
}

TEST(Scenarios, UnknownNameListsKnownOnes) {
  try {
    builtInScenario("paper-9");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("paper-1, paper-2, paper-3"), std::string::npos);
  }
}

TEST(YamlScene, PlantsFromGeneratorAndMeshesAndBoxes) {
  FRUITCOVER_REQUIRE_SHARED_DATA();
  const fs::path dir = ::fruitcover::testing::scratchDir("yaml_scene");
  fs::create_directories(dir);
  std::ofstream(dir / "scene.yaml") << "name: row\nbase: gantry\nroom: {ceiling: 3.5}\n"
                                       "plants:\n"
                                       "  - {name: gen, pose: [1, 0, 0, 0, 0, 0], generate: {seed: 3}}\n"
                                       "  - {name: bare, generate: {seed: 4, fruits: false}}\n"
                                       "  - {name: shared, pose: [-1, 0, 0, 0, 0, 0], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}\n"
                                       "boxes:\n  - {name: table, pose: [0, 2, 0.4, 0, 0, 0], size: [1, 0.5, 0.8]}\n";
  MeshLibrary meshes;
  const Scene scene = loadYamlScene(dir / "scene.yaml", {fruitcover::testing::modelsDir()}, meshes);
  EXPECT_EQ(scene.base, BaseKind::CeilingGantry);
  EXPECT_EQ(scene.plantCount(), 3U);
  const GroundTruth truth = extractGroundTruth(scene);
  EXPECT_TRUE(truth.fruitsOf("bare").empty());
  EXPECT_EQ(truth.fruitsOf("shared").size(), 7U);
  EXPECT_GE(truth.fruitsOf("gen").size(), 6U);
  EXPECT_GE(scene.findModel("table"), 0);
  fs::remove_all(dir);
}

TEST(YamlScene, ErrorsNameFileAndField) {
  const fs::path dir = ::fruitcover::testing::scratchDir("yaml_scene_bad");
  fs::create_directories(dir);
  const auto error = [&](const std::string& text) {
    std::ofstream(dir / "s.yaml") << text;
    try {
      MeshLibrary meshes;
      loadYamlScene(dir / "s.yaml", {}, meshes);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("plants:\n  - {pose: [0, 0, 0]}\n").find("plants[0]: a plant needs exactly one of"), std::string::npos);
  EXPECT_NE(error("plants:\n  - {pose: [0, 0, 0], generate: {}}\n").find("plants[0].pose: expected a list of 6"),
            std::string::npos);
  EXPECT_NE(error("base: wheel\nboxes: [{size: [1, 1, 1]}]\n").find("base: expected 'static', 'gantry' or 'rail'"), std::string::npos);
  EXPECT_NE(error("boxes: [{size: [1, -1, 1]}]\n").find("boxes[0].size: box sizes must be in (0, 10000] m"), std::string::npos);
  EXPECT_NE(error("plants:\n  - {mesh: nothere.dae}\n").find("nothere.dae: mesh file not found"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fruitcover::scene
