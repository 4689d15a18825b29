#include "fruitcover/testsupport/scratch_dir.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/map/roi_map.hpp"

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <memory>
#include <set>
#include <sstream>
#include <thread>
#include <vector>
#include <string_view>

#include <filesystem>
#include <fstream>

namespace fruitcover::map {
namespace {

namespace fs = std::filesystem;

// One ray along +x from the origin to a point 5 cm away, with an ROI flag.
LabelledScan ray(bool roi, float x = 0.055f) {
  LabelledScan cloud;
  cloud.origin = Vec3(0.005, 0.005, 0.005);
  cloud.points = {Eigen::Vector3f(x, 0.005f, 0.005f)};
  cloud.roi = {static_cast<std::uint8_t>(roi ? 1 : 0)};
  return cloud;
}

float sequentialSum(float step, int k, float lo, float hi) {
  float v = 0.0f;
  for (int i = 0; i < k; ++i) {
    v = std::clamp(v + step, lo, hi);
  }
  return v;
}

TEST(RoiOcTree, ExactLogOddsAfterKHitsAndMisses) {
  RoiMap map;
  const RoiOcTree& tree = map.tree();
  // REFERENCE §4: hit +0.847, miss −0.405, clamps [−2.0, 3.5] (as float log-odds of 0.7, 0.4, 0.1192, 0.971).
  EXPECT_NEAR(tree.getProbHitLog(), 0.8473f, 1e-4f);
  EXPECT_NEAR(tree.getProbMissLog(), -0.4055f, 1e-4f);
  EXPECT_NEAR(tree.getClampingThresMinLog(), -1.9994f, 1e-3f);
  EXPECT_NEAR(tree.getClampingThresMaxLog(), 3.5115f, 1e-3f);
  Key end;
  Key middle;
  ASSERT_TRUE(map.keyOf(Vec3(0.055, 0.005, 0.005), end));
  ASSERT_TRUE(map.keyOf(Vec3(0.025, 0.005, 0.005), middle));
  for (int k = 1; k <= 8; ++k) {
    map.insert(ray(true));
    const float lo = tree.getClampingThresMinLog();
    const float hi = tree.getClampingThresMaxLog();
    EXPECT_EQ(tree.search(end)->getLogOdds(), sequentialSum(tree.getProbHitLog(), k, lo, hi)) << k;
    EXPECT_EQ(tree.search(middle)->getLogOdds(), sequentialSum(tree.getProbMissLog(), k, lo, hi)) << k;
    EXPECT_EQ(tree.search(end)->roiLogOdds(), sequentialSum(0.847f, k, lo, hi)) << k;
  }
  // Clamped: 8 hits pass 3.5, 8 misses pass −2.0.
  EXPECT_EQ(tree.search(end)->getLogOdds(), tree.getClampingThresMaxLog());
  EXPECT_EQ(tree.search(middle)->getLogOdds(), tree.getClampingThresMinLog());
  EXPECT_EQ(tree.search(end)->roiLogOdds(), tree.roiClampMax());
}

TEST(RoiOcTree, RoiMissesAndThreshold) {
  RoiMap map;
  Key end;
  ASSERT_TRUE(map.keyOf(Vec3(0.055, 0.005, 0.005), end));
  map.insert(ray(true));
  EXPECT_TRUE(map.isRoi(end)) << "one net ROI hit is above the threshold 0";
  map.insert(ray(false));
  map.insert(ray(false));
  EXPECT_EQ(map.tree().search(end)->roiLogOdds(), 0.847f - 0.405f - 0.405f);
  EXPECT_TRUE(map.isRoi(end)) << "0.847 − 2·0.405 = 0.037 is still above 0";
  map.insert(ray(false));
  EXPECT_FALSE(map.isRoi(end)) << "a third non-ROI hit takes it below";
  EXPECT_TRUE(map.roiVoxels().empty());
}

TEST(RoiOcTree, RoiWinsWithinOneScan) {
  RoiMap map;
  LabelledScan cloud = ray(false);
  cloud.points.push_back(Eigen::Vector3f(0.056f, 0.006f, 0.004f));  // same voxel, ROI
  cloud.roi.push_back(1);
  map.insert(cloud);
  Key end;
  ASSERT_TRUE(map.keyOf(Vec3(0.055, 0.005, 0.005), end));
  EXPECT_EQ(map.tree().search(end)->roiLogOdds(), 0.847f);
  EXPECT_EQ(map.tree().search(end)->getLogOdds(), map.tree().getProbHitLog()) << "one hit per voxel per scan";
}

TEST(RoiOcTree, FreeRaysLeaveRoiValueAlone) {
  RoiMap map;
  map.insert(ray(true, 0.035f));  // ROI at x = 3.5 cm
  Key roi_key;
  ASSERT_TRUE(map.keyOf(Vec3(0.035, 0.005, 0.005), roi_key));
  const float before = map.tree().search(roi_key)->roiLogOdds();
  map.insert(ray(false, 0.095f));  // passes through the ROI voxel as free space
  EXPECT_EQ(map.tree().search(roi_key)->roiLogOdds(), before);
  EXPECT_LT(map.tree().search(roi_key)->getLogOdds(), map.tree().getProbHitLog());
}

TEST(RoiOcTree, OtRoundTripKeepsBothValues) {
  const fs::path dir = ::fruitcover::testing::scratchDir("ot");
  fs::create_directories(dir);
  RoiMap map;
  map.insert(ray(true));
  map.insert(ray(false, 0.105f));
  map.save(dir / "m.ot");
  const RoiMap loaded = RoiMap::load(dir / "m.ot");
  ASSERT_EQ(loaded.tree().size(), map.tree().size());
  for (auto it = map.tree().begin_leafs(); it != map.tree().end_leafs(); ++it) {
    const RoiOcTreeNode* other = loaded.tree().search(it.getKey());
    ASSERT_NE(other, nullptr);
    EXPECT_EQ(other->getLogOdds(), it->getLogOdds());
    EXPECT_EQ(other->roiLogOdds(), it->roiLogOdds());
  }
  EXPECT_EQ(loaded.roiVoxels().size(), map.roiVoxels().size());
  // The .bt export is a standard OcTree that stock OctoMap reads with the same occupancy.
  map.exportBinaryOcTree(dir / "m.bt");
  octomap::OcTree stock(0.1);
  ASSERT_TRUE(stock.readBinary((dir / "m.bt").string()));
  EXPECT_DOUBLE_EQ(stock.getResolution(), 0.01);
  for (auto it = map.tree().begin_leafs(); it != map.tree().end_leafs(); ++it) {
    const octomap::OcTreeNode* node = stock.search(it.getKey());
    ASSERT_NE(node, nullptr);
    EXPECT_EQ(stock.isNodeOccupied(node), map.tree().isNodeOccupied(*it));
  }
  fs::remove_all(dir);
}

TEST(RoiOcTree, CorruptFilesGiveClearErrors) {
  const fs::path dir = ::fruitcover::testing::scratchDir("ot_bad");
  fs::create_directories(dir);
  const auto error = [](const fs::path& p) {
    try {
      RoiMap::load(p);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error(dir / "missing.ot").find("missing.ot: map file (.ot or .bt) not found"), std::string::npos);
  EXPECT_NE(error(dir).find("is a folder, expected a map file (.ot or .bt)"), std::string::npos);
  std::ofstream(dir / "text.ot") << "hello\n";
  EXPECT_NE(error(dir / "text.ot").find("not an OctoMap map: the first line is 'hello'"), std::string::npos);
  RoiMap map;
  map.insert(ray(true));
  map.save(dir / "good.ot");
  std::string bytes;
  {
    std::ifstream in(dir / "good.ot", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::ofstream(dir / "cut.ot", std::ios::binary) << bytes.substr(0, bytes.size() - 20);
  EXPECT_NE(error(dir / "cut.ot").find("truncated"), std::string::npos) << error(dir / "cut.ot");
  octomap::OcTree other(0.01);
  other.updateNode(octomap::point3d(0, 0, 0), true);
  other.write((dir / "plain.ot").string());
  EXPECT_NE(error(dir / "plain.ot").find("holds a 'OcTree'"), std::string::npos);
  fs::remove_all(dir);
}

// A small map's bytes, as save writes them.
std::string smallMapBytes(const std::string& extension) {
  RoiMap map;
  map.insert(ray(true));
  map.insert(ray(false, 0.085f));
  std::ostringstream out(std::ios::binary);
  if (extension == ".bt") return map.tree().binaryOcTreeBytes();
  map.tree().write(out);
  return out.str();
}

std::string loadError(std::string_view bytes) {
  try {
    RoiOcTree::readBytes(bytes, "map");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// The crashes the issue found: garbage after a valid header, truncation, a header alone, and a
// node stream nested deeper than the tree. Every prefix of a valid file is refused cleanly.
TEST(RoiOcTree, ReaderRefusesEveryCorruptionWithoutCrashing) {
  for (const std::string extension : {".ot", ".bt"}) {
    const std::string good = smallMapBytes(extension);
    ASSERT_NO_THROW(RoiOcTree::readBytes(good, "map")) << extension;
    const std::size_t data = good.find("data\n") + 5;
    for (std::size_t n = 0; n < good.size(); ++n) {
      EXPECT_NE(loadError(std::string_view(good).substr(0, n)), "") << extension << ": a prefix of " << n << " bytes was accepted";
    }
    EXPECT_NE(loadError(good.substr(0, data)).find("truncated"), std::string::npos) << extension << ": header only";
    EXPECT_NE(loadError(good + "x").find("1 bytes after the last node"), std::string::npos) << extension;
    std::string garbage = good.substr(0, data);
    for (int i = 0; i < 20000; ++i) garbage += static_cast<char>(0xFF);
    EXPECT_NE(loadError(garbage), "") << extension << ": garbage after the header";
  }
  // .ot: every node claims child 0 — a chain far deeper than 16 levels.
  std::string deep = "# Octomap OcTree file\nid RoiOcTree\nsize 100000\nres 0.01\ndata\n";
  for (int i = 0; i < 100000; ++i) deep += std::string(8, '\0') + '\x01';
  EXPECT_NE(loadError(deep).find("below the tree's 16 levels"), std::string::npos) << loadError(deep);
  std::string deep_bt = "# Octomap OcTree binary file\nid OcTree\nsize 100000\nres 0.01\ndata\n";
  for (int i = 0; i < 100000; ++i) deep_bt += std::string("\x03\x00", 2);
  EXPECT_NE(loadError(deep_bt).find("leaf level"), std::string::npos) << loadError(deep_bt);
  EXPECT_NE(loadError("# Octomap OcTree file\nid RoiOcTree\nsize 4000000000\nres 0.01\ndata\nxx").find("claims 4000000000 nodes"),
            std::string::npos);
  EXPECT_NE(loadError("# Octomap OcTree file\nid RoiOcTree\nsize -3\nres 0.01\ndata\n").find("size: expected a node count"),
            std::string::npos);
  EXPECT_NE(loadError("# Octomap OcTree file\nid RoiOcTree\nsize 1\nres nan\ndata\n").find("res: expected a resolution"),
            std::string::npos);
  EXPECT_NE(loadError("# Octomap OcTree file\nsize 1\nres 0.01\ndata\n").find("before the header's id"), std::string::npos);
}

// A .bt written for octovis reads back with the same occupancy (and no ROI voxels).
TEST(RoiOcTree, BinaryTreesReadBackWithTheSameOccupancy) {
  RoiMap map;
  map.insert(ray(true));
  map.insert(ray(false, 0.085f));
  const std::unique_ptr<RoiOcTree> back = RoiOcTree::readBytes(map.tree().binaryOcTreeBytes(), "map.bt");
  const std::unique_ptr<octomap::OcTree> reference = map.tree().toOcTree();
  std::size_t leaves = 0;
  for (auto it = reference->begin_leafs(); it != reference->end_leafs(); ++it) {
    const RoiOcTreeNode* node = back->search(it.getKey(), static_cast<unsigned>(it.getDepth()));
    ASSERT_NE(node, nullptr);
    EXPECT_EQ(back->isNodeOccupied(node), reference->isNodeOccupied(*it));
    EXPECT_LE(node->roiLogOdds(), 0.0f);
    ++leaves;
  }
  EXPECT_GE(leaves, 5u);
  EXPECT_EQ(back->size(), reference->size());
}

TEST(RoiOcTree, PruningNeedsEqualRoiValues) {
  RoiMap map;
  Key base;
  ASSERT_TRUE(map.keyOf(Vec3(0.005, 0.005, 0.005), base));
  // Align to an 8-voxel block: all eight occupied and ROI → the parent collapses.
  const Key b(static_cast<octomap::key_type>(base[0] & ~1), static_cast<octomap::key_type>(base[1] & ~1),
              static_cast<octomap::key_type>(base[2] & ~1));
  for (int i = 0; i < 8; ++i) {
    map.setVoxel(Key(static_cast<octomap::key_type>(b[0] + (i & 1)), static_cast<octomap::key_type>(b[1] + ((i >> 1) & 1)),
                     static_cast<octomap::key_type>(b[2] + ((i >> 2) & 1))),
                 VoxelState::Occupied, i != 7);
  }
  const std::size_t before = map.tree().size();
  map.setVoxel(Key(static_cast<octomap::key_type>(b[0] + 1), static_cast<octomap::key_type>(b[1] + 1),
                   static_cast<octomap::key_type>(b[2] + 1)),
               VoxelState::Occupied, true);
  EXPECT_EQ(map.tree().size(), before - 8) << "equal occupancy and ROI: the 8 leaves merge";
  EXPECT_EQ(map.roiVoxels().size(), 8U);
}

}  // namespace
}  // namespace fruitcover::map

namespace fruitcover::map {
namespace {

// The node pool (node_pool.cpp): nodes made on one thread and freed on another are handed on
// in batches and made again elsewhere; no two live nodes ever share memory, and a node keeps
// its values while others come and go. 20 000 nodes is several of the pool's 4096-node batches.
TEST(RoiOcTreeNodePool, NodesMadeAndFreedOnDifferentThreadsNeverOverlap) {
  constexpr int kNodes = 20000;
  std::vector<std::unique_ptr<RoiOcTreeNode>> first(kNodes);
  std::thread([&] {
    for (int i = 0; i < kNodes; ++i) {
      first[static_cast<std::size_t>(i)] = std::make_unique<RoiOcTreeNode>();
      first[static_cast<std::size_t>(i)]->setLogOdds(static_cast<float>(i));
    }
  }).join();
  // Free every other one on this thread, then make as many again on a third.
  for (std::size_t i = 0; i < first.size(); i += 2) first[i].reset();
  std::vector<std::unique_ptr<RoiOcTreeNode>> second(kNodes / 2);
  std::thread([&] {
    for (int i = 0; i < kNodes / 2; ++i) {
      second[static_cast<std::size_t>(i)] = std::make_unique<RoiOcTreeNode>();
      second[static_cast<std::size_t>(i)]->setLogOdds(-1.0f - static_cast<float>(i));
      second[static_cast<std::size_t>(i)]->setRoiLogOdds(2.0f);
    }
  }).join();
  std::set<const void*> addresses;
  for (std::size_t i = 1; i < first.size(); i += 2) {
    ASSERT_EQ(first[i]->getLogOdds(), static_cast<float>(i));
    ASSERT_EQ(first[i]->roiLogOdds(), 0.0f);
    addresses.insert(first[i].get());
  }
  for (std::size_t i = 0; i < second.size(); ++i) {
    ASSERT_EQ(second[i]->getLogOdds(), -1.0f - static_cast<float>(i));
    addresses.insert(second[i].get());
  }
  EXPECT_EQ(addresses.size(), static_cast<std::size_t>(kNodes));
}

}  // namespace
}  // namespace fruitcover::map
