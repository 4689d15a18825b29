#include "fruitcover/perception/fruit_segmentation.hpp"
#include "fruitcover/perception/scan_builder.hpp"

#include "fruitcover/core/error.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <set>

namespace fruitcover::perception {
namespace {

struct Images {
  cv::Mat mask = cv::Mat::zeros(60, 80, CV_8UC1);
  cv::Mat depth = cv::Mat(60, 80, CV_32FC1, cv::Scalar(2.0f));
};

void fruit(Images& im, const cv::Rect& r, float depth) {
  im.mask(r).setTo(255);
  im.depth(r).setTo(depth);
}

std::set<std::uint16_t> labelsIn(const cv::Mat& segments, const cv::Rect& r) {
  std::set<std::uint16_t> out;
  for (int v = r.y; v < r.y + r.height; ++v) {
    for (int u = r.x; u < r.x + r.width; ++u) out.insert(segments.at<std::uint16_t>(v, u));
  }
  return out;
}

TEST(FruitSegmentation, TouchingFruitsAtDifferentDepthsAreTwoSegments) {
  // Two fruits side by side in the image, the right one 4 cm behind: one blob in the mask.
  Images im;
  fruit(im, cv::Rect(10, 10, 20, 20), 0.50f);
  fruit(im, cv::Rect(30, 10, 20, 20), 0.54f);
  const cv::Mat s = segmentFruit(im.mask, im.depth, SegmentationParams{});
  ASSERT_EQ(s.type(), CV_16UC1);
  // Both pixels of the jump belong to no segment; the rest of each fruit to one.
  EXPECT_EQ(labelsIn(s, cv::Rect(10, 10, 19, 20)), std::set<std::uint16_t>{1});
  EXPECT_EQ(labelsIn(s, cv::Rect(31, 10, 19, 20)), std::set<std::uint16_t>{2});
  EXPECT_EQ(labelsIn(s, cv::Rect(29, 10, 2, 20)), std::set<std::uint16_t>{0});
  EXPECT_EQ(labelsIn(s, cv::Rect(0, 40, 80, 20)), std::set<std::uint16_t>{0});  // background
}

TEST(FruitSegmentation, SmallDepthStepsStayOneSegment) {
  // 1.2 cm at 0.5 m is below 1 cm + 1 cm/m × 0.5 m: one fruit's curvature, not a second fruit.
  Images im;
  fruit(im, cv::Rect(10, 10, 20, 20), 0.500f);
  fruit(im, cv::Rect(30, 10, 20, 20), 0.512f);
  const cv::Mat s = segmentFruit(im.mask, im.depth, SegmentationParams{});
  EXPECT_EQ(labelsIn(s, cv::Rect(10, 10, 40, 20)), std::set<std::uint16_t>{1});
}

TEST(FruitSegmentation, SeparateBlobsAreNumberedInRowMajorOrderAndSmallOnesDropped) {
  Images im;
  fruit(im, cv::Rect(50, 5, 10, 10), 0.5f);   // first in row-major order
  fruit(im, cv::Rect(5, 20, 10, 10), 0.5f);
  fruit(im, cv::Rect(40, 40, 4, 4), 0.5f);    // 16 px < 20
  SegmentationParams params;
  const cv::Mat s = segmentFruit(im.mask, im.depth, params);
  EXPECT_EQ(labelsIn(s, cv::Rect(50, 5, 10, 10)), std::set<std::uint16_t>{1});
  EXPECT_EQ(labelsIn(s, cv::Rect(5, 20, 10, 10)), std::set<std::uint16_t>{2});
  EXPECT_EQ(labelsIn(s, cv::Rect(40, 40, 4, 4)), std::set<std::uint16_t>{0});
  params.min_pixels = 16;
  EXPECT_EQ(labelsIn(segmentFruit(im.mask, im.depth, params), cv::Rect(40, 40, 4, 4)), std::set<std::uint16_t>{3});
}

TEST(FruitSegmentation, PixelsWithoutDepthBelongToNoSegment) {
  Images im;
  fruit(im, cv::Rect(10, 10, 20, 20), 0.5f);
  im.depth(cv::Rect(10, 10, 20, 20)).setTo(std::numeric_limits<float>::quiet_NaN());
  EXPECT_EQ(cv::countNonZero(segmentFruit(im.mask, im.depth, SegmentationParams{})), 0);
}

TEST(FruitSegmentation, MismatchedImagesAreRejected) {
  Images im;
  EXPECT_THROW(segmentFruit(im.mask, cv::Mat(10, 10, CV_32FC1), SegmentationParams{}), InputError);
  EXPECT_THROW(segmentFruit(cv::Mat(60, 80, CV_8UC3), im.depth, SegmentationParams{}), InputError);
}

TEST(FruitSegmentation, VoxelFilteredPointsTakeTheirPixelsMajoritySegment) {
  sensor::RgbdFrame frame;
  frame.intrinsics = sensor::CameraIntrinsics::fromHorizontalFov(8, 6, 1.0);
  frame.camera_pose = Pose::Identity();
  frame.camera_pose.translation() = Vec3(5, 5, 5);  // every point in voxel (0, 0, 0) of a 10 m grid
  frame.depth = cv::Mat(6, 8, CV_32FC1, cv::Scalar(1.0f));
  const cv::Mat mask(6, 8, CV_8UC1, cv::Scalar(255));
  cv::Mat segments(6, 8, CV_16UC1, cv::Scalar(1));
  segments.at<std::uint16_t>(0, 0) = 2;
  // One big voxel holds every pixel: 47 vote for segment 1, one for 2.
  const LabelledScan one = makeScan(frame, mask, segments, 10.0);
  ASSERT_EQ(one.size(), 1U);
  ASSERT_EQ(one.segment.size(), 1U);
  EXPECT_EQ(one.segment[0], 1);
  // Unfiltered, every point keeps its pixel's segment; no segments, no field.
  const LabelledScan raw = makeScan(frame, mask, segments, 0.0);
  ASSERT_EQ(raw.segment.size(), 48U);
  EXPECT_EQ(raw.segment[0], 2);
  EXPECT_EQ(raw.segment[1], 1);
  EXPECT_TRUE(makeScan(frame, mask, 0.0).segment.empty());
  EXPECT_THROW(makeScan(frame, mask, cv::Mat(6, 8, CV_8UC1), 0.0), InputError);
}

}  // namespace
}  // namespace fruitcover::perception
