#include "fruitcover/core/geometry.hpp"

#include <fmt/format.h>

#include <cmath>

namespace fruitcover {

Pose poseFromXyzRpy(double x, double y, double z, double roll, double pitch, double yaw) {
  Pose pose = Pose::Identity();
  pose.linear() = (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
                   Eigen::AngleAxisd(roll, Vec3::UnitX()))
                      .toRotationMatrix();
  pose.translation() = Vec3(x, y, z);
  return pose;
}

std::array<double, 6> xyzRpyFromPose(const Pose& pose) {
  const Eigen::Matrix3d r = pose.linear();
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  double roll = 0.0;
  double yaw = 0.0;
  if (std::abs(r(2, 0)) < 1.0 - 1e-12) {
    roll = std::atan2(r(2, 1), r(2, 2));
    yaw = std::atan2(r(1, 0), r(0, 0));
  } else {
    // Gimbal lock: only roll ± yaw is defined; put it all into yaw.
    yaw = std::atan2(-r(0, 1), r(1, 1));
  }
  const Vec3 t = pose.translation();
  return {t.x(), t.y(), t.z(), roll, pitch, yaw};
}

Pose lookAtPose(const Vec3& eye, const Vec3& target) {
  const Vec3 forward = (target - eye).normalized();
  Vec3 up_hint = Vec3::UnitZ();
  if (std::abs(forward.dot(up_hint)) > 0.99995) {
    // Looking straight down (up): image "up" points along world +X (−X).
    up_hint = forward.z() < 0.0 ? Vec3::UnitX() : Vec3(-Vec3::UnitX());
  }
  const Vec3 left = up_hint.cross(forward).normalized();
  const Vec3 up = forward.cross(left);
  Pose pose = Pose::Identity();
  pose.linear().col(0) = forward;
  pose.linear().col(1) = left;
  pose.linear().col(2) = up;
  pose.translation() = eye;
  return pose;
}

bool isValidPose(const Pose& pose, double tol) {
  if (!pose.matrix().allFinite()) {
    return false;
  }
  const Eigen::Matrix3d r = pose.linear();
  return (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < tol &&
         std::abs(r.determinant() - 1.0) < tol;
}

std::string formatVec(const Vec3& v, int precision) {
  return fmt::format("{:.{}f} {:.{}f} {:.{}f}", v.x(), precision, v.y(), precision, v.z(), precision);
}

}  // namespace fruitcover
