#include "fruitcover/core/constants.hpp"
#include "fruitcover/perception/scan_builder.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/map/roi_map.hpp"
#include "fruitcover/perception/roi_detector.hpp"
#include "fruitcover/scene/scenarios.hpp"
#include "fruitcover/scene/sdf_loader.hpp"
#include "fruitcover/renderer/renderer.hpp"
#include "fruitcover/testsupport/shared_data.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>

namespace fruitcover::map {
namespace {

Key keyAt(const RoiMap& map, double x, double y, double z) {
  Key k;
  EXPECT_TRUE(map.keyOf(Vec3(x, y, z), k));
  return k;
}
Key shifted(const Key& k, int dx, int dy, int dz) {
  return Key(static_cast<octomap::key_type>(k[0] + dx), static_cast<octomap::key_type>(k[1] + dy),
             static_cast<octomap::key_type>(k[2] + dz));
}

TEST(RoiMap, StatesOfHandBuiltVoxels) {
  RoiMap map;
  const Key k = keyAt(map, 0.105, 0.205, 0.305);
  EXPECT_EQ(map.state(k), VoxelState::Unknown);
  map.setVoxel(k, VoxelState::Free);
  EXPECT_EQ(map.state(k), VoxelState::Free);
  map.setVoxel(k, VoxelState::Occupied, true);
  EXPECT_EQ(map.state(Vec3(0.105, 0.205, 0.305)), VoxelState::Occupied);
  EXPECT_TRUE(map.isRoi(k));
  map.setVoxel(k, VoxelState::Unknown);
  EXPECT_EQ(map.state(k), VoxelState::Unknown);
  EXPECT_TRUE(map.roiVoxels().empty());
}

// The change log: boxes after a revision are united; a change everywhere, a revision from the
// future or one older than the log keeps make since() say "rebuild" (nullopt).
TEST(MapChangeLog, UnitesTheBoxesAfterARevision) {
  MapChangeLog log;
  EXPECT_EQ(log.revision(), 0U);
  ASSERT_TRUE(log.since(0).has_value());
  EXPECT_TRUE(log.since(0)->empty());
  log.record(Aabb{Vec3(0, 0, 0), Vec3(1, 1, 1)});
  log.record(Aabb{Vec3(2, -1, 0), Vec3(3, 0, 0.5)});
  EXPECT_EQ(log.revision(), 2U);
  const std::optional<Aabb> both = log.since(0);
  ASSERT_TRUE(both.has_value());
  EXPECT_EQ(both->min, Vec3(0, -1, 0));
  EXPECT_EQ(both->max, Vec3(3, 1, 1));
  const std::optional<Aabb> last = log.since(1);
  ASSERT_TRUE(last.has_value());
  EXPECT_EQ(last->min, Vec3(2, -1, 0));
  EXPECT_TRUE(log.since(2)->empty());
  EXPECT_FALSE(log.since(3).has_value());
  log.recordEverywhere();
  EXPECT_FALSE(log.since(2).has_value());
  ASSERT_TRUE(log.since(3).has_value());
  EXPECT_TRUE(log.since(3)->empty());
  for (std::size_t i = 0; i < MapChangeLog::kKept + 1; ++i) log.record(Aabb{Vec3::Zero(), Vec3::Ones()});
  EXPECT_FALSE(log.since(3).has_value());  // the first change after 3 is no longer kept
  EXPECT_TRUE(log.since(log.revision() - MapChangeLog::kKept).has_value());
}

// Every map has its own identity; clearing and setting voxels by hand are changes everywhere.
TEST(MapChangeLog, MapsRecordTheirChanges) {
  RoiMap a;
  const RoiMap b;
  EXPECT_NE(a.identity(), b.identity());
  Key key;
  ASSERT_TRUE(a.keyOf(Vec3(0.1, 0.1, 0.1), key));
  a.setVoxel(key, VoxelState::Occupied);
  EXPECT_FALSE(a.changes().since(0).has_value());
  const std::uint64_t before = a.changes().revision();
  LabelledScan scan;
  scan.origin = Vec3(0, 0, 0.5);
  scan.points = {Eigen::Vector3f(0.5f, 0.2f, 0.3f), Eigen::Vector3f(-0.2f, 0.4f, 0.1f)};
  a.insert(scan);
  const std::optional<Aabb> changed = a.changes().since(before);
  ASSERT_TRUE(changed.has_value());
  EXPECT_TRUE(changed->contains(Vec3(0.5, 0.2, 0.3)) && changed->contains(Vec3(-0.2, 0.4, 0.1)) &&
              changed->contains(scan.origin));
  a.clear();
  EXPECT_FALSE(a.changes().since(before + 1).has_value());
}

// Removing ROI voxels updates the proximity field only near them, and the field is exactly the
// one of a map built with the remaining ROI voxels alone.
TEST(RoiMap, ProximityAfterRemovalsEqualsARebuild) {
  RoiMap changed;
  RoiMap fresh;
  Rng rng(3);
  std::vector<Key> keys;
  for (int i = 0; i < 300; ++i) {
    Key key;
    ASSERT_TRUE(changed.keyOf(rng.uniform3(Vec3(-1.5, -0.3, 0.0), Vec3(1.5, 0.3, 1.0)), key));
    changed.setVoxel(key, VoxelState::Occupied, true);
    keys.push_back(key);
  }
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (i % 3 == 0) {
      changed.setVoxel(keys[i], VoxelState::Free);
    }
  }
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (i % 3 != 0 && changed.isRoi(keys[i])) fresh.setVoxel(keys[i], VoxelState::Occupied, true);
  }
  ASSERT_EQ(changed.roiVoxels().size(), fresh.roiVoxels().size());
  int near = 0;
  for (double x = -1.9; x <= 1.9; x += 0.025) {
    for (double y = -0.7; y <= 0.7; y += 0.025) {
      for (double z = -0.4; z <= 1.4; z += 0.05) {
        const Vec3 p(x, y, z);
        ASSERT_EQ(changed.proximityDistance(p), fresh.proximityDistance(p)) << p.transpose();
        near += std::isfinite(fresh.proximityDistance(p)) ? 1 : 0;
      }
    }
  }
  EXPECT_GT(near, 1000);
  EXPECT_EQ(changed.proximityGrid().dims, fresh.proximityGrid().dims);
}

