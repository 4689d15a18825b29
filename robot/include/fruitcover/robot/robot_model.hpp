#pragma once
/// @file
/// The whole robot: a UR arm on its base (static pole, ceiling gantry or a rail along a plant row)
/// with the RGB-D camera and the camera array on the flange (REFERENCE §2–3).

#include "fruitcover/core/constants.hpp"
#include "fruitcover/core/geometry.hpp"
#include "fruitcover/robot/ur_kinematics.hpp"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace fruitcover::robot {

/// A configuration: the base's prismatic axes (none on the static pole, x, y, z on the gantry,
/// the travel along the rail) followed by the 6 arm joints, in metres and radians.
using Configuration = Eigen::VectorXd;

/// How the arm is carried: on a fixed pole, hanging from a ceiling gantry, or upright on a trolley
/// that runs along a plant row on a rail (a glasshouse pipe-rail trolley).
enum class BaseType { StaticPole, CeilingGantry, Rail };

/// Where and how the arm is mounted.
///
/// The arm's DH base frame is the ROS `base_link` frame turned by π about z (ROS `base`), so that
/// the joint values of the authors' simulation give the same postures here.
struct BaseConfig {
  BaseType type = BaseType::StaticPole;
  /// Static: world pose of ROS base_link (arm base at (0, 0, 0.86), upright, on a 0.1 × 0.1 ×
  /// 0.85 m pole). Gantry: base_link's orientation; its position is the prismatic joints' value.
  Pose world_from_base_link = Pose::Identity();
  Vec3 gantry_lower{-1.0, -1.0, 0.49};  ///< prismatic travel of the arm base (m)
  Vec3 gantry_upper{1.0, 1.0, 1.69};
  double gantry_max_velocity = 3.15;      ///< m/s
  double gantry_max_acceleration = 1.0;   ///< m/s² (the motion planner's fallback)
  Vec3 pole_size{0.1, 0.1, 0.85};        ///< static pole, standing on the floor under the arm
  /// Rail: world position of base_link at travel 0; the rail runs along world +x from there for
  /// `rail_length`, and its z is the arm base's height on the trolley.
  Vec3 rail_origin{-0.5, -0.6, 0.4};
  double rail_length = 7.0;               ///< m of travel
  /// Which side of the row the rail runs on: 0, the aisle on the plants' −y side, the arm's start
  /// posture facing +y; 1, the +y side, the trolley turned by π about z so that it faces −y.
  /// The travel runs along world +x on both.
  int rail_aisle = 0;
  /// A pipe-rail trolley drives at walking pace, far slower than the gantry's linear axes.
  double rail_max_velocity = 1.0;         ///< m/s
  double rail_max_acceleration = 1.0;     ///< m/s²
  /// Upper limit of the shoulder lift (joint 2) used for planning. At +π/2 the upper arm points
  /// along the pole (or the gantry column) and the forearm, 1.6 cm from the pole's mid-plane,
  /// starts inside it for every other joint value: postures beyond are cut off from the start by
  /// the pole and the ±π stop, so IK never offers them (RRTConnect would search 5 s in vain).
  /// robot_model_test checks the claim.
  double shoulder_lift_max = kPi / 2;
  Configuration start;                    ///< start configuration (REFERENCE §3)
  /// Voxel size of the sampled camera workspace: the paper's 2 cm for the static arm, 10 cm for
  /// the gantry (whose workspace spans the whole travel).
  double workspace_resolution = 0.02;
  /// Joint step of the workspace sampling (the paper's 10°).
  double workspace_step = degrees(10.0);

  /// Prismatic axes in front of the arm joints: 0 (static pole), 3 (gantry x, y, z), 1 (rail).
  int baseAxes() const;
  /// Lower and upper limits of the prismatic axes (baseAxes() values each).
  Eigen::VectorXd travelLower() const;
  Eigen::VectorXd travelUpper() const;
  /// "static", "gantry" or "rail", as --base takes it.
  std::string name() const;
  /// Every name byName takes, in that order.
  static std::vector<std::string> names() { return baseNames(); }

