#include "fruitcover/core/constants.hpp"
#include "fruitcover/core/geometry.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace fruitcover {
namespace {

TEST(Geometry, RpyRoundTrip) {
  const Pose pose = poseFromXyzRpy(1.0, -2.0, 0.5, 0.3, -0.7, 2.9);
  const auto v = xyzRpyFromPose(pose);
  EXPECT_NEAR(v[0], 1.0, 1e-12);
  EXPECT_NEAR(v[1], -2.0, 1e-12);
  EXPECT_NEAR(v[2], 0.5, 1e-12);
  EXPECT_NEAR(v[3], 0.3, 1e-12);
  EXPECT_NEAR(v[4], -0.7, 1e-12);
  EXPECT_NEAR(v[5], 2.9, 1e-12);
}

TEST(Geometry, SdfYawRotatesXIntoY) {
  // SDF: yaw is about the fixed Z axis, applied after roll and pitch.
  const Pose pose = poseFromXyzRpy(0, 0, 0, 0, 0, kPi / 2);
  const Vec3 x = pose.linear() * Vec3::UnitX();
  EXPECT_NEAR(x.y(), 1.0, 1e-12);
  const Pose roll = poseFromXyzRpy(0, 0, 0, kPi / 2, 0, 0);
  EXPECT_NEAR((roll.linear() * Vec3::UnitZ()).y(), -1.0, 1e-12);
}

TEST(Geometry, LookAtKeepsImageUpright) {
  const Pose pose = lookAtPose(Vec3(0, 0, 1), Vec3(1, 1, 0.5));
  const Vec3 forward = pose.linear().col(0);
  EXPECT_TRUE(forward.isApprox(Vec3(1, 1, -0.5).normalized(), 1e-12));
  EXPECT_NEAR(pose.linear().col(1).z(), 0.0, 1e-12);  // left axis horizontal
  EXPECT_GT(pose.linear().col(2).z(), 0.0);           // up axis points up
  EXPECT_TRUE(isValidPose(pose));
}

TEST(Geometry, LookAtStraightDownIsDefined) {
  const Pose pose = lookAtPose(Vec3(0, 0, 1), Vec3(0, 0, 0));
  EXPECT_TRUE(isValidPose(pose));
  EXPECT_TRUE(pose.linear().col(0).isApprox(-Vec3::UnitZ(), 1e-12));
  EXPECT_TRUE(pose.linear().col(2).isApprox(Vec3::UnitX(), 1e-12));
}

TEST(Geometry, InvalidPoseDetected) {
  Pose pose = Pose::Identity();
  EXPECT_TRUE(isValidPose(pose));
  pose.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(isValidPose(pose));
  pose = Pose::Identity();
  pose.linear() *= 1.1;
  EXPECT_FALSE(isValidPose(pose));
}

TEST(Geometry, AabbBasics) {
  Aabb box;
  EXPECT_TRUE(box.empty());
  EXPECT_EQ(box.volume(), 0.0);
  box.extend(Vec3(0, 0, 0));
  box.extend(Vec3(1, 2, 3));
  EXPECT_FALSE(box.empty());
  EXPECT_DOUBLE_EQ(box.volume(), 6.0);
  EXPECT_TRUE(box.contains(Vec3(0.5, 1, 1)));
  EXPECT_FALSE(box.contains(Vec3(1.5, 1, 1)));
}

}  // namespace
}  // namespace fruitcover
