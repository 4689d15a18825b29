#include "fruitcover/testsupport/scratch_dir.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/scene/sdf_loader.hpp"
#include "fruitcover/testsupport/shared_data.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace fruitcover::scene {
namespace {

namespace fs = std::filesystem;
using fruitcover::testing::modelsDir;
using fruitcover::testing::worldFile;

Scene loadShared(const std::string& world) {
  MeshLibrary meshes;
  return loadSdfWorld(worldFile(world), ModelPath{{modelsDir()}}, meshes);
}

TEST(SdfLoader, World14PlantsAtStatePoses) {
  FRUITCOVER_REQUIRE_SHARED_DATA();
  const Scene scene = loadShared("world14");
  EXPECT_EQ(scene.plantCount(), 4U);
  const int plant = scene.findModel("capsicum_plant_6");
  ASSERT_GE(plant, 0);
  // The <state> block's pose wins over the model's own <pose>.
  EXPECT_TRUE(scene.models[static_cast<std::size_t>(plant)].world_from_model.translation().isApprox(
      Vec3(0.232895, 0.551438, 0.080811), 1e-9));
  const int sunk = scene.findModel("capsicum_plant_6_no_fruits_0");
  ASSERT_GE(sunk, 0);
  EXPECT_NEAR(scene.models[static_cast<std::size_t>(sunk)].world_from_model.translation().z(), -0.180212, 1e-9);
  // Walls and floor are structure, not plants.
  EXPECT_FALSE(scene.models[static_cast<std::size_t>(scene.findModel("grey_wall"))].is_plant);
  EXPECT_NEAR(scene.background.x(), 0.7f, 1e-6);
}

TEST(SdfLoader, ComposesModelLinkAndVisualPoses) {
  FRUITCOVER_REQUIRE_SHARED_DATA();
  const Scene scene = loadShared("world19");
  // grey_wall_3 is a ceiling plate: model at (0, 3.75, 4) rolled by 90°, link at z = 1.4 in the
  // model: the link lands at (0, 2.35, 4) (the state block's link pose agrees).
  const int index = scene.findModel("grey_wall_3");
  ASSERT_GE(index, 0);
  const Model& wall = scene.models[static_cast<std::size_t>(index)];
  ASSERT_EQ(wall.visuals.size(), 1U);
  const Pose world_from_visual = wall.world_from_model * wall.visuals[0].model_from_element;
  EXPECT_TRUE(world_from_visual.translation().isApprox(Vec3(0, 2.35, 4.0), 1e-4));
  EXPECT_EQ(scene.plantCount(), 4U);
}

class SdfErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::fruitcover::testing::scratchDir("sdf_errors");
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string errorFor(const std::string& body) {
    const fs::path file = dir_ / "w.world";
    std::ofstream(file) << body;
    try {
      MeshLibrary meshes;
      loadSdfWorld(file, ModelPath{{dir_}}, meshes);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }

  static std::string world(const std::string& geometry, const std::string& pose = "0 0 0 0 0 0") {
    return "<sdf version='1.6'><world name='w'><model name='m'><pose>" + pose +
           "</pose><link name='l'><visual name='v'><geometry>" + geometry +
           "</geometry></visual></link></model></world></sdf>";
  }

  fs::path dir_;
};

TEST_F(SdfErrors, MissingFile) {
  MeshLibrary meshes;
  try {
    loadSdfWorld(dir_ / "nope.world", ModelPath{}, meshes);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.world: SDF file not found"), std::string::npos);
  }
}

TEST_F(SdfErrors, MalformedXml) {
  EXPECT_NE(errorFor("<sdf version='1.6'><world><model>").find("malformed XML"), std::string::npos);
}

TEST_F(SdfErrors, UnresolvableModelUriNamesUriAndPaths) {
  const std::string e = errorFor(world("<mesh><uri>model://no_such_model/meshes/x.dae</uri></mesh>"));
  EXPECT_NE(e.find("model://no_such_model/meshes/x.dae"), std::string::npos) << e;
  EXPECT_NE(e.find("searched: " + dir_.string()), std::string::npos) << e;
}

TEST_F(SdfErrors, MeshWithoutTriangles) {
  std::ofstream(dir_ / "empty.obj") << "v 0 0 0\nv 1 0 0\n";
  const std::string e = errorFor(world("<mesh><uri>empty.obj</uri></mesh>"));
  EXPECT_NE(e.find("empty.obj"), std::string::npos) << e;
}

TEST_F(SdfErrors, NanPose) {
  const std::string e = errorFor(world("<box><size>1 1 1</size></box>", "0 nan 0 0 0 0"));
  EXPECT_NE(e.find("<pose>: expected 6 finite numbers"), std::string::npos) << e;
  EXPECT_NE(e.find("w.world:1"), std::string::npos) << e;
}

TEST_F(SdfErrors, UnknownGeometry) {
  const std::string e = errorFor(world("<heightmap><uri>x.png</uri></heightmap>"));
  EXPECT_NE(e.find("unknown geometry type 'heightmap'"), std::string::npos) << e;
}

TEST_F(SdfErrors, IncludeResolvesModelConfig) {
  fs::create_directories(dir_ / "pot");
  std::ofstream(dir_ / "pot" / "model.config") << "<model><name>pot</name><sdf version='1.6'>pot.sdf</sdf></model>";
  std::ofstream(dir_ / "pot" / "pot.sdf")
      << "<sdf version='1.6'><model name='pot'><pose>5 5 5 0 0 0</pose><link name='l'><visual name='v'>"
         "<geometry><cylinder><radius>0.1</radius><length>0.2</length></cylinder></geometry>"
         "<material><diffuse>0.5 0.2 0.1 1</diffuse></material></visual></link></model></sdf>";
  const fs::path file = dir_ / "inc.world";
  std::ofstream(file) << "<sdf version='1.6'><world name='w'><include><uri>model://pot</uri><name>pot_a</name>"
                         "<pose>1 2 0 0 0 0</pose></include></world></sdf>";
  MeshLibrary meshes;
  const Scene scene = loadSdfWorld(file, ModelPath{{dir_}}, meshes);
  ASSERT_EQ(scene.models.size(), 1U);
  EXPECT_EQ(scene.models[0].name, "pot_a");
  EXPECT_TRUE(scene.models[0].world_from_model.translation().isApprox(Vec3(1, 2, 0)));
  EXPECT_NEAR(scene.models[0].visuals[0].shape.mesh->materials[0].diffuse.x(), 0.5f, 1e-6);
}

}  // namespace
}  // namespace fruitcover::scene
