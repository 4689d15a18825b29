#include "fruitcover/core/rng.hpp"
#include "fruitcover/map/roi_map.hpp"

#include <octomap/OcTree.h>
#include <tbb/global_control.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace fruitcover::map {
namespace {

TEST(WalkRayKeys, MatchesOctoMapComputeRayKeysExactly) {
  const RoiOcTree tree(0.01);
  const octomap::OcTree stock(0.01);
  Rng rng(11);
  octomap::KeyRay stock_ray;
  for (int i = 0; i < 10000; ++i) {
    const Eigen::Vector3f pa = rng.uniform3(Vec3(-1, -1, 0), Vec3(1, 1, 2)).cast<float>();
    const octomap::point3d a(pa.x(), pa.y(), pa.z());
    // Mix long rays with short ones and axis-aligned ones (zero direction components).
    const Eigen::Vector3f pb = rng.uniform3(Vec3(-1, -1, 0), Vec3(1, 1, 2)).cast<float>();
    octomap::point3d b(pb.x(), pb.y(), pb.z());
    if (i % 7 == 0) {
      b.y() = a.y();
    }
    if (i % 11 == 0) {
      b = a + octomap::point3d(0.013f, -0.002f, 0.0f);
    }
    ASSERT_TRUE(stock.computeRayKeys(a, b, stock_ray));
    std::vector<octomap::OcTreeKey> ours;
    ASSERT_TRUE(walkRayKeys(tree, a, b, [&](const octomap::OcTreeKey& k) { ours.push_back(k); }));
    ASSERT_EQ(ours.size(), stock_ray.size()) << "ray " << i;
    std::size_t j = 0;
    for (const auto& k : stock_ray) {
      ASSERT_EQ(ours[j++], k) << "ray " << i;
    }
  }
}

// Rays that start or end a few keys from the tree's edge (±327.68 m at 1 cm), where OctoMap's
// 16-bit keys are at their limits, must match computeRayKeys too.
TEST(WalkRayKeys, MatchesComputeRayKeysAtTheTreesEdge) {
  const RoiOcTree tree(0.01);
  const octomap::OcTree stock(0.01);
  Rng rng(12);
  octomap::KeyRay stock_ray;
  const float edge = 327.67f;
  int near_margin = 0;
  for (int i = 0; i < 2000; ++i) {
    const float sign = i % 2 == 0 ? 1.0f : -1.0f;
    const Eigen::Vector3f near_edge(sign * (edge - static_cast<float>(rng.uniform(0.0, 0.4))),
                                    static_cast<float>(rng.uniform(-1.0, 1.0)), static_cast<float>(rng.uniform(-1.0, 1.0)));
    Eigen::Vector3f other = near_edge + rng.uniform3(Vec3(-0.5, -0.5, -0.5), Vec3(0.5, 0.5, 0.5)).cast<float>();
    other.x() = sign * (edge - static_cast<float>(rng.uniform(0.0, 0.5)));
    const octomap::point3d a(near_edge.x(), near_edge.y(), near_edge.z());
    const octomap::point3d b(other.x(), other.y(), other.z());
    ASSERT_TRUE(stock.computeRayKeys(a, b, stock_ray)) << "ray " << i;
    std::vector<octomap::OcTreeKey> ours;
    ASSERT_TRUE(walkRayKeys(tree, a, b, [&](const octomap::OcTreeKey& k) { ours.push_back(k); })) << "ray " << i;
    near_margin += std::abs(std::abs(a.x()) - edge) < 0.1f ? 1 : 0;
    ASSERT_EQ(ours.size(), stock_ray.size()) << "ray " << i;
    std::size_t j = 0;
    for (const auto& k : stock_ray) {
      ASSERT_EQ(ours[j++], k) << "ray " << i;
    }
  }
  EXPECT_GT(near_margin, 200);  // rays that start within 10 keys of the edge
}

// Random scans of a room-like scene: points on a few planes and blobs, from several origins.
std::vector<LabelledScan> randomScans(int count, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<LabelledScan> scans;
  for (int s = 0; s < count; ++s) {
    LabelledScan cloud;
    cloud.origin = rng.uniform3(Vec3(-0.3, -0.3, 0.5), Vec3(0.3, 0.3, 1.0));
    for (int i = 0; i < 6000; ++i) {
      const double u = rng.uniform();
      Eigen::Vector3f p;
      if (u < 0.4) {
        p = rng.uniform3(Vec3(-1, -1, 0), Vec3(1, 1, 0)).cast<float>();
      } else if (u < 0.6) {
        p = rng.uniform3(Vec3(1.2, -1, 0), Vec3(1.2, 1, 1.5)).cast<float>();
      } else {
        const Vec3 c(0.3 * std::cos(s), 0.3 * std::sin(s), 0.5);
        const double nx = rng.normal();
        const double ny = rng.normal();
        p = (c + 0.08 * Vec3(nx, ny, rng.normal())).cast<float>();
      }
      cloud.points.push_back(p);
      cloud.roi.push_back(u > 0.8 ? 1 : 0);
    }
    scans.push_back(std::move(cloud));
  }
  return scans;
}

// Stock OctoMap with the map's default sensor model (REFERENCE §4).
octomap::OcTree stockTree() {
  octomap::OcTree stock(0.01);
  stock.setProbHit(0.7);
  stock.setProbMiss(0.4);
  stock.setClampingThresMin(0.1192);
  stock.setClampingThresMax(0.971);
  return stock;
}

// Every voxel either tree knows, voxel by voxel (pruned leaves expanded): how many were compared
// and how many differ in their log-odds, bit for bit, or exist in one tree only.
struct VoxelComparison {
  std::size_t compared = 0;
  std::size_t differing = 0;
};
VoxelComparison compareVoxels(const RoiMap& ours, const octomap::OcTree& stock) {
  VoxelComparison result;
  for (auto it = stock.begin_leafs(); it != stock.end_leafs(); ++it) {
    const int side = 1 << (16 - it.getDepth());
    const int half = side / 2;
    for (int dz = 0; dz < side; ++dz) {
      for (int dy = 0; dy < side; ++dy) {
        for (int dx = 0; dx < side; ++dx) {
          const octomap::OcTreeKey k(static_cast<octomap::key_type>(it.getKey()[0] - half + dx),
                                     static_cast<octomap::key_type>(it.getKey()[1] - half + dy),
                                     static_cast<octomap::key_type>(it.getKey()[2] - half + dz));
          const RoiOcTreeNode* node = ours.tree().search(k);
          ++result.compared;
          result.differing += (node == nullptr || node->getLogOdds() != it->getLogOdds()) ? 1 : 0;
        }
      }
    }
  }
  for (auto it = ours.tree().begin_leafs(); it != ours.tree().end_leafs(); ++it) {
    result.differing += stock.search(it.getKey()) == nullptr ? 1 : 0;
  }
  return result;
}

TEST(FrameInserter, SameOccupancyAsStockInsertPointCloud) {
  RoiMap ours;
  octomap::OcTree stock = stockTree();
  for (const LabelledScan& scan : randomScans(4, 5)) {
    ours.insert(scan);
    octomap::Pointcloud cloud;
    for (const auto& p : scan.points) {
      cloud.push_back(p.x(), p.y(), p.z());
    }
    const octomap::point3d origin(static_cast<float>(scan.origin.x()), static_cast<float>(scan.origin.y()),
                                  static_cast<float>(scan.origin.z()));
    stock.insertPointCloud(cloud, origin);
  }
  const VoxelComparison voxels = compareVoxels(ours, stock);
  EXPECT_GT(voxels.compared, 50000U);
  EXPECT_EQ(voxels.differing, 0U) << "of " << voxels.compared;
  // The same tree, node for node (pruned alike), and a node count that is the count of its nodes
  // (the subtrees are updated on several threads, each counting its own nodes).
  EXPECT_EQ(ours.tree().size(), stock.size());
  EXPECT_EQ(ours.tree().calcNumNodes(), ours.tree().size());
}

// Issue 35, item 2: `insert_points([0, 0, 0.5], [[0, 1, 0]])` corrupted the heap (double free when
// the inserter went): a ray whose end lies on a voxel face walks one voxel past its end key, out
// of the box of bricks the inserter had indexed. Small random clouds from any origin, with
// coordinates on the voxel grid (faces) and off it, must give stock OctoMap's map exactly.
TEST(FrameInserter, SmallCloudsFromAnyOriginMatchStockOctoMap) {
  Rng rng(35);
  const auto coordinate = [&](double lo, double hi) {
    // Half on the 5 cm grid (voxel faces and centres at 1 cm), half anywhere.
    const double x = rng.uniform(lo, hi);
    return rng.uniform() < 0.5 ? std::round(x * 20.0) / 20.0 : x;
  };
  for (int trial = 0; trial < 300; ++trial) {
    RoiMap ours;
    octomap::OcTree stock = stockTree();
    LabelledScan scan;
    scan.origin = Vec3(coordinate(-2, 2), coordinate(-2, 2), coordinate(-1, 2));
    const int n = 1 + static_cast<int>(rng.uniformIndex(10));
    octomap::Pointcloud cloud;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3f p(static_cast<float>(coordinate(-3, 3)), static_cast<float>(coordinate(-3, 3)),
                              static_cast<float>(coordinate(-1, 3)));
      scan.points.push_back(p);
      cloud.push_back(p.x(), p.y(), p.z());
    }
    ours.insert(scan);
    stock.insertPointCloud(cloud, octomap::point3d(static_cast<float>(scan.origin.x()), static_cast<float>(scan.origin.y()),
                                                   static_cast<float>(scan.origin.z())));
    ASSERT_EQ(compareVoxels(ours, stock).differing, 0U) << "trial " << trial;
  }
  // The cases.
  for (const Eigen::Vector3f& end : {Eigen::Vector3f(0, 1, 0), Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(0.5f, 1, 0)}) {
    RoiMap ours;
    octomap::OcTree stock = stockTree();
    LabelledScan scan;
    scan.origin = Vec3(0, 0, 0.5);
    scan.points = {end};
    ours.insert(scan);
    octomap::Pointcloud cloud;
    cloud.push_back(end.x(), end.y(), end.z());
    stock.insertPointCloud(cloud, octomap::point3d(0, 0, 0.5f));
    EXPECT_EQ(compareVoxels(ours, stock).differing, 0U) << end.transpose();
  }
}