TEST(RoiMap, RoiFrontierDefinition) {
  RoiMap map;
  const Key roi = keyAt(map, 0.505, 0.505, 0.505);
  map.setVoxel(roi, VoxelState::Occupied, true);
  // +x neighbour: free with unknown neighbours → ROI frontier.
  const Key px = shifted(roi, 1, 0, 0);
  map.setVoxel(px, VoxelState::Free);
  // −x neighbour: free but every 6-neighbour known → not a frontier.
  const Key mx = shifted(roi, -1, 0, 0);
  map.setVoxel(mx, VoxelState::Free);
  for (const auto& d : {std::array{-1, 0, 0}, std::array{0, 1, 0}, std::array{0, -1, 0}, std::array{0, 0, 1},
                        std::array{0, 0, -1}}) {
    map.setVoxel(shifted(mx, d[0], d[1], d[2]), VoxelState::Occupied);
  }
  // A free voxel with unknown neighbours that is not next to an ROI: not an ROI frontier.
  map.setVoxel(shifted(roi, 3, 0, 0), VoxelState::Free);
  const std::vector<Key> frontiers = map.roiFrontiers();
  ASSERT_EQ(frontiers.size(), 1U);
  EXPECT_EQ(frontiers[0], px);
  Aabb elsewhere;
  elsewhere.extend(Vec3(0, 0, 0));
  elsewhere.extend(Vec3(0.1, 0.1, 0.1));
  EXPECT_TRUE(map.roiFrontiers(&elsewhere).empty());
}

