#include "fruitcover/sensor/camera.hpp"

#include "fruitcover/core/error.hpp"

#include <fmt/format.h>

#include <cmath>

namespace fruitcover::sensor {

CameraIntrinsics CameraIntrinsics::fromHorizontalFov(int width, int height, double fov_rad) {
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = 0.5 * width / std::tan(0.5 * fov_rad);
  k.fy = k.fx;
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

Eigen::Vector2d CameraIntrinsics::project(const Vec3& p) const {
  return {cx - fx * p.y() / p.x(), cy - fy * p.z() / p.x()};
}

Vec3 CameraIntrinsics::rayDirection(double u, double v) const { return {1.0, -(u - cx) / fx, -(v - cy) / fy}; }

double CameraIntrinsics::horizontalFov() const { return 2.0 * std::atan(0.5 * width / fx); }

void CameraIntrinsics::validate(const std::string& what) const {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384) {
    throw InputError(fmt::format("{}: image size must be within 1..16384 px, got {}×{}", what, width, height));
  }
  if (!(fx > 0) || !(fy > 0) || !std::isfinite(fx) || !std::isfinite(fy) || !std::isfinite(cx) || !std::isfinite(cy)) {
    throw InputError(fmt::format("{}: focal lengths must be finite and > 0", what));
  }
  if (!(min_depth > 0) || !(max_depth > min_depth) || !std::isfinite(max_depth)) {
    throw InputError(fmt::format("{}: depth range must satisfy 0 < min < max, got [{}, {}]", what, min_depth, max_depth));
  }
}

CameraArray CameraArray::paperLayout() {
  CameraArray array;
  constexpr double kSide = 0.027;
  constexpr double kStep = 0.015;
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) {
      const double y = (1 - col) * kSide;
      const double z = (1 - row) * kSide;
      const int off_axis = (col != 1 ? 1 : 0) + (row != 1 ? 1 : 0);
      array.offsets[static_cast<std::size_t>(3 * row + col)] = Vec3(kStep * off_axis, y, z);
    }
  }
  return array;
}

Pose CameraArray::cameraPose(const Pose& center, int index) const {
  Pose pose = center;
  pose.translation() = center * offsets[static_cast<std::size_t>(index)];
  return pose;
}

Vec3 CameraArray::direction(int index) const {
  const Vec3& offset = offsets[static_cast<std::size_t>(index)];
  return offset.norm() > 0 ? Vec3(offset.normalized()) : Vec3::Zero();
}

}  // namespace fruitcover::sensor
