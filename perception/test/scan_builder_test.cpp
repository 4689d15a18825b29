#include "fruitcover/core/constants.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/perception/scan_builder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace fruitcover::perception {
namespace {

sensor::RgbdFrame flatFrame(float depth, const Pose& pose = Pose::Identity()) {
  sensor::RgbdFrame frame;
  frame.camera_pose = pose;
  frame.intrinsics = sensor::CameraIntrinsics::paperCamera();
  frame.depth = cv::Mat(480, 640, CV_32FC1, cv::Scalar(depth));
  return frame;
}

TEST(LabelledScan, BackProjectsToTheWorld) {
  // Camera at (1, 2, 3) looking along world +y (yaw 90°): a wall at depth 1.5 is the plane y = 3.5.
  const Pose pose = poseFromXyzRpy(1, 2, 3, 0, 0, kPi / 2);
  const sensor::RgbdFrame frame = flatFrame(1.5f, pose);
  ScanStats stats;
  const LabelledScan cloud = makeScan(frame, cv::Mat(), 0.0, &stats);
  ASSERT_EQ(cloud.size(), 640U * 480U);
  EXPECT_EQ(stats.valid_pixels, 640U * 480U);
  for (std::size_t i = 0; i < cloud.size(); i += 997) {
    EXPECT_NEAR(cloud.points[i].y(), 3.5f, 1e-5f);
  }
  // Pixel u = 320 lies half a pixel left of cx = 320.5, and looking along +y the camera's left
  // (+y body) is world −x.
  const std::size_t centre = 240 * 640 + 320;
  EXPECT_NEAR(cloud.points[centre].x(), 1.0f - 1.5f * (320.5f - 320.0f) / 381.36f, 1e-5f);
  // Looking along +y, the camera's left (+y body) is world −x: pixel (0, 0) lies at x < 1.
  EXPECT_LT(cloud.points[0].x(), 1.0f);
  EXPECT_GT(cloud.points[0].z(), 3.0f);  // and above the camera
  EXPECT_TRUE(cloud.origin.isApprox(Vec3(1, 2, 3)));
}

TEST(LabelledScan, VoxelFilterKeepsOnePointPerVoxelAndRoiWins) {
  sensor::RgbdFrame frame = flatFrame(0.5f);
  cv::Mat mask = cv::Mat::zeros(480, 640, CV_8UC1);
  mask.at<std::uint8_t>(240, 320) = 255;  // one ROI pixel
  const LabelledScan raw = makeScan(frame, mask, 0.0);
  const LabelledScan filtered = makeScan(frame, mask, 0.01);
  EXPECT_EQ(raw.roiCount(), 1U);
  EXPECT_EQ(filtered.roiCount(), 1U) << "the voxel holding the ROI pixel is ROI";
  // At 0.5 m the view is 2·0.5·tan 40° = 0.84 m wide, 0.63 m high: about 84 × 63 voxels of 1 cm.
  EXPECT_GT(filtered.size(), 80U * 60U);
  EXPECT_LT(filtered.size(), 88U * 67U);
  for (const Eigen::Vector3f& p : filtered.points) {
    EXPECT_NEAR(p.x(), 0.5f, 1e-5f);
  }
}

TEST(LabelledScan, InvalidDepthSkipped) {
  sensor::RgbdFrame frame = flatFrame(1.0f);
  frame.depth.at<float>(0, 0) = std::numeric_limits<float>::quiet_NaN();
  frame.depth.at<float>(0, 1) = std::numeric_limits<float>::infinity();
  frame.depth.at<float>(0, 2) = -std::numeric_limits<float>::infinity();
  frame.depth.at<float>(0, 3) = 0.05f;  // inside the near clip
  frame.depth.at<float>(0, 4) = 7.0f;   // beyond the range
  ScanStats stats;
  const LabelledScan cloud = makeScan(frame, cv::Mat(), 0.0, &stats);
  EXPECT_EQ(stats.invalid_pixels, 5U);
  EXPECT_EQ(cloud.size(), 640U * 480U - 5U);
  for (const auto& p : cloud.points) {
    ASSERT_TRUE(p.allFinite());
  }
}

TEST(LabelledScan, EmptyFrameAndBadInput) {
  sensor::RgbdFrame empty;
  EXPECT_EQ(makeScan(empty, cv::Mat(), 0.01).size(), 0U);
  sensor::RgbdFrame frame = flatFrame(1.0f);
  frame.camera_pose.linear() *= 1.01;  // a non-unit quaternion turned into a matrix
  EXPECT_THROW(makeScan(frame, cv::Mat(), 0.01), InputError);
  frame = flatFrame(1.0f);
  EXPECT_THROW(makeScan(frame, cv::Mat(10, 10, CV_8UC1), 0.01), InputError);
  EXPECT_THROW(makeScan(frame, cv::Mat(), -1.0), InputError);
}

}  // namespace
}  // namespace fruitcover::perception