TEST(RoiMap, GeneralFrontierDefinition) {
  RoiMap map;
  const Key wall = keyAt(map, 0.205, 0.205, 0.205);
  map.setVoxel(wall, VoxelState::Occupied);
  const Key a = shifted(wall, 1, 0, 0);  // free, next to occupied and unknown → frontier
  map.setVoxel(a, VoxelState::Free);
  const Key b = shifted(wall, 3, 0, 0);  // free, unknown around but no occupied neighbour
  map.setVoxel(b, VoxelState::Free);
  Aabb box;
  box.extend(Vec3(0.1, 0.1, 0.1));
  box.extend(Vec3(0.3, 0.3, 0.3));
  const std::vector<Key> frontiers = map.generalFrontiers(box);
  ASSERT_EQ(frontiers.size(), 1U);
  EXPECT_EQ(frontiers[0], a);
  Aabb outside;
  outside.extend(Vec3(0.5, 0.5, 0.5));
  outside.extend(Vec3(0.6, 0.6, 0.6));
  EXPECT_TRUE(map.generalFrontiers(outside).empty());
}

TEST(RoiMap, RayWalkReportsStatesAndStopsAtOccupied) {
  RoiMap map;
  // Along +x from x = 0.005: free, free, unknown, ROI (occupied), then a free voxel never reached.
  const Key start = keyAt(map, 0.005, 0.005, 0.005);
  map.setVoxel(start, VoxelState::Free);
  map.setVoxel(shifted(start, 1, 0, 0), VoxelState::Free);
  map.setVoxel(shifted(start, 3, 0, 0), VoxelState::Occupied, true);
  map.setVoxel(shifted(start, 4, 0, 0), VoxelState::Free);
  std::vector<RoiMap::RayCell> cells;
  const std::size_t n = map.walkRay(Vec3(0.005, 0.005, 0.005), Vec3(0.085, 0.005, 0.005), [&](const RoiMap::RayCell& c) {
    cells.push_back(c);
    return true;
  });
  ASSERT_EQ(n, 4U);
  EXPECT_EQ(cells[0].state, VoxelState::Free);
  EXPECT_EQ(cells[1].state, VoxelState::Free);
  EXPECT_EQ(cells[2].state, VoxelState::Unknown);
  EXPECT_EQ(cells[3].state, VoxelState::Occupied);
  EXPECT_TRUE(cells[3].roi);
  EXPECT_EQ(cells[3].key, shifted(start, 3, 0, 0));
  // The visitor can stop early; NaN ends give nothing.
  EXPECT_EQ(map.walkRay(Vec3(0.005, 0.005, 0.005), Vec3(0.085, 0.005, 0.005), [](const RoiMap::RayCell&) { return false; }),
            1U);
  EXPECT_EQ(map.walkRay(Vec3(0.005, 0.005, 0.005), Vec3(std::nan(""), 0, 0), [](const RoiMap::RayCell&) { return true; }),
            0U);
}

TEST(RoiMap, ParamsFromYamlAreChecked) {
  const MapParams p = MapParams::fromYaml(YamlField::fromString("resolution: 0.02\nroi_threshold: 1.0\n", "map.yaml"));
  EXPECT_DOUBLE_EQ(p.resolution, 0.02);
  EXPECT_FLOAT_EQ(p.roi.threshold, 1.0f);
  EXPECT_THROW(MapParams::fromYaml(YamlField::fromString("prob_hit: 0.3\n", "map.yaml")), InputError);
  EXPECT_THROW(MapParams::fromYaml(YamlField::fromString("resolutoin: 0.3\n", "map.yaml")), InputError);
  // The fruit instances' fields are not the octree's (fruits::FruitMapParams reads them).
  EXPECT_THROW(MapParams::fromYaml(YamlField::fromString("shape_typical_axis: 0.02\n", "map.yaml")), InputError);
}

