#include "fruitcover/core/error.hpp"
#include "fruitcover/core/rng.hpp"
#include "fruitcover/perception/roi_detector.hpp"
#include "fruitcover/planning/information_gain.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/scene/scenarios.hpp"
#include "fruitcover/renderer/renderer.hpp"
#include "test_scenes.hpp"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

namespace fruitcover::planning {
namespace {

const sensor::CameraIntrinsics kCamera = sensor::CameraIntrinsics::paperCamera();

// Sets every voxel whose key lies between the keys of `lo` and `hi` (by key, so no float stepping
// leaves holes).
void setBox(map::RoiMap& m, const Vec3& lo, const Vec3& hi, map::VoxelState state, bool roi = false) {
  map::Key a;
  map::Key b;
  ASSERT_TRUE(m.keyOf(lo, a));
  ASSERT_TRUE(m.keyOf(hi, b));
  for (unsigned z = a[2]; z <= b[2]; ++z) {
    for (unsigned y = a[1]; y <= b[1]; ++y) {
      for (unsigned x = a[0]; x <= b[0]; ++x) {
        m.setVoxel(map::Key(static_cast<octomap::key_type>(x), static_cast<octomap::key_type>(y),
                            static_cast<octomap::key_type>(z)),
                   state, roi);
      }
    }
  }
}

// Every voxel unknown and no ROI: each ray's W_r/N_r is exactly 0.5, so IG is exactly 0.5.
TEST(InformationGain, AllUnknownGivesOneHalfExactly) {
  const map::RoiMap m;
  const GainEvaluator gains(m, kCamera, GainParams{});
  const Pose camera = lookAtPose(Vec3(0.105, 0.205, 0.5), Vec3(1.0, 0.205, 0.5));
  EXPECT_EQ(gains.gain(camera, Vec3(1.0, 0.205, 0.5)), 0.5);
  GainParams single;
  single.model = GainModel::SingleRay;
  EXPECT_EQ(GainEvaluator(m, kCamera, single).gain(camera, Vec3(1.0, 0.205, 0.5)), 0.5);
}

// A wall 20 cm in front of one camera hides the unknown space behind it; the other camera sees
// the same kind of unknown space freely.
TEST(InformationGain, BlockedViewGainsLessThanFreeView) {
  map::RoiMap m;
  setBox(m, Vec3(0.2, -0.25, 0.3), Vec3(0.2, 0.25, 0.7), map::VoxelState::Occupied);  // covers the 80° × 64° view
  const GainEvaluator gains(m, kCamera, GainParams{});
  const Pose blocked = lookAtPose(Vec3(0.0, 0.0, 0.5), Vec3(1.0, 0.0, 0.5));
  const Pose free = lookAtPose(Vec3(0.0, 4.0, 0.5), Vec3(1.0, 4.0, 0.5));
  const double g_blocked = gains.gain(blocked, Vec3(1.0, 0.0, 0.5));
  const double g_free = gains.gain(free, Vec3(1.0, 4.0, 0.5));
  EXPECT_EQ(g_free, 0.5);
  // Only the ~20 voxels before the wall of the ~300 on each ray count: well under a tenth.
  EXPECT_LT(g_blocked, 0.05);
  EXPECT_GT(g_blocked, 0.0);
}

// Along one ray past an ROI voxel, every unknown voxel weighs 0.5 + 0.5·(d_max − d)/d_max with d
// the distance between 5 cm cell centres, known voxels 0: recomputed here from the formula.
TEST(InformationGain, WeightsRiseNearRoisAsTheFormulaSays) {
  map::RoiMap m;
  const Vec3 roi(0.52, 0.03, 0.52);
  map::Key roi_key;
  ASSERT_TRUE(m.keyOf(roi, roi_key));
  m.setVoxel(roi_key, map::VoxelState::Occupied, true);
  setBox(m, Vec3(0.0, 0.0, 0.5), Vec3(0.1, 0.0, 0.5), map::VoxelState::Free);  // known: weight 0
  const Vec3 origin(0.005, 0.005, 0.505);
  const Vec3 end(1.2, 0.005, 0.505);
  GainParams single;
  single.model = GainModel::SingleRay;
  const GainEvaluator gains(m, kCamera, single);
  octomap::KeyRay ray;
  ASSERT_TRUE(m.tree().computeRayKeys(octomap::point3d(0.005f, 0.005f, 0.505f), octomap::point3d(1.2f, 0.005f, 0.505f), ray));
  const double g = m.params().proximity_resolution;
  const double d_max = m.params().proximity_max_distance;
  const Eigen::Vector3d roi_cell = (m.centerOf(roi_key) / g).array().floor();
  double expected = 0.0;
  bool raised = false;
  for (const octomap::OcTreeKey& key : ray) {
    const map::VoxelState state = m.state(key);
    if (state == map::VoxelState::Occupied) {
      break;
    }
    if (state == map::VoxelState::Unknown) {
      const Eigen::Vector3d cell = (m.centerOf(key) / g).array().floor();
      const double d = g * (cell - roi_cell).norm();
      const double w = d < d_max ? 0.5 + 0.5 * (d_max - d) / d_max : 0.5;
      raised = raised || w > 0.5;
      expected += w;
    }
  }
  ASSERT_TRUE(raised);
  expected /= static_cast<double>(ray.size());
  // The map stores cell distances as float: 1e-7 covers its rounding (≈ 6e-8 relative).
  EXPECT_NEAR(gains.rayGain(origin, end), expected, 1e-7);
  EXPECT_NEAR(gains.gain(lookAtPose(origin, end), end), expected, 1e-7);
}

const map::RoiMap& renderedMap() {
  static const fruits::FruitMap instance = testing::renderedPaper1Map(3);
  return instance.roi();
}

std::vector<Pose> randomViews(int n, std::vector<Vec3>* targets) {
  Rng rng(4);
  std::vector<Pose> poses;
  for (int i = 0; i < n; ++i) {
    const Vec3 target = rng.uniform3(Vec3(-0.4, 0.4, 0.2), Vec3(0.4, 0.7, 0.7));
    const Vec3 eye = target + rng.uniform3(Vec3(-0.4, -0.5, -0.2), Vec3(0.4, -0.3, 0.3));
    poses.push_back(lookAtPose(eye, target));
    targets->push_back(target);
  }
  return poses;
}

// The fast walk (flat KnownSpace, dense proximity) and the reference way (computeRayKeys +
// search + hash) compute the same number on a real map.
TEST(InformationGain, SameAsTheReferenceWay) {
  const map::RoiMap& m = renderedMap();
  ASSERT_GT(m.roiVoxels().size(), 100U);
  std::vector<Vec3> targets;
  const std::vector<Pose> poses = randomViews(40, &targets);
  for (const GainModel model : {GainModel::RayBundle, GainModel::SingleRay}) {
    GainParams params;
    params.model = model;
    const GainEvaluator gains(m, kCamera, params);
    for (std::size_t i = 0; i < poses.size(); ++i) {
      const double fast = gains.gain(poses[i], targets[i]);
      const double reference = referenceGain(m, poses[i].translation(), gains.rayEnds(poses[i], targets[i]));
      EXPECT_EQ(fast, reference) << toString(model) << " view " << i;  // bit for bit: the same sums in the same order
    }
  }
}

TEST(InformationGain, SameResultWithOneAndTwoThreads) {
  const map::RoiMap& m = renderedMap();
  std::vector<Vec3> targets;
  const std::vector<Pose> poses = randomViews(64, &targets);
  const GainEvaluator gains(m, kCamera, GainParams{});
  std::vector<double> one;
  std::vector<double> two;
  tbb::task_arena(1).execute([&] { one = gains.gains(poses, targets); });
  tbb::task_arena(2).execute([&] { two = gains.gains(poses, targets); });
  EXPECT_EQ(one, two);
  EXPECT_GT(*std::max_element(one.begin(), one.end()), *std::min_element(one.begin(), one.end()));
}

// Repeated additions in one go are the additions one at a time, bit for bit, also across many
// binades and from sums with low bits set (where crossing a power of two rounds).
TEST(InformationGain, AddRepeatedIsTheSumOneAtATime) {
  Rng rng(9);
  for (int i = 0; i < 3000; ++i) {
    const double start = i % 3 == 0 ? 0.0 : rng.uniform(0.0, 1.0) * std::ldexp(1.0, static_cast<int>(rng.uniform(-3.0, 12.0)));
    const long long count = static_cast<long long>(rng.uniform(0.0, 1.0) * (i % 2 == 0 ? 40.0 : 5000.0));
    for (const double value : {0.5, 0.7318}) {
      double expected = start;
      for (long long k = 0; k < count; ++k) {
        expected += value;
      }
      ASSERT_EQ(addRepeated(start, value, count), expected) << "start " << start << " count " << count << " value " << value;
    }
  }
}

TEST(InformationGain, ModelNamesAreChecked) {
  EXPECT_EQ(parseGainModel("single-ray", "--ig"), GainModel::SingleRay);
  EXPECT_EQ(parseGainModel("bundle", "--ig"), GainModel::RayBundle);
  EXPECT_THROW(parseGainModel("cone", "--ig"), InputError);
}

}  // namespace
}  // namespace fruitcover::planning
