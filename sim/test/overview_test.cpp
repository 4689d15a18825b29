#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/scene/scenarios.hpp"
#include "fruitcover/sim/overview.hpp"

#include <gtest/gtest.h>

namespace fruitcover::sim {
namespace {

int countColour(const cv::Mat& image, const cv::Vec3b& bgr) {
  int n = 0;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) n += image.at<cv::Vec3b>(y, x) == bgr ? 1 : 0;
  }
  return n;
}

const cv::Vec3b kDetectedBox(60, 180, 60);
const cv::Vec3b kMissedBox(0, 220, 255);
const cv::Vec3b kRoiView(0, 140, 255);

TrialResult twoViews() {
  TrialResult result;
  for (const auto& [kind, eye] : {std::pair{"start", Vec3(0.0, -0.2, 0.7)}, std::pair{"roi", Vec3(0.1, 0.1, 0.6)}}) {
    TrialRow row;
    row.kind = kind;
    row.camera = lookAtPose(eye, Vec3(0.0, 0.56, 0.4));
    result.rows.push_back(row);
  }
  return result;
}

// The boxes of the true fruits change colour when a cluster of the map matches them, and the
// viewpoints are drawn in their kind's colour.
TEST(Overview, MarksDetectedAndMissedFruitsAndTheViewpoints) {
  const scene::Scene scene = scene::builtInScenario("paper-1");
  const scene::GroundTruth truth = scene::extractGroundTruth(scene);
  ASSERT_FALSE(truth.fruits.empty());
  const TrialResult result = twoViews();
  fruits::FruitMap empty;
  const cv::Mat before = drawOverview(scene, truth, result, empty);
  EXPECT_EQ(before.cols, 1600);
  EXPECT_EQ(before.rows, 700);
  // The legend shows one sample box of each colour; the fruits' boxes add to it.
  const int legend_detected = countColour(before, kDetectedBox);
  EXPECT_GT(countColour(before, kMissedBox), legend_detected + 200);
  EXPECT_GT(countColour(before, kRoiView), 20);

  // The first fruit's surface as ROI voxels: one cluster, matched to it.
  fruits::FruitMap seen;
  for (const scene::VoxelIndex& v : truth.fruits.front().surfaceVoxels(seen.roi().resolution())) {
    map::Key key;
    ASSERT_TRUE(seen.roi().keyOf((v.cast<double>() + Vec3::Constant(0.5)) * seen.roi().resolution(), key));
    seen.setVoxel(key, map::VoxelState::Occupied, true);
  }
  const cv::Mat after = drawOverview(scene, truth, result, seen);
  EXPECT_GT(countColour(after, kDetectedBox), legend_detected + 20);
  EXPECT_LT(countColour(after, kMissedBox), countColour(before, kMissedBox));
}

}  // namespace
}  // namespace fruitcover::sim