TEST(RoiMap, ProximityWeightFollowsThePaperFormula) {
  RoiMap map;  // d_max = 0.3 m on a 5 cm grid
  // ROI voxel centre (0.025, 0.025, 0.025) is also the centre of a 5 cm proximity cell.
  const Key roi = keyAt(map, 0.025, 0.025, 0.025);
  map.setVoxel(roi, VoxelState::Occupied, true);
  const auto weight = [&](double d) { return map.proximityWeight(Vec3(0.025 + d, 0.025, 0.025)); };
  EXPECT_NEAR(weight(0.0), 1.0, 1e-6);
  EXPECT_NEAR(weight(0.1), 0.5 + 0.5 * (0.3 - 0.1) / 0.3, 1e-6);
  EXPECT_NEAR(weight(0.25), 0.5 + 0.5 * (0.3 - 0.25) / 0.3, 1e-6);
  EXPECT_DOUBLE_EQ(weight(0.35), 0.5);
  // A second ROI nearer to a query point lowers its distance (incremental update).
  map.setVoxel(keyAt(map, 0.225, 0.025, 0.025), VoxelState::Occupied, true);
  EXPECT_NEAR(weight(0.25), 0.5 + 0.5 * (0.3 - 0.05) / 0.3, 1e-6);
  // Removing it rebuilds the field; clearing the map empties it.
  map.setVoxel(keyAt(map, 0.225, 0.025, 0.025), VoxelState::Free);
  EXPECT_NEAR(weight(0.25), 0.5 + 0.5 * (0.3 - 0.25) / 0.3, 1e-6);
  map.clear();
  EXPECT_DOUBLE_EQ(weight(0.0), 0.5);
}

TEST(RoiMap, ClustersUse26ConnectivityAndMinimumSize) {
  RoiMap map;
  const Key origin = keyAt(map, 0.005, 0.005, 0.005);
  // A diagonal line of 12 voxels (only corner-connected) is one cluster.
  for (int i = 0; i < 12; ++i) {
    map.setVoxel(shifted(origin, i, i, i), VoxelState::Occupied, true);
  }
  // Five voxels far away: below the minimum of 10.
  for (int i = 0; i < 5; ++i) {
    map.setVoxel(shifted(origin, 50 + i, 0, 0), VoxelState::Occupied, true);
  }
  const std::vector<RoiCluster> clusters = map.clusters(10);
  ASSERT_EQ(clusters.size(), 1U);
  EXPECT_EQ(clusters[0].voxels.size(), 12U);
  EXPECT_TRUE(clusters[0].center.isApprox(Vec3::Constant(0.005 + 0.055), 1e-9));
  EXPECT_LT(clusters[0].box.min.norm(), 1e-9);
  EXPECT_LT((clusters[0].box.max - Vec3::Constant(0.12)).norm(), 1e-9);
  EXPECT_EQ(map.clusters(5).size(), 2U);
}

// Every voxel of a box around the plants reads the same in the flat mirror as in the tree:
// after inserts, after hand edits, after a save and load, and after clear.
void expectKnownSpaceMatchesTree(const RoiMap& map, const Aabb& box) {
  Key lo;
  Key hi;
  ASSERT_TRUE(map.keyOf(box.min, lo));
  ASSERT_TRUE(map.keyOf(box.max, hi));
  KnownSpace::Reader reader(map.knownSpace());
  std::size_t known = 0;
  for (unsigned z = lo[2]; z <= hi[2]; z += 1) {
    for (unsigned y = lo[1]; y <= hi[1]; y += 1) {
      for (unsigned x = lo[0]; x <= hi[0]; x += 1) {
        const Key k(static_cast<octomap::key_type>(x), static_cast<octomap::key_type>(y), static_cast<octomap::key_type>(z));
        const auto expected = static_cast<std::uint8_t>(map.state(k));
        ASSERT_EQ(reader.get(k), expected) << x << " " << y << " " << z;
        known += expected != 0 ? 1 : 0;
      }
    }
  }
  EXPECT_GT(known, 10000U);  // the views saw the plants: the comparison is not over empty space
  // forEachOccupied lists exactly the occupied voxels the tree has (pruned leaves expanded), each once.
  std::vector<std::uint64_t> listed;
  map.knownSpace().forEachOccupied([&](const Key& k) { listed.push_back((std::uint64_t{k[0]} << 32U) | (std::uint64_t{k[1]} << 16U) | k[2]); });
  std::vector<std::uint64_t> expected;
  for (const OccupiedVoxel& v : map.occupiedVoxels()) {
    Key k;
    ASSERT_TRUE(map.keyOf(v.center, k));
    EXPECT_EQ(k, v.key);
    expected.push_back((std::uint64_t{k[0]} << 32U) | (std::uint64_t{k[1]} << 16U) | k[2]);
  }
  std::sort(listed.begin(), listed.end());
  std::sort(expected.begin(), expected.end());
  EXPECT_GT(expected.size(), 1000U);
  EXPECT_EQ(listed, expected);
}

