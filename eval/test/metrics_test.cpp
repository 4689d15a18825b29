#include "fruitcover/eval/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>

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

void markRoi(fruits::FruitMap& m, const Vec3& p) {
  map::Key k;
  ASSERT_TRUE(m.roi().keyOf(p, k));
  m.setVoxel(k, map::VoxelState::Occupied, true);
}

// An ROI blob of n × n × n voxels starting at the voxel of c (by key: no float stepping).
void roiBlob(fruits::FruitMap& m, const Vec3& c, int n) {
  map::Key k;
  ASSERT_TRUE(m.roi().keyOf(c, k));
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

// ROI voxels of a spherical shell: centres between r − res/2 and r + res/2 from c.
void roiShell(fruits::FruitMap& m, const Vec3& c, double r) {
  const double res = m.roi().resolution();
  for (double x = c.x() - r - res; x <= c.x() + r + res; x += res) {
    for (double y = c.y() - r - res; y <= c.y() + r + res; y += res) {
      for (double z = c.z() - r - res; z <= c.z() + r + res; z += res) {
        map::Key k;
        ASSERT_TRUE(m.roi().keyOf(Vec3(x, y, z), k));
        const double d = (m.roi().centerOf(k) - c).norm();
        if (std::abs(d - r) <= res / 2) m.setVoxel(k, map::VoxelState::Occupied, true);
      }
    }
  }
}

TEST(Metrics, EnclosedVolumeOfAClosedMeshIsExact) {
  // The unit cube as 12 outward triangles, shifted off the origin.
  std::vector<std::array<Vec3, 3>> cube;
  const auto quad = [&](Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
    const Vec3 o(2, 3, 4);
    cube.push_back({o + a, o + b, o + c});
    cube.push_back({o + a, o + c, o + d});
  };
  quad({0, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0});
  quad({0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1});
  quad({0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1});
  quad({0, 1, 0}, {0, 1, 1}, {1, 1, 1}, {1, 1, 0});
  quad({0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {0, 1, 0});
  quad({1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1});
  EXPECT_NEAR(enclosedVolume(cube), 1.0, 1e-14);
  // A tessellated sphere holds a little less than the sphere it approximates.
  const scene::Fruit f = sphereFruit(1, Vec3(0.1, 0.2, 0.5), 0.03);
  const double sphere = 4.0 / 3.0 * M_PI * std::pow(0.03, 3);
  EXPECT_LT(enclosedVolume(f.triangles), sphere);
  EXPECT_GT(enclosedVolume(f.triangles), 0.95 * sphere);
}

TEST(Metrics, InstancesAreMatchedOneToOneAndTheRestAreFalsePositives) {
  const Vec3 c(0.205, 0.305, 0.505);
  const scene::GroundTruth truth = truthOf({sphereFruit(1, c, 0.03), sphereFruit(2, Vec3(1.0, 0.3, 0.5), 0.03)});
  fruits::FruitMap m;
  roiShell(m, c, 0.03);                   // fruit 1, seen all round
  roiBlob(m, Vec3(0.6, 0.3, 0.5), 3);     // 27 voxels on no fruit
  const Metrics metrics = Evaluator(truth, m.roi().resolution()).evaluate(m);
  EXPECT_EQ(metrics.instances, 2);
  EXPECT_EQ(metrics.detected_fruits, 1);
  EXPECT_EQ(metrics.false_positive_instances, 1);
  ASSERT_EQ(metrics.fruits.size(), 2U);
  EXPECT_NE(metrics.fruits[0].instance, 0);
  EXPECT_EQ(metrics.fruits[1].instance, 0);
  // Voxel centres of the shell straddle the surface, so the fit lands on it: within 2 mm, and the
  // volume within 20 % (hand-set voxels carry no observed points, only 1 cm centres; measured 15.8 %).
  EXPECT_LT(metrics.fruits[0].instance_center_error, 0.002);
  EXPECT_LT(metrics.fruits[0].instance_volume_error, 0.2);
  EXPECT_DOUBLE_EQ(metrics.mean_instance_center_error, metrics.fruits[0].instance_center_error);
  EXPECT_GT(metrics.fruits[0].true_volume, 0.0);
  int matched = 0;
  for (const InstanceScore& s : metrics.instance_scores) matched += s.fruit_id == 1 ? 1 : 0;
  EXPECT_EQ(matched, 1);
}

TEST(Metrics, PerfectMapScoresOneAndFindsEveryFruit) {
  const scene::GroundTruth truth =
      truthOf({sphereFruit(1, Vec3(0.1, 0.5, 0.4), 0.035), sphereFruit(2, Vec3(0.3, 0.5, 0.5), 0.03),
               sphereFruit(3, Vec3(-0.2, 0.6, 0.3), 0.04)});
  fruits::FruitMap m;
  for (const scene::Fruit& f : truth.fruits) {
    for (const scene::VoxelIndex& v : f.surfaceVoxels(m.roi().resolution())) {
      markRoi(m, (v.cast<double>() + Vec3::Constant(0.5)) * m.roi().resolution());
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
  fruits::FruitMap m;
  roiBlob(m, Vec3(0.35, 0.5, 0.4), 3);  // 27 voxels, 25 cm from the fruit's centre
  const Metrics r = evaluate(m, truth);
  EXPECT_EQ(r.clusters, 1);
  EXPECT_EQ(r.detected_rois, 0);
  EXPECT_EQ(r.covered_roi_volume, 0.0);
  EXPECT_FALSE(r.fruits.front().detected);
}

TEST(Metrics, TwoClustersOnOneFruitCountOnce) {
  const scene::GroundTruth truth = truthOf({sphereFruit(1, Vec3(0.1, 0.5, 0.4), 0.035)});
  fruits::FruitMap m;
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
  fruits::FruitMap m;
  roiBlob(m, Vec3(0.1, 0.5, 0.4), 2);  // 8 voxels < 10
  EXPECT_EQ(evaluate(m, truth).detected_rois, 0);
}

TEST(Metrics, GreedyMatchingTakesTheClosestPairFirst) {
  const std::vector<Vec3> fruits = {Vec3(0.0, 0.0, 0.0), Vec3(0.1, 0.0, 0.0)};
  const std::vector<Vec3> clusters = {fruits[0] + Vec3(0.06, 0, 0),   // 6 cm from fruit 1, 4 cm from fruit 2
                                      fruits[1] + Vec3(0.01, 0, 0)};  // 1 cm from fruit 2
  const std::vector<int> match = matchCentres(fruits, clusters, 0.2);
  EXPECT_EQ(match[1], 1);  // the closest pair first
  EXPECT_EQ(match[0], 0);  // then fruit 1 takes what is left
  EXPECT_EQ(matchCentres(fruits, clusters, 0.005)[0], -1);
  EXPECT_EQ(matchCentres(fruits, clusters, 0.06)[0], 0) << "a pair exactly at the limit is not farther than it";
}

// The surface of the axis-aligned box [lo, hi] as 12 triangles, a fruit of plant origin `origin`.
scene::Fruit boxFruit(int id, const Vec3& lo, const Vec3& hi, const Vec3& origin = Vec3::Zero()) {
  scene::Fruit f;
  f.id = id;
  f.plant = "plant";
  f.plant_origin = origin;
  const auto corner = [&](int i) { return Vec3(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z()); };
  // Two triangles per face; faces by the axis they are normal to and the side.
  const int faces[6][4] = {{0, 2, 6, 4}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 5, 7, 6}};
  for (const auto& q : faces) {
    f.triangles.push_back({corner(q[0]), corner(q[1]), corner(q[2])});
    f.triangles.push_back({corner(q[0]), corner(q[2]), corner(q[3])});
  }
  f.box.extend(lo);
  f.box.extend(hi);
  f.center = f.box.center();
  return f;
}

void roiVoxel(fruits::FruitMap& m, int x, int y, int z) {
  const double r = m.roi().resolution();
  markRoi(m, Vec3((x + 0.5) * r, (y + 0.5) * r, (z + 0.5) * r));
}

// The authors' evaluator (REFERENCE §7) on a map built by hand, every number counted by hand.
// Resolution 1 cm; the fruit is the surface of a 4 cm cube whose faces pass through the centres
// of voxels 0 and 4: its voxels are the shell of the 5×5×5 block, its truth cells the block.
TEST(PaperEvaluator, CountsCellsVoxelsAndMatchesByHand) {
  const scene::GroundTruth truth = truthOf({boxFruit(1, Vec3::Constant(0.005), Vec3::Constant(0.045))});
  fruits::FruitMap m;
  ASSERT_DOUBLE_EQ(m.roi().resolution(), 0.01);
  const Evaluator evaluator(truth, m.roi().resolution());
  const PaperBox& fruit = evaluator.fruitBoxes().front();
  EXPECT_EQ(fruit.lo, Eigen::Vector3i(0, 0, 0));
  EXPECT_EQ(fruit.hi, Eigen::Vector3i(4, 4, 4));
  EXPECT_NEAR(fruit.size.x(), 0.04, 1e-12) << "max − min of the voxel centres, one voxel less than the block";

  // Cluster A: the 3×3×3 block of voxels 1..3, inside the truth; 27 cells.
  for (int x = 1; x <= 3; ++x)
    for (int y = 1; y <= 3; ++y)
      for (int z = 1; z <= 3; ++z) roiVoxel(m, x, y, z);
  // Cluster B: 2×2×3 voxels at x 10..11, 10 cm away: matched to nothing (the fruit took A); 12 cells.
  for (int x = 10; x <= 11; ++x)
    for (int y = 0; y <= 1; ++y)
      for (int z = 0; z <= 2; ++z) roiVoxel(m, x, y, z);
  // A lone ROI voxel outside: no cluster (under 10 voxels), but an ROI voxel outside the truth.
  roiVoxel(m, 30, 30, 30);

  const Metrics r = evaluator.evaluate(m);
  EXPECT_EQ(r.clusters, 2);
  EXPECT_EQ(r.detected_rois, 1);
  EXPECT_EQ(r.false_positive_clusters, 1);
  EXPECT_DOUBLE_EQ(r.covered_roi_volume, 27.0 / 125.0);
  EXPECT_DOUBLE_EQ(r.false_roi_volume, 12.0 / 39.0);
  EXPECT_EQ(r.roi_voxels_inside, 27);
  EXPECT_EQ(r.roi_voxels_outside, 13);
  // Volume accuracy of A: sizes 2 cm vs 4 cm: 1 − |8 − 64| / 64 = 0.125, above 0 and not above 0.5.
  EXPECT_NEAR(r.fruits.front().volume_accuracy, 0.125, 1e-9);
  EXPECT_NEAR(r.mean_volume_accuracy, 0.125, 1e-9);
  EXPECT_EQ(r.detected_rois_ma0, 1);
  EXPECT_EQ(r.detected_rois_ma50, 0);
  EXPECT_NEAR(r.mean_match_distance, 0.0, 1e-12) << "A's mean is the truth box's middle";
  EXPECT_EQ(r.fruits.front().cluster, 0);
}

TEST(PaperEvaluator, ClusterCellsAreCentredOnTheMeanNotTheBoxMiddle) {
  fruits::FruitMap m;
  // An L: a row of 3 voxels along x at y = z = 0, and a 3×3 wall at x = 0 over y 1..3, z 0..2.
  for (int x = 0; x <= 2; ++x) roiVoxel(m, x, 0, 0);
  for (int y = 1; y <= 3; ++y)
    for (int z = 0; z <= 2; ++z) roiVoxel(m, 0, y, z);
  const std::vector<map::RoiCluster> clusters = m.roi().clusters(10);
  ASSERT_EQ(clusters.size(), 1U);
  const PaperBox box = clusterBox(m.roi(), clusters.front());
  // Means: x (10 × 0.5 + 1.5 + 2.5) / 12 = 0.75 cm, y 2.0 cm, z 1.25 cm; sizes 2, 3, 2 cm.
  EXPECT_NEAR(box.center.x(), 0.0075, 1e-12);
  EXPECT_NEAR(box.center.y(), 0.02, 1e-12);
  EXPECT_NEAR(box.center.z(), 0.0125, 1e-12);
  EXPECT_EQ(box.lo, Eigen::Vector3i(-1, 0, 0)) << "x from key(-0.25 cm): one cell before the voxels";
  EXPECT_EQ(box.hi, Eigen::Vector3i(1, 3, 2));
}

TEST(PaperEvaluator, FruitsShiftByTheirPlantPositionInWholeVoxels) {
  // The plant stands at x = 1.007 m; its fruit's faces pass through x = 1.012 and 1.052 m. In the
  // world frame those are voxels 101..105; the authors voxelise in the plant frame (0.005 ..
  // 0.045: voxels 0..4) and add floor(100.7) = 100 voxels: 100..104.
  const Vec3 origin(1.007, 0.0, 0.0);
  const scene::Fruit fruit = boxFruit(1, origin + Vec3::Constant(0.005), origin + Vec3::Constant(0.045), origin);
  const PaperBox box = fruitBox(fruit, 0.01);
  EXPECT_EQ(box.lo, Eigen::Vector3i(100, 0, 0));
  EXPECT_EQ(box.hi, Eigen::Vector3i(104, 4, 4));
  EXPECT_EQ(fruit.surfaceVoxels(0.01).front().x(), 101) << "the world-frame voxelisation differs";
}

}  // namespace
}  // namespace fruitcover::eval
