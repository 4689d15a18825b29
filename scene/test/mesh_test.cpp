#include "fruitcover/testsupport/scratch_dir.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/scene/mesh_io.hpp"
#include "fruitcover/scene/texture.hpp"
#include "fruitcover/testsupport/shared_data.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

namespace fruitcover::scene {
namespace {

namespace fs = std::filesystem;
using fruitcover::testing::modelsDir;

TEST(Mesh, PrimitivesHaveExpectedBounds) {
  const TriangleMesh box = makeBox(Vec3(1, 2, 3), neutralGrey());
  EXPECT_EQ(box.triangleCount(), 12U);
  EXPECT_TRUE(box.bounds().min.isApprox(Vec3(-0.5, -1, -1.5)));
  EXPECT_TRUE(box.bounds().max.isApprox(Vec3(0.5, 1, 1.5)));
  const TriangleMesh cylinder = makeCylinder(0.5, 2.0, neutralGrey());
  EXPECT_NEAR(cylinder.bounds().max.z(), 1.0, 1e-6);
  EXPECT_NEAR(cylinder.bounds().max.x(), 0.5, 1e-6);
  const TriangleMesh sphere = makeSphere(0.25, neutralGrey());
  EXPECT_NEAR(sphere.bounds().max.z(), 0.25, 1e-6);
  const TriangleMesh plane = makePlane(Vec3(1, 0, 0), 2.0, 4.0, neutralGrey());
  EXPECT_NEAR(plane.bounds().size().x(), 0.0, 1e-6);
  EXPECT_NEAR(plane.bounds().size().y() * plane.bounds().size().z(), 8.0, 1e-5);
}

TEST(Mesh, AppendKeepsMaterialsAndTransforms) {
  TriangleMesh a = makeBox(Vec3(1, 1, 1), neutralGrey());
  Material red;
  red.name = "red";
  const TriangleMesh b = makeBox(Vec3(1, 1, 1), red);
  a.append(b, Eigen::Affine3f(Eigen::Translation3f(2, 0, 0)));
  EXPECT_EQ(a.triangleCount(), 24U);
  EXPECT_EQ(a.materials.size(), 2U);
  EXPECT_EQ(a.triangle_materials.back(), 1U);
  EXPECT_NEAR(a.bounds().max.x(), 2.5, 1e-6);
  EXPECT_NO_THROW(a.validate("test"));
}

TEST(Mesh, ValidateRejectsBrokenMeshes) {
  TriangleMesh empty;
  EXPECT_THROW(empty.validate("x"), InputError);
  TriangleMesh bad = makeBox(Vec3(1, 1, 1), neutralGrey());
  bad.triangles[0][0] = 999;
  EXPECT_THROW(bad.validate("x"), InputError);
  TriangleMesh nan = makeBox(Vec3(1, 1, 1), neutralGrey());
  nan.positions[0].x() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(nan.validate("x"), InputError);
}

TEST(MeshIo, LoadsSharedPlantWithUnitsAndTextures) {
  FRUITCOVER_REQUIRE_SHARED_DATA();
  const TriangleMesh plant = loadMesh(modelsDir() / "capsicum_plant_6/meshes/VG07_6.dae");
  // REFERENCE §1: bounding box ≈ x [−0.313, 0.152], y [−0.247, 0.359], z [−0.037, 0.800] m.
  const Aabb box = plant.bounds();
  EXPECT_NEAR(box.min.x(), -0.313, 0.005);
  EXPECT_NEAR(box.max.x(), 0.152, 0.005);
  EXPECT_NEAR(box.min.y(), -0.247, 0.005);
  EXPECT_NEAR(box.max.y(), 0.359, 0.005);
  EXPECT_NEAR(box.min.z(), -0.037, 0.005);
  EXPECT_NEAR(box.max.z(), 0.800, 0.005);
  bool has_fruit_texture = false;
  for (const Material& m : plant.materials) {
    if (m.texture_name == "VG07frt1.tga") {
      ASSERT_TRUE(m.texture);
      // REFERENCE §1: mean RGB of VG07frt1 is (227, 88, 23).
      const Eigen::Vector3f mean = m.texture->meanRgb() * 255.0f;
      EXPECT_NEAR(mean.x(), 227, 3);
      EXPECT_NEAR(mean.y(), 88, 3);
      EXPECT_NEAR(mean.z(), 23, 3);
      has_fruit_texture = true;
    }
  }
  EXPECT_TRUE(has_fruit_texture);
  EXPECT_TRUE(plant.hasUvs());
}

TEST(MeshIo, FruitOnlyFileAppliesNodeScale) {
  FRUITCOVER_REQUIRE_SHARED_DATA();
  // This file declares 1 m units and scales by 0.0254 in its node matrix; the fruits must land
  // inside the plant's bounds, not 39× larger.
  const TriangleMesh fruits = loadMesh(modelsDir() / "capsicum_plant_6/meshes/VG07_6_fruitonly.dae");
  const Aabb box = fruits.bounds();
  EXPECT_GT(box.min.z(), 0.1);
  EXPECT_LT(box.max.z(), 0.6);
  EXPECT_LT(box.size().maxCoeff(), 0.5);
}

TEST(MeshIo, ExportAndReloadRoundTrip) {
  const fs::path dir = ::fruitcover::testing::scratchDir("mesh_export");
  fs::remove_all(dir);
  TriangleMesh mesh = makeBox(Vec3(1, 2, 3), neutralGrey());
  Material red;
  red.name = "fruit_red";
  red.diffuse = Eigen::Vector3f(0.9f, 0.1f, 0.1f);
  mesh.append(makeSphere(0.2, red), Eigen::Affine3f(Eigen::Translation3f(0, 0, 2)));
  for (const char* name : {"scene.obj", "scene.gltf", "scene.glb", "scene.ply", "scene.stl"}) {
    exportMesh(mesh, dir / name);
    const TriangleMesh back = loadMesh(dir / name);
    EXPECT_EQ(back.triangleCount(), mesh.triangleCount()) << name;
    EXPECT_TRUE(back.bounds().max.isApprox(mesh.bounds().max, 1e-5)) << name;
  }
  // OBJ keeps material names (the fruit pattern needs them).
  const TriangleMesh obj = loadMesh(dir / "scene.obj");
  bool found = false;
  for (const Material& m : obj.materials) {
    found = found || m.name == "fruit_red";
  }
  EXPECT_TRUE(found);
  EXPECT_THROW(exportMesh(mesh, dir / "scene.xyz"), InputError);
  fs::remove_all(dir);
}

TEST(MeshIo, BadFilesGiveClearErrors) {
  const fs::path dir = ::fruitcover::testing::scratchDir("mesh_bad");
  fs::create_directories(dir);
  try {
    loadMesh(dir / "missing.dae");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.dae: mesh file not found"), std::string::npos);
  }
  std::ofstream(dir / "empty.obj") << "# no faces\nv 0 0 0\n";
  EXPECT_THROW(loadMesh(dir / "empty.obj"), InputError);
  std::ofstream(dir / "garbage.dae") << "<COLLADA><not closed";
  EXPECT_THROW(loadMesh(dir / "garbage.dae"), InputError);
  fs::remove_all(dir);
}

// Each case's text, written to `file`, is refused with an InputError that says `kind` (e.g.
// "malformed PLY file") and the case's expected words.
void expectRefused(const fs::path& file, const std::vector<std::pair<std::string, std::string>>& cases,
                   const std::string& kind) {
  for (const auto& [expected, text] : cases) {
    std::ofstream(file, std::ios::binary | std::ios::trunc) << text;
    try {
      loadMesh(file);
      FAIL() << "accepted: " << expected;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(kind), std::string::npos) << e.what();
    }
  }
}

// PLY headers are held to the specification before assimp reads them: its lenient header parser
// once took a count out of a garbled line and allocated 4.5 GB for a 15 KB file (mesh fuzzing).
TEST(MeshIo, PlyHeadersOutsideTheSpecificationAreRefused) {
  const fs::path dir = ::fruitcover::testing::scratchDir("mesh_ply_header");
  fs::create_directories(dir);
  const std::string good_body = "property float x\nproperty float y\nproperty float z\nelement face 1\n"
                                "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  std::ofstream(dir / "good.ply") << "ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 3\n" << good_body;
  EXPECT_EQ(loadMesh(dir / "good.ply").triangleCount(), 1U);
  std::ofstream(dir / "crlf.ply") << "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\n" << good_body;
  EXPECT_EQ(loadMesh(dir / "crlf.ply").triangleCount(), 1U);
  expectRefused(dir / "bad.ply", {
      {"format", "ply\nformat asc 1.0\nelement vertex 3\n" + good_body},
      {"element NAME COUNT", "ply\nformat ascii 1.0\nelement vertex 3QQ\n" + good_body},
      {"not text", "ply\nformat ascii 1.0\nelement vert\x82\x82 3\n" + good_body},
      {"comment, obj_info", "ply\nformat ascii 1.0\nformat ascii 1.0\nelement vertex 3\n" + good_body},
      {"property TYPE NAME", "ply\nformat ascii 1.0\nelement vertex 3\nproperty quaternion q\n" + good_body},
      // A .ply file is checked whatever it starts with (assimp reads it as PLY by its name).
      {"expected ply", "\nply\nformat ascii 1.0\nelement vertex 3\n" + good_body},
  }, "malformed PLY file");
  fs::remove_all(dir);
}

// Collada counts are held to the arrays they describe before assimp reads the file: it once
// dereferenced null for an array without a count, and allocated gigabytes for an accessor whose
// count attribute was garbled (mesh fuzzing).
TEST(MeshIo, ColladaCountsOutsideTheirArraysAreRefused) {
  const fs::path dir = ::fruitcover::testing::scratchDir("mesh_collada_counts");
  fs::create_directories(dir);
  const auto collada = [](const std::string& array, const std::string& accessor) {
    return "<?xml version='1.0'?><COLLADA xmlns='http://www.collada.org/2005/11/COLLADASchema' version='1.4.1'>"
           "<asset><up_axis>Z_UP</up_axis></asset><library_geometries><geometry id='g'><mesh><source id='p'>" +
           array + "<technique_common>" + accessor +
           "<param name='X' type='float'/><param name='Y' type='float'/><param name='Z' type='float'/></accessor>"
           "</technique_common></source><vertices id='v'><input semantic='POSITION' source='#p'/></vertices>"
           "<triangles count='1'><input semantic='VERTEX' source='#v' offset='0'/><p>0 1 2</p></triangles></mesh>"
           "</geometry></library_geometries><library_visual_scenes><visual_scene id='s'><node id='n'>"
           "<instance_geometry url='#g'/></node></visual_scene></library_visual_scenes>"
           "<scene><instance_visual_scene url='#s'/></scene></COLLADA>";
  };
  const std::string array = "<float_array id='pa' count='9'>0 0 0 1 0 0 0 1 0</float_array>";
  const std::string accessor = "<accessor source='#pa' count='3' stride='3'>";
  const std::string good = collada(array, accessor);
  std::ofstream(dir / "good.dae") << good;
  EXPECT_EQ(loadMesh(dir / "good.dae").triangleCount(), 1U);
  const auto replaced = [&](const std::string& from, const std::string& to) {
    std::string text = good;
    text.replace(text.find(from), from.size(), to);
    return text;
  };
  expectRefused(dir / "bad.dae", {
      {"holds 'z' where a whole number", replaced("<p>0 1 2</p>", "<p>z 1 2</p>")},
      {"holds '-1' where a whole number", replaced("<p>0 1 2</p>", "<p>0 -1 2</p>")},
      {"holds 2 indices where its count and inputs need 3", replaced("<p>0 1 2</p>", "<p>0 1</p>")},
      {"<triangles> on line 1 has no count", replaced("<triangles count='1'>", "<triangles>")},
      {"needs an offset from 0 to 64", replaced("offset='0'", "offset='x'")},
      {"<float_array> on line 1 has no count", collada("<float_array id='pa' cunt='9'>0 0 0 1 0 0 0 1 0</float_array>", accessor)},
      {"says count 8 but holds 9 values", collada("<float_array id='pa' count='8'>0 0 0 1 0 0 0 1 0</float_array>", accessor)},
      {"<accessor> on line 1 has no count", collada(array, "<accessor source='#pa' co\xfe\xfeunt='3' stride='3'>")},
      {"reads 12 values of 'pa', which holds 9", collada(array, "<accessor source='#pa' count='4' stride='3'>")},
      {"reads 4294967298 values", collada(array, "<accessor source='#pa' count='2147483649' stride='2'>")},
      {"stride that is not a positive whole number", collada(array, "<accessor source='#pa' count='3' stride='0'>")},
      {"names no array of the file", collada(array, "<accessor source='#elsewhere' count='3' stride='3'>")},
  }, "malformed Collada file");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fruitcover::scene

// Bilinear lookups between texel centres, wrapping at the edges (GL_REPEAT): the left edge
// blends the last column with the first, and whole periods of u or v change nothing. Texel
// values are small integers, so the halfway blends are exact.
TEST(Texture, SampleBlendsTexelsAndWraps) {
  fruitcover::scene::Texture t;
  t.width = 3;
  t.height = 2;
  // Red channel 10·column + 100·row, top row first; the other channels fixed.
  for (int j = 0; j < 2; ++j) {
    for (int i = 0; i < 3; ++i) {
      t.rgba.insert(t.rgba.end(), {static_cast<std::uint8_t>(10 * i + 100 * j), 7, 9, 255});
    }
  }
  const auto red = [&](float u, float v) { return t.sample(u, v)[0] * 255.0f; };
  const float top = 1.0f - 0.25f;  // centre of row 0 (v = 1 is the top)
  EXPECT_FLOAT_EQ(red(0.5f / 3.0f, top), 0.0f);
  EXPECT_FLOAT_EQ(red(2.5f / 3.0f, top), 20.0f);
  EXPECT_FLOAT_EQ(red(0.5f / 3.0f, 0.25f), 100.0f);
  EXPECT_FLOAT_EQ(red(0.0f, top), 10.0f);      // halfway between column 2 (20) and column 0 (0)
  EXPECT_FLOAT_EQ(red(0.5f / 3.0f, 0.0f), 50.0f);  // halfway between row 1 (100) and row 0 (0)
  for (const float u : {0.25f, 0.0f, 0.5f}) {
    for (const float v : {0.25f, 0.75f, 0.0f}) {
      EXPECT_EQ(t.sample(u, v), t.sample(u + 1.0f, v)) << u << ", " << v;
      EXPECT_EQ(t.sample(u, v), t.sample(u - 3.0f, v + 2.0f)) << u << ", " << v;
    }
  }
}
