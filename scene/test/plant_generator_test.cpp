#include "fruitcover/testsupport/scratch_dir.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/scene/mesh_io.hpp"
#include "fruitcover/scene/plant_generator.hpp"
#include "fruitcover/scene/scenarios.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include <cstring>
#include <filesystem>
#include <fstream>

namespace fruitcover::scene {
namespace {

namespace fs = std::filesystem;

bool sameBytes(const TriangleMesh& a, const TriangleMesh& b) {
  if (a.positions.size() != b.positions.size() || a.triangles.size() != b.triangles.size()) {
    return false;
  }
  return std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(a.positions[0])) == 0 &&
         std::memcmp(a.triangles.data(), b.triangles.data(), a.triangles.size() * sizeof(a.triangles[0])) == 0 &&
         a.triangle_materials == b.triangle_materials;
}

GroundTruth truthOf(const TriangleMesh& mesh) {
  Scene scene;
  addGeneratedPlant(scene, "p", Pose::Identity(), PlantParams(), 0);
  // Replace the mesh by the one under test.
  scene.models[0].visuals[0].shape.mesh = std::make_shared<const TriangleMesh>(mesh);
  return extractGroundTruth(scene);
}

TEST(PlantGenerator, SameSeedGivesIdenticalBytes) {
  const PlantParams params;
  const TriangleMesh a = generatePlant(params, 17);
  const TriangleMesh b = generatePlant(params, 17);
  EXPECT_TRUE(sameBytes(a, b));
  const TriangleMesh c = generatePlant(params, 18);
  EXPECT_FALSE(sameBytes(a, c));
  // Exported files are identical too.
  const fs::path dir = ::fruitcover::testing::scratchDir("plant_bytes");
  fs::remove_all(dir);
  exportMesh(a, dir / "a.obj");
  exportMesh(b, dir / "b.obj");
  std::ifstream fa(dir / "a.obj");
  std::ifstream fb(dir / "b.obj");
  const std::string sa((std::istreambuf_iterator<char>(fa)), {});
  const std::string sb((std::istreambuf_iterator<char>(fb)), {});
  // The .obj names its .mtl file; compare past that line.
  EXPECT_EQ(sa.substr(sa.find('\n', sa.find("mtllib"))), sb.substr(sb.find('\n', sb.find("mtllib"))));
  fs::remove_all(dir);
}

TEST(PlantGenerator, FruitsAreRealisticAndSeparate) {
  PlantParams params;
  params.fruit_count = {7, 7};
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const TriangleMesh plant = generatePlant(params, seed);
    const GroundTruth truth = truthOf(plant);
    ASSERT_EQ(truth.fruits.size(), 7U) << "seed " << seed;
    for (const Fruit& fruit : truth.fruits) {
      const double size = fruit.box.size().maxCoeff();
      EXPECT_GE(size, 0.05 - 1e-3) << "seed " << seed;
      EXPECT_LE(size, 0.09 + 1e-3) << "seed " << seed;
      EXPECT_GT(fruit.box.min.z(), 0.0);
    }
    const Aabb box = plant.bounds();
    EXPECT_GT(box.max.z(), 0.6);
    EXPECT_LT(box.max.z(), 0.95);
    EXPECT_LT(box.size().head<2>().maxCoeff(), 0.9);
  }
}

TEST(PlantGenerator, FruitlessPlant) {
  PlantParams params;
  params.fruit_count = {0, 0};
  EXPECT_TRUE(truthOf(generatePlant(params, 3)).fruits.empty());
}

TEST(PlantGenerator, ParamsFromYamlAreChecked) {
  const fs::path dir = ::fruitcover::testing::scratchDir("plant_yaml");
  fs::create_directories(dir);
  std::ofstream(dir / "ok.yaml") << "fruit_count: [3, 3]\nleaf_color: [0.1, 0.5, 0.1]\n";
  const PlantParams ok = PlantParams::fromFile(dir / "ok.yaml");
  EXPECT_EQ(ok.fruit_count.lo, 3);
  EXPECT_EQ(truthOf(generatePlant(ok, 1)).fruits.size(), 3U);
  std::ofstream(dir / "bad.yaml") << "fruit_size: [0.09, 0.05]\n";
  try {
    PlantParams::fromFile(dir / "bad.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml: fruit_size: expected [lo, hi] with lo <= hi"), std::string::npos)
        << e.what();
  }
  std::ofstream(dir / "distract.yaml") << "distractor_count: [3, 3]\ndistractor_colors: [[0.6, 0.6, 0.1]]\n";
  const PlantParams distract = PlantParams::fromFile(dir / "distract.yaml");
  EXPECT_EQ(distract.distractor_colors.size(), 1U);
  const TriangleMesh plant = generatePlant(distract, 1);
  EXPECT_EQ(std::count_if(plant.materials.begin(), plant.materials.end(),
                          [](const Material& m) { return m.name.rfind("distractor_", 0) == 0; }),
            3);
  EXPECT_EQ(truthOf(plant).fruits.size(), truthOf(generatePlant(PlantParams(), 1)).fruits.size())
      << "distractors are not fruits";
  std::ofstream(dir / "no-colours.yaml") << "distractor_count: [1, 1]\ndistractor_colors: []\n";
  EXPECT_THROW(PlantParams::fromFile(dir / "no-colours.yaml"), InputError);
  std::ofstream(dir / "typo.yaml") << "fruit_cuont: [1, 2]\n";
  EXPECT_THROW(PlantParams::fromFile(dir / "typo.yaml"), InputError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fruitcover::scene
