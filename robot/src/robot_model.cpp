#include "fruitcover/robot/robot_model.hpp"

#include "fruitcover/core/error.hpp"
#include "fruitcover/core/text.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
namespace fruitcover::robot {
namespace {

// ROS base_link → DH base ("base"): a half turn about z.
const Pose kBaseLinkFromArmBase = poseFromXyzRpy(0, 0, 0, 0, 0, kPi);

}  // namespace

BaseConfig BaseConfig::staticPole() {
  BaseConfig b;
  b.type = BaseType::StaticPole;
  b.world_from_base_link = poseFromXyzRpy(0, 0, 0.86, 0, 0, 0);
  b.start.resize(6);
  b.start << -kPi / 4, 0.0, kPi / 4, -kPi / 4, -kPi / 4, 0.0;
  return b;
}

BaseConfig BaseConfig::ceilingGantry() {
  BaseConfig b;
  b.type = BaseType::CeilingGantry;
  b.world_from_base_link = poseFromXyzRpy(0, 0, 0, kPi, 0, 0);  // hanging: z down
  b.start.resize(9);
  b.start << -0.8, 0.2, 1.69, 0.0, 0.0, 0.0, kPi / 2, -kPi / 2, 0.0;
  b.workspace_resolution = 0.10;
  return b;
}

BaseConfig BaseConfig::rail(const Vec3& origin, double length, int aisle) {
  if (!(std::isfinite(length) && length > 0.0 && length <= 2.0 * kMaxWorldCoordinate)) {
    throw InputError(fmt::format("rail: length must be a positive number of metres, got {}", length));
  }
  if (!origin.allFinite() || !(origin.z() >= 0.1 && origin.z() <= 2.0)) {
    throw InputError(fmt::format("rail: the arm base's height must be within 0.1–2 m, got {}", origin.z()));
  }
  BaseConfig b = staticPole();
  b.type = BaseType::Rail;
  if (aisle != 0 && aisle != 1) throw InputError(fmt::format("rail: the aisle is 0 or 1, got {}", aisle));
  // Upright; the position is the rail's. The far aisle's trolley is turned to face the row.
  b.world_from_base_link = aisle == 0 ? Pose::Identity() : poseFromXyzRpy(0, 0, 0, 0, 0, kPi);
  b.rail_aisle = aisle;
  b.rail_origin = origin;
  b.rail_length = length;
  const Configuration arm = b.start;
  b.start.resize(7);
  b.start << std::min(0.5, 0.5 * length), arm;
  // The swept workspace spans the whole rail: 5 cm cells keep a 60 m row's grid at 1.3 MB.
  b.workspace_resolution = 0.05;
  return b;
}

BaseConfig BaseConfig::byName(const std::string& name, const std::string& what) {
  if (name == "static") {
    return staticPole();
  }
  if (name == "gantry") {
    return ceilingGantry();
  }
  if (name == "rail") {
    const BaseConfig defaults;
    return rail(defaults.rail_origin, defaults.rail_length);
  }
  throw InputError(fmt::format("{}: expected 'static', 'gantry' or 'rail', got '{}'", what, name));
}

int BaseConfig::baseAxes() const {
  switch (type) {
    case BaseType::CeilingGantry:
      return 3;
    case BaseType::Rail:
      return 1;
    case BaseType::StaticPole:
      break;
  }
  return 0;
}

Eigen::VectorXd BaseConfig::travelLower() const {
  if (type == BaseType::CeilingGantry) return gantry_lower;
  return type == BaseType::Rail ? Eigen::VectorXd::Zero(1) : Eigen::VectorXd(0);
}

Eigen::VectorXd BaseConfig::travelUpper() const {
  if (type == BaseType::CeilingGantry) return gantry_upper;
  return type == BaseType::Rail ? Eigen::VectorXd::Constant(1, rail_length) : Eigen::VectorXd(0);
}

std::string BaseConfig::name() const {
  switch (type) {
    case BaseType::CeilingGantry:
      return "gantry";
    case BaseType::Rail:
      return "rail";
    case BaseType::StaticPole:
      break;
  }
  return "static";
}

namespace {

UrParams withShoulderLimit(UrParams arm, const BaseConfig& base) {
  arm.upper[1] = std::min(arm.upper[1], base.shoulder_lift_max);
  return arm;
}

}  // namespace

RobotModel::RobotModel(UrParams arm, BaseConfig base)
    : arm_(withShoulderLimit(std::move(arm), base)), base_(std::move(base)) {
  if (!(base_.shoulder_lift_max > arm_.params().lower[1])) {
    throw InputError(fmt::format("robot: shoulder_lift_max ({}) must exceed the shoulder's lower limit ({})",
                                 base_.shoulder_lift_max, arm_.params().lower[1]));
  }
  if (base_.start.size() != dof()) {
    throw InputError(fmt::format("robot: the start configuration has {} values, the robot {} degrees of freedom",
                                 base_.start.size(), dof()));
  }
}

Pose RobotModel::worldFromArmBase(const Configuration& c) const {
  Pose base_link = base_.world_from_base_link;
  if (base_.type == BaseType::CeilingGantry) {
    base_link.translation() = c.head<3>();
  } else if (base_.type == BaseType::Rail) {
    base_link.translation() = base_.rail_origin + c[0] * Vec3::UnitX();
  }
  return base_link * kBaseLinkFromArmBase;
}

Pose RobotModel::toolPose(const Configuration& c) const { return worldFromArmBase(c) * arm_.forward(armJoints(c)); }

Pose RobotModel::toolFromCamera() {
  Pose t = Pose::Identity();
  t.linear().col(0) = Vec3::UnitZ();    // camera forward = tool z
  t.linear().col(1) = Vec3::UnitY();    // camera left = tool y
  t.linear().col(2) = -Vec3::UnitX();   // camera up = −tool x
  t.translation() = Vec3(0, 0, 0.02);
  return t;
}

Pose RobotModel::cameraPose(const Configuration& c) const { return toolPose(c) * toolFromCamera(); }

double RobotModel::cameraLeverArm() const {
  const UrParams& p = arm_.params();
  return std::abs(p.a2) + std::abs(p.a3) + std::abs(p.d4) + std::abs(p.d5) + std::abs(p.d6) +
         toolFromCamera().translation().norm();
}

Eigen::VectorXd RobotModel::lowerLimits() const {
  Eigen::VectorXd l(dof());
  l.head(base_.baseAxes()) = base_.travelLower();
  l.tail<6>() = arm_.params().lower;
  return l;
}

Eigen::VectorXd RobotModel::upperLimits() const {
  Eigen::VectorXd u(dof());
  u.head(base_.baseAxes()) = base_.travelUpper();
  u.tail<6>() = arm_.params().upper;
  return u;
}

Eigen::VectorXd RobotModel::maxVelocity() const {
  Eigen::VectorXd v(dof());
  if (hasGantry()) {
    v.head<3>().setConstant(base_.gantry_max_velocity);
  } else if (base_.type == BaseType::Rail) {
    v[0] = base_.rail_max_velocity;
  }
  v.tail<6>() = arm_.params().max_velocity;
  return v;
}

Eigen::VectorXd RobotModel::maxAcceleration() const {
  // No acceleration limits were given to the authors' planner; its time parameterisation falls
  // back to 1 rad/s² and 1 m/s² (REFERENCE §3).
  Eigen::VectorXd a = Eigen::VectorXd::Ones(dof());
  if (hasGantry()) {
    a.head<3>().setConstant(base_.gantry_max_acceleration);
  } else if (base_.type == BaseType::Rail) {
    a[0] = base_.rail_max_acceleration;
  }
  return a;
}

bool RobotModel::withinLimits(const Configuration& c) const {
  return c.size() == dof() && c.allFinite() && (c.array() >= lowerLimits().array() - 1e-12).all() &&
         (c.array() <= upperLimits().array() + 1e-12).all();
}

std::vector<Vec3> RobotModel::gantryBaseCandidates(const Pose& tool, const Vec3& seed_base) const {
  const Vec3 flange = tool.translation();
  Vec3 away = -tool.linear().col(2);  // opposite the view: where the arm comes from
  away.z() = 0.0;
  if (away.norm() < 1e-6) {
    away = Vec3::UnitX();
  }
  away.normalize();
  const Vec3 side = Vec3::UnitZ().cross(away);
  std::vector<Vec3> candidates;
  const auto add = [&](const Vec3& p) { candidates.push_back(p.cwiseMax(base_.gantry_lower).cwiseMin(base_.gantry_upper)); };
  add(seed_base);
  for (const double drop : {0.3, 0.1, 0.5}) {
    for (const double reach : {0.45, 0.35, 0.55}) {
      for (const double lateral : {0.0, 0.2, -0.2}) {
        add(flange + reach * away + lateral * side + Vec3(0, 0, drop));
      }
    }
  }
  return candidates;
}

std::vector<double> RobotModel::railCandidates(const Pose& tool, double seed_travel) const {
  const double flange = tool.translation().x() - base_.rail_origin.x();
  std::vector<double> candidates;
  const auto add = [&](double s) { candidates.push_back(std::clamp(s, 0.0, base_.rail_length)); };
  add(seed_travel);
  for (const double offset : {0.0, 0.15, -0.15, 0.3, -0.3, 0.45, -0.45}) {
    add(flange + offset);
  }
  return candidates;
}

std::vector<Eigen::VectorXd> RobotModel::baseCandidates(const Pose& tool, const Configuration& seed) const {
  std::vector<Eigen::VectorXd> candidates;
  if (hasGantry()) {
    for (const Vec3& p : gantryBaseCandidates(tool, seed.head<3>())) candidates.emplace_back(p);
  } else if (base_.type == BaseType::Rail) {
    for (const double s : railCandidates(tool, seed[0])) candidates.push_back(Eigen::VectorXd::Constant(1, s));
  } else {
    candidates.emplace_back(0);
  }
  return candidates;
}

std::vector<Configuration> RobotModel::retreatConfigurations(const Configuration& current) const {
  std::vector<Configuration> goals;
  if (current.size() == dof() && hasMovingBase()) {
    Configuration here = base_.start;
    here.head(base_.baseAxes()) = current.head(base_.baseAxes());
    if (hasGantry()) here[2] = base_.gantry_upper.z();
    if ((here.array() != base_.start.array()).any()) goals.push_back(here);
  }
  goals.push_back(base_.start);
  return goals;
}

std::vector<Configuration> RobotModel::inverseCamera(const Pose& camera, const Configuration& seed) const {
  std::vector<Configuration> result;
  if (!isValidPose(camera, 1e-6) || seed.size() != dof()) {
    return result;
  }
  const Pose tool = camera * toolFromCamera().inverse();
  const auto solve_at = [&](const Configuration& base_config) {
    const Pose in_arm_base = worldFromArmBase(base_config).inverse() * tool;
    for (const Joints6& q : arm_.inverse(in_arm_base)) {
      Joints6 near;
      if (!arm_.nearestEquivalent(q, armJoints(seed), near)) {
        continue;
      }
      Configuration c = base_config;
      c.tail<6>() = near;
      result.push_back(c);
    }
  };
  const int axes = base_.baseAxes();
  for (const Eigen::VectorXd& travel : baseCandidates(tool, seed)) {
    Configuration c = seed;
    c.head(axes) = travel;
    solve_at(c);
    if (!result.empty()) {
      break;  // the first base position that reaches is the closest to the preference order
    }
  }
  const auto cost = [&](const Configuration& c) {
    return (armJoints(c) - armJoints(seed)).cwiseAbs().sum() + (c.head(dof() - 6) - seed.head(dof() - 6)).norm();
  };
  std::sort(result.begin(), result.end(), [&](const Configuration& a, const Configuration& b) { return cost(a) < cost(b); });
  return result;
}

}  // namespace fruitcover::robot