TEST(RoiMap, KnownSpaceMirrorsTheTree) {
  const scene::Scene world = scene::builtInScenario("paper-1");
  const sensor::Renderer renderer(world, scene::extractGroundTruth(world));
  const perception::ScanBuilder scans(perception::RoiDetectorParams::globalPlanner(), 0.01);
  RoiMap map;
  for (const Vec3& eye : {Vec3(0.2, 0.0, 0.7), Vec3(-0.3, 0.05, 0.6), Vec3(0.6, 0.1, 0.6)}) {
    const sensor::RgbdFrame frame = renderer.renderRgbd(lookAtPose(eye, Vec3(0.0, 0.56, 0.4))).frame;
    map.insert(scans.build(frame));
  }
  const Aabb box{Vec3(-0.5, 0.2, 0.0), Vec3(0.5, 0.9, 0.8)};
  expectKnownSpaceMatchesTree(map, box);
  const Key k = keyAt(map, 0.005, 0.505, 0.405);
  map.setVoxel(k, VoxelState::Occupied, true);
  map.setVoxel(shifted(k, 1, 0, 0), VoxelState::Unknown);
  expectKnownSpaceMatchesTree(map, box);
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "fruitcover_known_space.ot";
  map.save(file);
  const RoiMap loaded = RoiMap::load(file);
  std::filesystem::remove(file);
  expectKnownSpaceMatchesTree(loaded, box);
  EXPECT_GT(loaded.knownSpace().chunkCount(), 0U);
  map.clear();
  EXPECT_EQ(map.knownSpace().chunkCount(), 0U);
}

TEST(RoiMap, World14FromEightViewsFindsTheFruits) {
  FRUITCOVER_REQUIRE_SHARED_DATA();
  scene::MeshLibrary meshes;
  const scene::Scene world = scene::loadSdfWorld(fruitcover::testing::worldFile("world14"),
                                                 scene::ModelPath{{fruitcover::testing::modelsDir()}}, meshes);
  const scene::GroundTruth truth = scene::extractGroundTruth(world);
  const sensor::Renderer renderer(world, truth);
  const perception::ScanBuilder scans(perception::RoiDetectorParams::globalPlanner(), 0.01);
  RoiMap map;
  for (const char* plant : {"capsicum_plant_6", "capsicum_plant_6_0"}) {
    const Vec3 base = world.models[static_cast<std::size_t>(world.findModel(plant))].world_from_model.translation();
    const Vec3 target = base + Vec3(-0.07, 0.03, 0.38);
    for (int k = 0; k < 4; ++k) {
      const double a = -kPi / 2 + k * kPi / 2 + 0.3;
      const Vec3 eye = target + Vec3(0.45 * std::cos(a), 0.45 * std::sin(a), 0.15 * (k % 2 == 0 ? 1 : -1));
      const sensor::RgbdFrame frame = renderer.renderRgbd(lookAtPose(eye, target)).frame;
      map.insert(scans.build(frame));
    }
  }
  const std::vector<RoiCluster> clusters = map.clusters(10);
  int found = 0;
  for (const scene::Fruit& fruit : truth.fruits) {
    const bool near = std::any_of(clusters.begin(), clusters.end(),
                                  [&](const RoiCluster& c) { return (c.center - fruit.center).norm() < 0.05; });
    found += near ? 1 : 0;
  }
  RecordProperty("fruits_found", found);
  // 12 is also the most any views can give with 26-connected clusters: VG07_6 has two pairs of
  // fruits that touch (ids 2 + 6 and 9 + 13 here), whose ROI voxels merge into one cluster centred
  // between them (3.8 and 5.7 cm off). The rendering is deterministic, so this is not flaky.
  EXPECT_GE(found, 12) << clusters.size() << " clusters";
}

}  // namespace
}  // namespace fruitcover::map
