#pragma once
/// @file
/// Kinematics of the Universal Robots UR5 (CB3) and UR5e arms: forward kinematics and the
/// analytic inverse (all up to 8 solutions), after Hawkins, "Analytic Inverse Kinematics for the
/// Universal Robots UR-5/UR-10 Arms" (2013), with a Newton polish to machine precision.
///
/// Frames: the arm's base frame is the DH frame 0 (z up along joint 1); `tool0` is DH frame 6
/// (z out of the flange). Poses are `base_from_tool0`.

#include "fruitcover/core/constants.hpp"
#include "fruitcover/core/geometry.hpp"

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace fruitcover::robot {

using Joints6 = Eigen::Matrix<double, 6, 1>;

/// Denavit–Hartenberg parameters and limits of one UR model (REFERENCE §3).
struct UrParams {
  std::string name;
  double d1 = 0.0;
  double a2 = 0.0;
  double a3 = 0.0;
  double d4 = 0.0;
  double d5 = 0.0;
  double d6 = 0.0;
  Joints6 lower = Joints6::Constant(-kPi);  ///< joint position limits (rad)
  Joints6 upper = Joints6::Constant(kPi);
  Joints6 max_velocity = Joints6::Constant(kPi);  ///< rad/s
  /// The links' offsets along the joint-2/3 axes (data sheets), for the collision capsules: the
  /// upper arm sits `shoulder_offset` out from the base axis, the forearm `elbow_offset` back in.
  double shoulder_offset = 0.0;
  double elbow_offset = 0.0;

  /// The farthest the tool flange gets from the base frame's origin: an upper bound, the link
  /// lengths and offsets summed (UR5: 1.26 m).
  double reach() const {
    return std::abs(d1) + std::abs(a2) + std::abs(a3) + std::abs(d4) + std::abs(d5) + std::abs(d6);
  }

  /// UR5 (CB3), as the authors' simulation ran it: ±π on all joints, 3.15 / 3.2 rad/s.
  static UrParams ur5();
  /// UR5e, as the paper's text says: ±2π, elbow ±π, π rad/s.
  static UrParams ur5e();
  /// The arms by name (ur5, ur5e): the one list that --arm, configurations and experiments take.
  static std::vector<std::string> names();
  /// The arm called `name`; throws InputError naming `what` and the names otherwise.
  static UrParams byName(const std::string& name, const std::string& what);
};

/// Forward and inverse kinematics of one arm. A value type; all functions are pure.
class UrKinematics {
 public:
  explicit UrKinematics(UrParams params);

  const UrParams& params() const { return params_; }

  /// base_from_tool0 for joint angles q.
  Pose forward(const Joints6& q) const;
  /// The six DH frames base_from_frame_i, i = 1..6 (for collision capsules).
  std::array<Pose, 6> frames(const Joints6& q) const;
  /// Geometric Jacobian (linear; angular) of tool0 in the base frame.
  Eigen::Matrix<double, 6, 6> jacobian(const Joints6& q) const;

  /// Every joint solution (up to 8, angles in (−π, π]) whose forward kinematics is `target`
  /// within 1e-10 m / rad. Joint limits are *not* applied here (see `withinLimits` and
  /// `nearestEquivalent`). Empty when the pose is out of reach or not finite.
  std::vector<Joints6> inverse(const Pose& target) const;

  /// True when q lies within the joint limits.
  bool withinLimits(const Joints6& q) const;
  /// The configuration equal to `q` modulo 2π per joint that lies within the limits and is
  /// nearest `reference`; false when none lies within the limits.
  bool nearestEquivalent(const Joints6& q, const Joints6& reference, Joints6& out) const;

 private:
  Pose dh(int joint, double theta) const;
  bool polish(const Pose& target, Joints6& q) const;

  UrParams params_;
  std::array<double, 6> a_{};
  std::array<double, 6> d_{};
  std::array<double, 6> alpha_{};
  std::array<double, 6> cos_alpha_{};
  std::array<double, 6> sin_alpha_{};
};

/// Pose error between two poses: translation norm and rotation angle.
struct PoseError {
  double position = 0.0;
  double rotation = 0.0;
};
PoseError poseError(const Pose& a, const Pose& b);

}  // namespace fruitcover::robot
