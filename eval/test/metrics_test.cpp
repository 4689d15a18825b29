#include "fruitcover/eval/metrics.hpp"

#include <gtest/gtest.h>

namespace fruitcover::eval {
namespace {

// A spherical fruit of radius `r` at `c`, as the ground truth would hold it.
scene::Fruit sphereFruit(int id, const Vec3& c, double r) {
  scene::Shape shape;
  shape.kind = scene::ShapeKind::Sphere;
  shape.radius = r;
  const auto mesh = scene::tessellate(shape, scene::Material{"fruit", "", Eigen::Vector3f(1, 0, 0), nullptr});
  scene::Fruit f;
  f.id = id;
  f.plant = "plant";
  for (const auto& t : mesh->triangles) {
    std::array<Vec3, 3> tri;
    for (int k = 0; k < 3; ++k) {
      tri[static_cast<std::size_t>(k)] = c + mesh->positions[t[static_cast<std::size_t>(k)]].cast<double>();
      f.box.extend(tri[static_cast<std::size_t>(k)]);
    }
    f.triangles.push_back(tri);
  }
  f.center = f.box.center();
  return f;
}

scene::GroundTruth truthOf(std::vector<scene::Fruit> fruits) {
  scene::GroundTruth t;
  t.fruits = std::move(fruits);
  return t;
}

void markRoi(map::RoiMap& m, const Vec3& p) {
  map::Key k;
  ASSERT_TRUE(m.keyOf(p, k));
  m.setVoxel(k, map::VoxelState::Occupied, true);
}

// An ROI blob of n × n × n voxels starting at the voxel of c (by key: no float stepping).
void roiBlob(map::RoiMap& m, const Vec3& c, int n) {
  map::Key k;
  ASSERT_TRUE(m.keyOf(c, k));
  for (int z = 0; z < n; ++z) {
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) {
        m.setVoxel(map::Key(static_cast<octomap::key_type>(k[0] + x), static_cast<octomap::key_type>(k[1] + y),
                            static_cast<octomap::key_type>(k[2] + z)),
                   map::VoxelState::Occupied, true);
      }
    }
  }
}

TEST(Metrics, PerfectMapScoresOneAndFindsEveryFruit) {
  const scene::GroundTruth truth =
      truthOf({sphereFruit(1, Vec3(0.1, 0.5, 0.4), 0.035), sphereFruit(2, Vec3(0.3, 0.5, 0.5), 0.03),
               sphereFruit(3, Vec3(-0.2, 0.6, 0.3), 0.04)});
  map::RoiMap m;
  for (const scene::Fruit& f : truth.fruits) {
    for (const scene::VoxelIndex& v : f.surfaceVoxels(m.resolution())) {
      markRoi(m, (v.cast<double>() + Vec3::Constant(0.5)) * m.resolution());
    }
  }
  const Metrics r = evaluate(m, truth);
  EXPECT_EQ(r.detected_rois, 3);
  EXPECT_EQ(r.gt_fruits, 3);
  EXPECT_EQ(r.clusters, 3);
  EXPECT_DOUBLE_EQ(r.covered_roi_volume, 1.0);
  EXPECT_DOUBLE_EQ(r.mean_surface_coverage, 1.0);
  EXPECT_LT(r.mean_center_error, 0.005);  // voxel cubes vs the exact surface: under half a voxel
  for (const FruitScore& s : r.fruits) {
    EXPECT_TRUE(s.detected);
    // The voxelised surface is at most one voxel larger on each side.
    EXPECT_GT(s.box_volume_accuracy, 0.4);
  }
}

TEST(Metrics, ClusterTwentyFiveCentimetresAwayIsNotMatched) {
  const scene::GroundTruth truth = truthOf({sphereFruit(1, Vec3(0.1, 0.5, 0.4), 0.035)});
  map::RoiMap m;
  roiBlob(m, Vec3(0.35, 0.5, 0.4), 3);  // 27 voxels, 25 cm from the fruit's centre
  const Metrics r = evaluate(m, truth);
  EXPECT_EQ(r.clusters, 1);
  EXPECT_EQ(r.detected_rois, 0);
  EXPECT_EQ(r.covered_roi_volume, 0.0);
  EXPECT_FALSE(r.fruits.front().detected);
}

TEST(Metrics, TwoClustersOnOneFruitCountOnce) {
  const scene::GroundTruth truth = truthOf({sphereFruit(1, Vec3(0.1, 0.5, 0.4), 0.035)});
  map::RoiMap m;
  roiBlob(m, Vec3(0.08, 0.5, 0.4), 3);
  roiBlob(m, Vec3(0.14, 0.5, 0.4), 3);  // 6 cm apart: two clusters
  const Metrics r = evaluate(m, truth);
  EXPECT_EQ(r.clusters, 2);
  EXPECT_EQ(r.detected_rois, 1);
  EXPECT_GT(r.covered_roi_volume, 0.0);
  EXPECT_LT(r.covered_roi_volume, 1.0);
}

TEST(Metrics, SmallClustersAreNotDetections) {
  const scene::GroundTruth truth = truthOf({sphereFruit(1, Vec3(0.1, 0.5, 0.4), 0.035)});
  map::RoiMap m;
  roiBlob(m, Vec3(0.1, 0.5, 0.4), 2);  // 8 voxels < 10
  EXPECT_EQ(evaluate(m, truth).detected_rois, 0);
}

TEST(Metrics, GreedyMatchingTakesTheClosestPairFirst) {
  std::vector<scene::Fruit> fruits = {sphereFruit(1, Vec3(0.0, 0.0, 0.0), 0.03), sphereFruit(2, Vec3(0.1, 0.0, 0.0), 0.03)};
  std::vector<map::RoiCluster> clusters(2);
  clusters[0].center = fruits[0].center + Vec3(0.06, 0, 0);  // 6 cm from fruit 1, 4 cm from fruit 2
  clusters[1].center = fruits[1].center + Vec3(0.01, 0, 0);  // 1 cm from fruit 2
  const std::vector<int> match = matchClusters(clusters, fruits, 0.2);
  EXPECT_EQ(match[1], 1);  // the closest pair first
  EXPECT_EQ(match[0], 0);  // then fruit 1 takes what is left
  EXPECT_EQ(matchClusters(clusters, fruits, 0.005)[0], -1);
}

}  // namespace
}  // namespace fruitcover::eval
