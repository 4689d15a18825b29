#include "fruitcover/core/error.hpp"
#include "fruitcover/perception/roi_detector.hpp"

#include <opencv2/imgproc.hpp>

#include <gtest/gtest.h>

namespace fruitcover::perception {
namespace {

// BGR colours of the shared textures' means (REFERENCE §1).
const cv::Scalar kFruit1(23, 88, 227);
const cv::Scalar kFruit2(9, 41, 204);
const cv::Scalar kLeaf(20, 82, 60);
const cv::Scalar kStem(40, 118, 101);
const cv::Scalar kYellowFruit(35, 154, 162);

TEST(RoiDetector, AcceptsRedFruitRejectsLeafStemAndYellow) {
  cv::Mat image(100, 500, CV_8UC3, cv::Scalar(128, 128, 128));
  const cv::Scalar colours[] = {kFruit1, kFruit2, kLeaf, kStem, kYellowFruit};
  for (int i = 0; i < 5; ++i) {
    image(cv::Rect(100 * i, 0, 100, 100)).setTo(colours[i]);
  }
  const RoiDetector detector;
  const cv::Mat mask = detector.mask(image);
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(0, 0, 100, 100))), 10000);
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(100, 0, 100, 100))), 10000);
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(200, 0, 300, 100))), 0);
  const RoiDetector m2s(RoiDetectorParams::moveToSee());
  EXPECT_EQ(cv::countNonZero(m2s.mask(image)(cv::Rect(200, 0, 300, 100))), 0);
  EXPECT_GT(cv::countNonZero(m2s.mask(image)(cv::Rect(100, 0, 100, 100))), 9000);
}

TEST(RoiDetector, HueWrapsAroundRed) {
  // Magenta-red (hue ≈ 340°) lies inside −28°…+49° through the wrap.
  cv::Mat image(10, 10, CV_8UC3, cv::Scalar(90, 20, 230));
  EXPECT_EQ(cv::countNonZero(RoiDetector().mask(image)), 100);
  RoiDetectorParams narrow;
  narrow.hue_min_deg = 0;
  narrow.hue_max_deg = 30;
  EXPECT_EQ(cv::countNonZero(RoiDetector(narrow).mask(image)), 0);
}

TEST(RoiDetector, BlobsSortedWithAreaAndCentre) {
  cv::Mat image(200, 300, CV_8UC3, cv::Scalar(20, 82, 60));
  cv::rectangle(image, cv::Rect(10, 20, 40, 30), kFruit1, cv::FILLED);   // 40 × 30
  cv::rectangle(image, cv::Rect(100, 100, 80, 60), kFruit2, cv::FILLED);  // 80 × 60
  image.at<cv::Vec3b>(5, 250) = cv::Vec3b(23, 88, 227);                    // a speck
  RoiDetectorParams params;
  params.opening_kernel = 3;
  const RoiDetection d = RoiDetector(params).detect(image);
  ASSERT_EQ(d.blobs.size(), 2U) << "opening removes the one-pixel speck";
  // contourArea measures the polygon through the boundary pixel centres, (w − 1)(h − 1), less the
  // four corner pixels the elliptic opening kernel trims (half a px² each).
  EXPECT_DOUBLE_EQ(d.blobs[0].area, 79.0 * 59.0 - 2.0);
  EXPECT_NEAR(d.blobs[0].center.x(), 139.5, 1e-9);
  EXPECT_NEAR(d.blobs[0].center.y(), 129.5, 1e-9);
  EXPECT_DOUBLE_EQ(d.blobs[1].area, 39.0 * 29.0 - 2.0);
  EXPECT_EQ(d.blobs[1].box, cv::Rect(10, 20, 40, 30));
}

// Detection reads its image and leaves it as it was: the 3D Move to See detector blurs, and once
// blurred into the caller's pixels, so that a frame detected twice (the array's centre image is
// the RGB-D frame's) was blurred twice.
TEST(RoiDetector, BlurLeavesTheInputImageAlone) {
  cv::Mat image(60, 80, CV_8UC3, cv::Scalar(20, 82, 60));
  cv::rectangle(image, cv::Rect(20, 20, 30, 20), kFruit1, cv::FILLED);
  const cv::Mat original = image.clone();
  const RoiDetector m2s(RoiDetectorParams::moveToSee());
  ASSERT_GT(RoiDetectorParams::moveToSee().blur_kernel, 0);
  const RoiDetection first = m2s.detect(image);
  EXPECT_EQ(cv::norm(image, original, cv::NORM_INF), 0.0);
  const RoiDetection second = m2s.detect(image);
  ASSERT_EQ(first.blobs.size(), 1U);
  ASSERT_EQ(second.blobs.size(), 1U);
  EXPECT_EQ(first.blobs[0].area, second.blobs[0].area);
}

TEST(RoiDetector, BadParametersAndImages) {
  RoiDetectorParams p;
  p.opening_kernel = 4;
  EXPECT_THROW(RoiDetector{p}, InputError);
  p = RoiDetectorParams();
  p.hue_min_deg = 50;
  p.hue_max_deg = 10;
  EXPECT_THROW(RoiDetector{p}, InputError);
  EXPECT_THROW(RoiDetector().mask(cv::Mat()), InputError);
  EXPECT_THROW(RoiDetector().mask(cv::Mat(4, 4, CV_8UC1)), InputError);
}

}  // namespace
}  // namespace fruitcover::perception
