#include "fruitcover/robot/ur_kinematics.hpp"

#include "fruitcover/core/constants.hpp"

#include "fruitcover/core/error.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <numbers>

namespace fruitcover::robot {
namespace {


double wrapAngle(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a <= -kPi ? a + 2.0 * kPi : a;
}

}  // namespace

UrParams UrParams::ur5() {
  UrParams p;
  p.name = "ur5";
  p.d1 = 0.089159;
  p.a2 = -0.425;
  p.a3 = -0.39225;
  p.d4 = 0.10915;
  p.d5 = 0.09465;
  p.d6 = 0.0823;
  p.lower = Joints6::Constant(-kPi);
  p.upper = Joints6::Constant(kPi);
  p.max_velocity << 3.15, 3.15, 3.15, 3.2, 3.2, 3.2;
  p.shoulder_offset = 0.13585;
  p.elbow_offset = 0.1197;
  return p;
}

UrParams UrParams::ur5e() {
  UrParams p;
  p.name = "ur5e";
  p.d1 = 0.1625;
  p.a2 = -0.425;
  p.a3 = -0.3922;
  p.d4 = 0.1333;
  p.d5 = 0.0997;
  p.d6 = 0.0996;
  p.lower = Joints6::Constant(-2.0 * kPi);
  p.upper = Joints6::Constant(2.0 * kPi);
  p.lower[2] = -kPi;
  p.upper[2] = kPi;
  p.max_velocity = Joints6::Constant(kPi);
  p.shoulder_offset = 0.138;
  p.elbow_offset = 0.131;
  return p;
}

std::vector<std::string> UrParams::names() { return {ur5().name, ur5e().name}; }

UrParams UrParams::byName(const std::string& name, const std::string& what) {
  for (UrParams arm : {ur5(), ur5e()}) {
    if (arm.name == name) return arm;
  }
  throw InputError(fmt::format("{}: expected one of {}, got '{}'", what, fmt::join(names(), ", "), name));
}

UrKinematics::UrKinematics(UrParams params) : params_(std::move(params)) {
  a_ = {0.0, params_.a2, params_.a3, 0.0, 0.0, 0.0};
  d_ = {params_.d1, 0.0, 0.0, params_.d4, params_.d5, params_.d6};
  alpha_ = {kPi / 2, 0.0, 0.0, kPi / 2, -kPi / 2, 0.0};
  for (std::size_t i = 0; i < 6; ++i) {
    // Exact 0 / ±1 for the UR's right angles, so no rounding enters the chain here.
    cos_alpha_[i] = std::abs(alpha_[i]) == kPi / 2 ? 0.0 : std::cos(alpha_[i]);
    sin_alpha_[i] = std::abs(alpha_[i]) == kPi / 2 ? std::copysign(1.0, alpha_[i]) : std::sin(alpha_[i]);
  }
}

Pose UrKinematics::dh(int joint, double theta) const {
  const auto i = static_cast<std::size_t>(joint);
  const double ct = std::cos(theta);
  const double st = std::sin(theta);
  const double ca = cos_alpha_[i];
  const double sa = sin_alpha_[i];
  Pose t = Pose::Identity();
  t.matrix() << ct, -st * ca, st * sa, a_[i] * ct,  //
      st, ct * ca, -ct * sa, a_[i] * st,            //
      0.0, sa, ca, d_[i],                            //
      0.0, 0.0, 0.0, 1.0;
  return t;
}

std::array<Pose, 6> UrKinematics::frames(const Joints6& q) const {
  std::array<Pose, 6> out;
  Pose t = Pose::Identity();
  for (int i = 0; i < 6; ++i) {
    t = t * dh(i, q[i]);
    out[static_cast<std::size_t>(i)] = t;
  }
  return out;
}

Pose UrKinematics::forward(const Joints6& q) const { return frames(q)[5]; }

Eigen::Matrix<double, 6, 6> UrKinematics::jacobian(const Joints6& q) const {
  const std::array<Pose, 6> f = frames(q);
  const Vec3 tip = f[5].translation();
  Eigen::Matrix<double, 6, 6> j;
  for (int i = 0; i < 6; ++i) {
    // Joint i turns about the z axis of frame i−1 (frame 0 = base).
    const Pose previous = i == 0 ? Pose::Identity() : f[static_cast<std::size_t>(i - 1)];
    const Vec3 z = previous.linear().col(2);
    const Vec3 p = previous.translation();
    j.block<3, 1>(0, i) = z.cross(tip - p);
    j.block<3, 1>(3, i) = z;
  }
  return j;
}

bool UrKinematics::polish(const Pose& target, Joints6& q) const {
  // Newton steps on the pose error: the closed form loses a few digits near acos(±1).
  for (int iteration = 0; iteration < 4; ++iteration) {
    const Pose current = forward(q);
    Eigen::Matrix<double, 6, 1> error;
    error.head<3>() = target.translation() - current.translation();
    // Rotation error as the axis times sin(angle) from the skew part of R_target·R_currentᵀ: no
    // trigonometry on the common path where the closed form is already right. It equals
    // angle·axis to first order, which is what Newton needs; far from the target (trace ≤ 1, i.e.
    // beyond 90°) the exact angle-axis is used.
    const Eigen::Matrix3d m = target.linear() * current.linear().transpose();
    if (m.trace() > 1.0) {
      error.tail<3>() = 0.5 * Vec3(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
    } else {
      const Eigen::AngleAxisd rotation(m);
      error.tail<3>() = rotation.angle() * rotation.axis();
    }
    if (error.norm() < 1e-11) {  // well inside the 1e-9 the round trip promises
      return true;
    }
    const Eigen::Matrix<double, 6, 6> j = jacobian(q);
    const Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu(j);
    if (lu.rank() < 6) {
      break;  // singular: keep the closed-form answer
    }
    q += lu.solve(error);
  }
  const PoseError e = poseError(forward(q), target);
  return e.position < 1e-10 && e.rotation < 1e-10;
}

std::vector<Joints6> UrKinematics::inverse(const Pose& target) const {
  std::vector<Joints6> solutions;
  if (!isValidPose(target, 1e-6)) {
    return solutions;
  }
  const double a2 = params_.a2;
  const double a3 = params_.a3;
  const double d4 = params_.d4;
  const double d6 = params_.d6;
  const Eigen::Matrix4d t06 = target.matrix();
  // θ1 from the wrist-2 centre p05 = T06 · (0, 0, −d6).
  const Eigen::Vector4d p05 = t06 * Eigen::Vector4d(0, 0, -d6, 1);
  const double r = std::hypot(p05.x(), p05.y());
  if (r < std::abs(d4) - 1e-12 || r < 1e-12) {
    return solutions;  // the wrist centre lies inside the cylinder joint 1 cannot reach around
  }
  const double phi = std::atan2(p05.y(), p05.x());
  const double psi = std::acos(std::clamp(d4 / r, -1.0, 1.0));
  for (const double s_theta1 : {1.0, -1.0}) {
    const double theta1 = phi + s_theta1 * psi + kPi / 2;
    const double s1 = std::sin(theta1);
    const double c1 = std::cos(theta1);
    // θ5 from the tool position along the joint-1 normal.
    const double c5 = (t06(0, 3) * s1 - t06(1, 3) * c1 - d4) / d6;
    if (std::abs(c5) > 1.0 + 1e-9) {
      continue;
    }
    const double theta5_abs = std::acos(std::clamp(c5, -1.0, 1.0));
    for (const double s_theta5 : {1.0, -1.0}) {
      const double theta5 = s_theta5 * theta5_abs;
      const double s5 = std::sin(theta5);
      // θ6 from the base axes seen in the tool frame; arbitrary (0) when the wrist is singular.
      double theta6 = 0.0;
      if (std::abs(s5) > 1e-12) {
        const Eigen::Matrix3d r60 = target.linear().transpose();
        theta6 = std::atan2((-r60(1, 0) * s1 + r60(1, 1) * c1) / s5, (r60(0, 0) * s1 - r60(0, 1) * c1) / s5);
      }
      // The planar 3R chain (joints 2–4): their axes are parallel to z of frame 1, so joint 4's
      // origin moves in frame 1's x-y plane (its z is the offset d4).
      const Pose t01 = dh(0, theta1);
      const Pose t45 = dh(4, theta5);
      const Pose t56 = dh(5, theta6);
      const Pose t14 = t01.inverse() * target * (t45 * t56).inverse();
      const Vec3 p14 = t14.translation();
      const double reach = std::hypot(p14.x(), p14.y());
      const double c3 = (reach * reach - a2 * a2 - a3 * a3) / (2.0 * a2 * a3);
      if (std::abs(c3) > 1.0 + 1e-9) {
        continue;
      }
      const double theta3_abs = std::acos(std::clamp(c3, -1.0, 1.0));
      for (const double s_theta3 : {1.0, -1.0}) {
        const double theta3 = s_theta3 * theta3_abs;
        // p14 = Rz(θ2) · (a2 + a3 cos θ3, a3 sin θ3).
        const double theta2 = std::atan2(p14.y(), p14.x()) -
                              std::atan2(a3 * std::sin(theta3), a2 + a3 * std::cos(theta3));
        const Pose t34 = (dh(1, theta2) * dh(2, theta3)).inverse() * t14;
        const double theta4 = std::atan2(t34.linear()(1, 0), t34.linear()(0, 0));
        Joints6 q;
        q << theta1, theta2, theta3, theta4, theta5, theta6;
        if (!polish(target, q)) {
          continue;
        }
        for (int i = 0; i < 6; ++i) {
          q[i] = wrapAngle(q[i]);
        }
        const bool duplicate = std::any_of(solutions.begin(), solutions.end(),
                                           [&](const Joints6& other) { return (other - q).cwiseAbs().maxCoeff() < 1e-9; });
        if (!duplicate) {
          solutions.push_back(q);
        }
      }
    }
  }
  return solutions;
}

bool UrKinematics::withinLimits(const Joints6& q) const {
  return (q.array() >= params_.lower.array()).all() && (q.array() <= params_.upper.array()).all();
}

bool UrKinematics::nearestEquivalent(const Joints6& q, const Joints6& reference, Joints6& out) const {
  for (int i = 0; i < 6; ++i) {
    // Candidates q + 2πk within the limits; take the one nearest the reference.
    double best = std::numeric_limits<double>::quiet_NaN();
    const double base = q[i] + 2.0 * kPi * std::round((reference[i] - q[i]) / (2.0 * kPi));
    for (const double candidate : {base, base - 2.0 * kPi, base + 2.0 * kPi}) {
      if (candidate >= params_.lower[i] - 1e-12 && candidate <= params_.upper[i] + 1e-12 &&
          (std::isnan(best) || std::abs(candidate - reference[i]) < std::abs(best - reference[i]))) {
        best = std::clamp(candidate, params_.lower[i], params_.upper[i]);
      }
    }
    if (std::isnan(best)) {
      return false;
    }
    out[i] = best;
  }
  return true;
}

PoseError poseError(const Pose& a, const Pose& b) {
  PoseError e;
  e.position = (a.translation() - b.translation()).norm();
  e.rotation = Eigen::AngleAxisd(a.linear() * b.linear().transpose()).angle();
  return e;
}

}  // namespace fruitcover::robot
