#include "fruitcover/core/constants.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/core/rng.hpp"
#include "fruitcover/robot/ur_kinematics.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace fruitcover::robot {
namespace {


TEST(UrKinematics, ZeroPoseMatchesDhGeometry) {
  // At q = 0 the UR arm lies stretched along −x: tool0 at (a2 + a3, −(d4 + d6), d1 − d5).
  const UrKinematics ur5(UrParams::ur5());
  const Pose p = ur5.forward(Joints6::Zero());
  EXPECT_NEAR(p.translation().x(), -0.425 - 0.39225, 1e-12);
  EXPECT_NEAR(p.translation().y(), -(0.10915 + 0.0823), 1e-12);
  EXPECT_NEAR(p.translation().z(), 0.089159 - 0.09465, 1e-12);
}

TEST(UrKinematics, JacobianMatchesFiniteDifferences) {
  const UrKinematics ur5(UrParams::ur5());
  Joints6 q;
  q << 0.3, -1.1, 1.4, -0.7, 0.9, 0.2;
  const Eigen::Matrix<double, 6, 6> j = ur5.jacobian(q);
  for (int i = 0; i < 6; ++i) {
    Joints6 dq = Joints6::Zero();
    dq[i] = 1e-7;
    const Vec3 dp = (ur5.forward(q + dq).translation() - ur5.forward(q - dq).translation()) / 2e-7;
    EXPECT_LT((dp - j.block<3, 1>(0, i)).norm(), 1e-7) << "joint " << i;
  }
}

void roundTrip(const UrParams& params) {
  const UrKinematics kin(params);
  Rng rng(params.name == "ur5" ? 1 : 2);
  int solutions = 0;
  double worst_position = 0.0;
  double worst_rotation = 0.0;
  for (int n = 0; n < 10000; ++n) {
    Joints6 q;
    for (int i = 0; i < 6; ++i) {
      q[i] = rng.uniform(-kPi, kPi);
    }
    const Pose target = kin.forward(q);
    const std::vector<Joints6> ik = kin.inverse(target);
    ASSERT_FALSE(ik.empty()) << "configuration " << n;
    ASSERT_LE(ik.size(), 8U);
    bool found_original = false;
    for (const Joints6& s : ik) {
      const PoseError e = poseError(kin.forward(s), target);
      worst_position = std::max(worst_position, e.position);
      worst_rotation = std::max(worst_rotation, e.rotation);
      Joints6 diff = s - q;
      for (int i = 0; i < 6; ++i) {
        diff[i] = std::remainder(diff[i], 2.0 * kPi);
      }
      found_original = found_original || diff.cwiseAbs().maxCoeff() < 1e-6;
    }
    EXPECT_TRUE(found_original) << "configuration " << n << " is not among its own IK solutions";
    solutions += static_cast<int>(ik.size());
  }
  EXPECT_LE(worst_position, 1e-9);
  EXPECT_LE(worst_rotation, 1e-9);
  EXPECT_GT(solutions, 10000 * 7) << "almost every pose has 8 solutions";
}

TEST(UrKinematics, RoundTripUr5) { roundTrip(UrParams::ur5()); }
TEST(UrKinematics, RoundTripUr5e) { roundTrip(UrParams::ur5e()); }

TEST(UrKinematics, UnreachableAndInvalidTargets) {
  const UrKinematics ur5(UrParams::ur5());
  EXPECT_TRUE(ur5.inverse(poseFromXyzRpy(2.0, 0, 0, 0, 0, 0)).empty());
  Pose nan = Pose::Identity();
  nan.translation().x() = std::nan("");
  EXPECT_TRUE(ur5.inverse(nan).empty());
}

TEST(UrKinematics, LimitsAndEquivalents) {
  const UrKinematics ur5e(UrParams::ur5e());
  Joints6 q = Joints6::Zero();
  q[0] = 3.0;
  Joints6 reference = Joints6::Zero();
  reference[0] = -3.5;
  Joints6 out;
  ASSERT_TRUE(ur5e.nearestEquivalent(q, reference, out));
  EXPECT_NEAR(out[0], 3.0 - 2.0 * kPi, 1e-12) << "UR5e's ±2π shoulder takes the turn nearest the reference";
  const UrKinematics ur5(UrParams::ur5());
  ASSERT_TRUE(ur5.nearestEquivalent(q, reference, out));
  EXPECT_NEAR(out[0], 3.0, 1e-12) << "UR5 is limited to ±π";
  EXPECT_THROW(UrParams::byName("ur10", "--arm"), InputError);
}

}  // namespace
}  // namespace fruitcover::robot
