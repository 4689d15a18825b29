#include "fruitcover/core/constants.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/sensor/camera.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace fruitcover::sensor {
namespace {

TEST(Camera, PaperIntrinsicsGive80DegreeFov) {
  const CameraIntrinsics k = CameraIntrinsics::paperCamera();
  EXPECT_NEAR(k.horizontalFov() * 180.0 / kPi, 80.0, 0.01);
  EXPECT_NO_THROW(k.validate("k"));
}

TEST(Camera, ProjectInvertsRayDirection) {
  const CameraIntrinsics k = CameraIntrinsics::paperCamera();
  for (const auto& [u, v] : {std::pair{0.0, 0.0}, {320.5, 240.5}, {639.0, 479.0}, {100.25, 400.75}}) {
    const Vec3 dir = k.rayDirection(u, v);
    EXPECT_DOUBLE_EQ(dir.x(), 1.0);
    const Eigen::Vector2d px = k.project(2.5 * dir);
    EXPECT_NEAR(px.x(), u, 1e-9);
    EXPECT_NEAR(px.y(), v, 1e-9);
  }
  // Left (+y) is image left (small u); up (+z) is image top (small v).
  EXPECT_LT(k.project(Vec3(1, 0.1, 0)).x(), k.cx);
  EXPECT_LT(k.project(Vec3(1, 0, 0.1)).y(), k.cy);
}

TEST(Camera, ValidateRejectsNonsense) {
  CameraIntrinsics k;
  k.fx = -1;
  EXPECT_THROW(k.validate("k"), InputError);
  k = CameraIntrinsics();
  k.max_depth = 0.1;
  EXPECT_THROW(k.validate("k"), InputError);
}

TEST(CameraArray, PaperLayoutMatchesReference) {
  const CameraArray array = CameraArray::paperLayout();
  EXPECT_EQ(array.offsets[kArrayCenter], Vec3::Zero());
  EXPECT_TRUE(array.offsets[3].isApprox(Vec3(0.015, 0.027, 0)));    // left
  EXPECT_TRUE(array.offsets[5].isApprox(Vec3(0.015, -0.027, 0)));   // right
  EXPECT_TRUE(array.offsets[1].isApprox(Vec3(0.015, 0, 0.027)));    // up
  EXPECT_TRUE(array.offsets[7].isApprox(Vec3(0.015, 0, -0.027)));   // down
  EXPECT_TRUE(array.offsets[0].isApprox(Vec3(0.030, 0.027, 0.027)));  // up-left corner
  EXPECT_TRUE(array.offsets[8].isApprox(Vec3(0.030, -0.027, -0.027)));
  const Pose center = poseFromXyzRpy(1, 2, 3, 0, 0, kPi / 2);
  const Pose left = array.cameraPose(center, 3);
  EXPECT_TRUE(left.linear().isApprox(center.linear()));
  // Yawed by 90°: the camera's left (+y body) is world −x.
  EXPECT_TRUE(left.translation().isApprox(Vec3(1 - 0.027, 2 + 0.015, 3), 1e-12));
}

}  // namespace
}  // namespace fruitcover::sensor