TEST(FrameInserter, DeterministicWithAnyThreadCount) {
  const auto scans = randomScans(3, 9);
  const auto bytes = [&](int threads) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    RoiMap map;
    for (const auto& s : scans) {
      map.insert(s);
    }
    const auto path = std::filesystem::temp_directory_path() / ("fruitcover_det_" + std::to_string(threads) + ".ot");
    map.save(path);
    std::ifstream in(path, std::ios::binary);
    std::string data((std::istreambuf_iterator<char>(in)), {});
    std::filesystem::remove(path);
    return data;
  };
  EXPECT_EQ(bytes(1), bytes(2));
}

TEST(FrameInserter, NonFiniteAndOutOfTreePointsAreSkipped) {
  RoiMap map;
  LabelledScan cloud;
  cloud.origin = Vec3(0, 0, 0.5);
  cloud.points = {Eigen::Vector3f(std::nanf(""), 0, 0), Eigen::Vector3f(1e6f, 0, 0), Eigen::Vector3f(0.3f, 0, 0.5f)};
  const InsertStats stats = map.insert(cloud);
  EXPECT_EQ(stats.skipped_points, 2U);
  EXPECT_EQ(stats.occupied_updates, 1U);
  LabelledScan empty;
  EXPECT_EQ(map.insert(empty).points, 0U);
  LabelledScan bad_origin = cloud;
  bad_origin.origin = Vec3(std::nan(""), 0, 0);
  EXPECT_EQ(map.insert(bad_origin).skipped_points, 3U);
}

}  // namespace
}  // namespace fruitcover::map
