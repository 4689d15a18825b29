#pragma once
/// @file
/// Geometry value types and conventions used across fruitcover.
///
/// Frames: the world is Z-up. A *camera pose* is the pose of the camera body frame
/// (x = viewing direction, y = left, z = up), as in REFERENCE §2 and ROS. Poses are rigid
/// transforms `world_from_frame`.

#include <Eigen/Geometry>

#include <array>
#include <limits>
#include <string>

namespace fruitcover {

using Vec3 = Eigen::Vector3d;
using Pose = Eigen::Isometry3d;

/// SDF / URDF pose convention: translation, then fixed-axis roll-pitch-yaw (R = Rz(yaw)·Ry(pitch)·Rx(roll)).
Pose poseFromXyzRpy(double x, double y, double z, double roll, double pitch, double yaw);

/// Inverse of poseFromXyzRpy: {x, y, z, roll, pitch, yaw}.
std::array<double, 6> xyzRpyFromPose(const Pose& pose);

/// Camera body pose at `eye` looking at `target` with the image kept upright: the camera's
/// left axis is horizontal, so the up axis is the component of world +Z orthogonal to the view.
/// When the view is within ~0.6° of vertical, world +X (looking down) or −X (looking up) takes
/// the role of "up" so the result stays well defined. Requires eye != target.
Pose lookAtPose(const Vec3& eye, const Vec3& target);

/// True when every coefficient of the pose is finite and its rotation is orthonormal within `tol`.
bool isValidPose(const Pose& pose, double tol = 1e-6);

/// Axis-aligned box; empty (min > max) until something is added.
struct Aabb {
  Vec3 min = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 max = Vec3::Constant(-std::numeric_limits<double>::infinity());

  bool empty() const { return (min.array() > max.array()).any(); }
  void extend(const Vec3& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  void extend(const Aabb& other) {
    if (!other.empty()) {
      extend(other.min);
      extend(other.max);
    }
  }
  Vec3 center() const { return 0.5 * (min + max); }
  Vec3 size() const { return empty() ? Vec3::Zero() : Vec3(max - min); }
  double volume() const { return empty() ? 0.0 : size().prod(); }
  bool contains(const Vec3& p) const { return (p.array() >= min.array()).all() && (p.array() <= max.array()).all(); }
};

/// "x y z" with fixed precision, for messages and reports.
std::string formatVec(const Vec3& v, int precision = 4);

}  // namespace fruitcover