  /// Scenario 1: static pole, start (−π/4, 0, π/4, −π/4, −π/4, 0).
  static BaseConfig staticPole();
  /// Scenarios 2 and 3: hanging upside down from the ceiling gantry, start base (−0.8, 0.2, 1.69),
  /// arm (0, 0, 0, π/2, −π/2, 0).
  static BaseConfig ceilingGantry();
  /// A rail along world +x from `origin` (base_link's position at travel 0, z = the arm base's
  /// height) for `length` m; the arm upright on its trolley, starting at 0.5 m of travel (or the
  /// middle of a shorter rail) in the static pole's posture, which faces +y (−y on `aisle` 1,
  /// the trolley turned by π). Throws InputError for a length that is not positive and finite or
  /// a height outside 0.1–2 m.
  static BaseConfig rail(const Vec3& origin, double length, int aisle = 0);
  /// "static", "gantry" or "rail" (the default rail above); throws InputError naming `what`
  /// otherwise.
  static BaseConfig byName(const std::string& name, const std::string& what);
};

/// Kinematic model of arm + base + camera mount. A value type.
class RobotModel {
 public:
  RobotModel(UrParams arm, BaseConfig base);

  /// Degrees of freedom: the base's prismatic axes, then the six arm joints.
  int dof() const { return base_.baseAxes() + 6; }
  /// The arm hangs from the ceiling gantry (it has a column and moves its base in x, y, z).
  bool hasGantry() const { return base_.type == BaseType::CeilingGantry; }
  /// The base moves (gantry or rail): it has a column or trolley that moves with the arm.
  bool hasMovingBase() const { return base_.baseAxes() > 0; }
  /// Farthest the camera can be from any arm joint's axis: the arm's link lengths after the first
  /// joint (|a2| + |a3| + d4 + d5 + d6) plus the camera mount, by the triangle inequality. Bounds
  /// how far the camera moves for a joint step (motion checks).
  double cameraLeverArm() const;
  const UrKinematics& arm() const { return arm_; }
  const BaseConfig& base() const { return base_; }

  /// The arm joints of a configuration.
  Joints6 armJoints(const Configuration& c) const { return c.tail<6>(); }
  /// World pose of the arm's DH base frame.
  Pose worldFromArmBase(const Configuration& c) const;
  /// World pose of tool0 (the flange).
  Pose toolPose(const Configuration& c) const;
  /// World pose of the RGB-D camera body frame (x forward along tool0 z, 2 cm in front of the
  /// flange; y = tool0 y, z = −tool0 x). The centre array camera shares it.
  Pose cameraPose(const Configuration& c) const;
  /// tool0 → camera body frame.
  static Pose toolFromCamera();

  /// Lower and upper limits of every coordinate, and velocity / acceleration limits.
  Eigen::VectorXd lowerLimits() const;
  Eigen::VectorXd upperLimits() const;
  Eigen::VectorXd maxVelocity() const;
  Eigen::VectorXd maxAcceleration() const;
  bool withinLimits(const Configuration& c) const;

  /// Configurations whose camera is at `camera` (within 1e-9), inside the limits, each joint the
  /// 2π-equivalent nearest `seed`, sorted by distance to `seed` (L1 on the arm joints, then the
  /// base travel). A moving base is placed by `baseCandidates`.
  std::vector<Configuration> inverseCamera(const Pose& camera, const Configuration& seed) const;

  /// Gantry base positions tried for a camera pose, best first: the seed's base position clamped
  /// into the reachable band around the camera, then positions at the arm's comfortable reach
  /// (0.35–0.55 m horizontally from the flange, flange 0.1–0.5 m below the base) on the side of the
  /// camera facing away from its view, all clamped to the gantry's travel.
  std::vector<Vec3> gantryBaseCandidates(const Pose& tool, const Vec3& seed_base) const;
  /// Rail travels tried for a camera pose, best first: the seed's travel, then the flange's x
  /// and 15, 30, 45 cm either side of it, all clamped to the rail.
  std::vector<double> railCandidates(const Pose& tool, double seed_travel) const;
  /// Prismatic-axis values tried for a camera pose (gantry or rail; the seed's for a static base).
  std::vector<Eigen::VectorXd> baseCandidates(const Pose& tool, const Configuration& seed) const;

  /// Where an arm that can reach no view goes to start again, best first: the start posture's arm
  /// joints with the base where it is now (a rail's travel; a gantry's x and y at the top of its
  /// travel, above the plants), then the whole start configuration. A static pole has only the
  /// start. Collisions are not checked: the motion planner takes the first it can reach.
  std::vector<Configuration> retreatConfigurations(const Configuration& current) const;

 private:
  UrKinematics arm_;
  BaseConfig base_;
};

}  // namespace fruitcover::robot
