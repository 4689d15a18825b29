#include "fruitcover/core/error.hpp"
#include "fruitcover/core/rng.hpp"
#include "fruitcover/robot/robot_model.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/scene/sdf_loader.hpp"
#include "fruitcover/renderer/renderer.hpp"
#include "fruitcover/testsupport/shared_data.hpp"

#include <gtest/gtest.h>

namespace fruitcover::robot {
namespace {

Configuration randomConfiguration(const RobotModel& robot, Rng& rng) {
  Configuration c(robot.dof());
  const Eigen::VectorXd lo = robot.lowerLimits();
  const Eigen::VectorXd hi = robot.upperLimits();
  for (int i = 0; i < robot.dof(); ++i) {
    c[i] = rng.uniform(lo[i], hi[i]);
  }
  return c;
}

TEST(RobotModel, CameraMountFollowsReference) {
  const Pose t = RobotModel::toolFromCamera();
  EXPECT_TRUE(isValidPose(t));
  EXPECT_TRUE((t.linear().col(0) - Vec3::UnitZ()).norm() < 1e-15) << "the camera looks along tool0 +z";
  EXPECT_TRUE((t.translation() - Vec3(0, 0, 0.02)).norm() < 1e-15) << "2 cm in front of the flange";
}

TEST(RobotModel, InverseCameraRoundTrip) {
  for (const char* base : {"static", "gantry", "rail"}) {
    for (const UrParams& arm : {UrParams::ur5(), UrParams::ur5e()}) {
      const RobotModel robot(arm, BaseConfig::byName(base, "base"));
      Rng rng(base[0]);
      for (int n = 0; n < 500; ++n) {
        const Configuration c = randomConfiguration(robot, rng);
        const Pose camera = robot.cameraPose(c);
        const std::vector<Configuration> solutions = robot.inverseCamera(camera, c);
        ASSERT_FALSE(solutions.empty()) << base << " " << arm.name << " configuration " << n;
        for (const Configuration& s : solutions) {
          ASSERT_TRUE(robot.withinLimits(s));
          const PoseError e = poseError(robot.cameraPose(s), camera);
          EXPECT_LT(e.position, 1e-9);
          EXPECT_LT(e.rotation, 1e-9);
        }
        EXPECT_LT((solutions.front() - c).cwiseAbs().maxCoeff(), 1e-6) << "the seed itself comes first";
      }
    }
  }
}

TEST(RobotModel, GantryPlacesTheBaseForFarTargets) {
  const RobotModel robot(UrParams::ur5(), BaseConfig::ceilingGantry());
  // A view onto a plant at (0.75, 0.75), far from the start base at (−0.8, 0.2).
  const Vec3 target(0.75, 0.75, 0.4);
  const Pose camera = lookAtPose(target + Vec3(-0.4, 0.0, 0.15), target);
  const std::vector<Configuration> solutions = robot.inverseCamera(camera, robot.base().start);
  ASSERT_FALSE(solutions.empty());
  EXPECT_LT(poseError(robot.cameraPose(solutions.front()), camera).position, 1e-9);
  EXPECT_TRUE(robot.withinLimits(solutions.front()));
}

// The rail: one prismatic axis along world x from its origin; the trolley moves the arm base one to
// one, and a camera pose beyond the arm's reach is reached by driving along the rail.
TEST(RobotModel, RailDrivesTheArmAlongTheRow) {
  const RobotModel robot(UrParams::ur5(), BaseConfig::rail(Vec3(-0.5, -0.6, 0.4), 20.0));
  EXPECT_EQ(robot.dof(), 7);
  EXPECT_EQ(robot.base().name(), "rail");
  EXPECT_EQ(robot.lowerLimits()[0], 0.0);
  EXPECT_EQ(robot.upperLimits()[0], 20.0);
  EXPECT_EQ(robot.maxVelocity()[0], 1.0);
  Configuration c = robot.base().start;
  EXPECT_EQ(c[0], 0.5);
  c[0] = 7.25;
  EXPECT_EQ(robot.worldFromArmBase(c).translation(), Vec3(6.75, -0.6, 0.4));
  Configuration moved = c;
  moved[0] += 1.0;
  const Vec3 step = robot.cameraPose(moved).translation() - robot.cameraPose(c).translation();
  EXPECT_NEAR((step - Vec3::UnitX()).norm(), 0.0, 1e-12);
  // A view 5 m along the row from the start: only the rail reaches it.
  const Vec3 target(5.0, 0.0, 0.45);
  const Pose camera = lookAtPose(target + Vec3(0.0, -0.4, 0.1), target);
  const std::vector<Configuration> solutions = robot.inverseCamera(camera, robot.base().start);
  ASSERT_FALSE(solutions.empty());
  EXPECT_LT(poseError(robot.cameraPose(solutions.front()), camera).position, 1e-9);
  EXPECT_GT(solutions.front()[0], 4.5);
  EXPECT_THROW(BaseConfig::rail(Vec3(0, 0, 0.4), 0.0), InputError);
  EXPECT_THROW(BaseConfig::rail(Vec3(0, 0, 3.0), 5.0), InputError);
}

// Where an arm that reaches no view retreats to: the start posture where the base is (a rail's
// travel kept; a gantry's x and y kept, at the top of its travel), then the whole start.
TEST(RobotModel, RetreatKeepsTheBaseWhereItIsThenTriesTheStart) {
  const RobotModel pole(UrParams::ur5(), BaseConfig::staticPole());
  Configuration somewhere = pole.base().start;
  somewhere[1] += 0.5;
  ASSERT_EQ(pole.retreatConfigurations(somewhere).size(), 1U);
  EXPECT_EQ(pole.retreatConfigurations(somewhere)[0], pole.base().start);

  const RobotModel rail(UrParams::ur5(), BaseConfig::rail(Vec3(-0.5, -0.6, 0.4), 20.0));
  Configuration along = rail.base().start;
  along[0] = 7.25;
  along[3] -= 1.0;
  const std::vector<Configuration> rail_goals = rail.retreatConfigurations(along);
  ASSERT_EQ(rail_goals.size(), 2U);
  EXPECT_EQ(rail_goals[0][0], 7.25);
  EXPECT_EQ(rail_goals[0].tail<6>(), rail.base().start.tail<6>());
  EXPECT_EQ(rail_goals[1], rail.base().start);
  // At the start's travel the first is the start itself: given once.
  EXPECT_EQ(rail.retreatConfigurations(rail.base().start).size(), 1U);

  const RobotModel gantry(UrParams::ur5(), BaseConfig::ceilingGantry());
  Configuration low = gantry.base().start;
  low.head<3>() = Vec3(0.4, -0.3, 0.7);
  const std::vector<Configuration> gantry_goals = gantry.retreatConfigurations(low);
  ASSERT_EQ(gantry_goals.size(), 2U);
  EXPECT_EQ(Vec3(gantry_goals[0].head<3>()), Vec3(0.4, -0.3, gantry.base().gantry_upper.z()));
  EXPECT_EQ(gantry_goals[0].tail<6>(), gantry.base().start.tail<6>());
  EXPECT_EQ(gantry_goals[1], gantry.base().start);
}

TEST(RobotModel, BadInput) {
  EXPECT_THROW(BaseConfig::byName("wheels", "--base"), InputError);
  const RobotModel robot(UrParams::ur5(), BaseConfig::staticPole());
  Pose nan = Pose::Identity();
  nan.translation().x() = std::nan("");
  EXPECT_TRUE(robot.inverseCamera(nan, robot.base().start).empty());
  EXPECT_TRUE(robot.inverseCamera(poseFromXyzRpy(5, 0, 0, 0, 0, 0), robot.base().start).empty());
  EXPECT_TRUE(robot.inverseCamera(Pose::Identity(), Configuration::Zero(3)).empty());
}

// The start poses see fruit in the paper's worlds (REFERENCE §3 asks to check).
void expectStartSeesFruit(const std::string& world_name, BaseConfig base) {
  scene::MeshLibrary meshes;
  const scene::Scene world = scene::loadSdfWorld(fruitcover::testing::worldFile(world_name),
                                                 scene::ModelPath{{fruitcover::testing::modelsDir()}}, meshes);
  const sensor::Renderer renderer(world, scene::extractGroundTruth(world));
  const RobotModel robot(UrParams::ur5(), std::move(base));
  const sensor::RenderedFrame rendered = renderer.renderRgbd(robot.cameraPose(robot.base().start));
  EXPECT_GT(cv::countNonZero(rendered.labels), 300) << world_name;
}

TEST(RobotModel, StartPosesSeeFruit) {
  FRUITCOVER_REQUIRE_SHARED_DATA();
  expectStartSeesFruit("world14", BaseConfig::staticPole());
  expectStartSeesFruit("world19", BaseConfig::ceilingGantry());
}

}  // namespace
}  // namespace fruitcover::robot

namespace fruitcover::robot {
namespace {

// The lever arm is the arm's own link lengths plus the camera mount, and it really bounds how far
// the camera moves when one joint turns (the motion checks rely on it).
TEST(RobotModel, CameraLeverArmComesFromTheArmAndBoundsCameraMotion) {
  const RobotModel ur5(UrParams::ur5(), BaseConfig::staticPole());
  EXPECT_DOUBLE_EQ(ur5.cameraLeverArm(), 0.425 + 0.39225 + 0.10915 + 0.09465 + 0.0823 + 0.02);
  const RobotModel ur5e(UrParams::ur5e(), BaseConfig::ceilingGantry());
  EXPECT_DOUBLE_EQ(ur5e.cameraLeverArm(), 0.425 + 0.3922 + 0.1333 + 0.0997 + 0.0996 + 0.02);
  Rng rng(3);
  double worst = 0.0;
  for (const RobotModel* robot : {&ur5, &ur5e}) {
    for (int trial = 0; trial < 2000; ++trial) {
      Configuration q = robot->base().start;
      for (int i = robot->dof() - 6; i < robot->dof(); ++i) q[i] = rng.uniform(-kPi, kPi);
      const int joint = robot->dof() - 6 + static_cast<int>(rng.uniformIndex(6));
      Configuration moved = q;
      moved[joint] += 1e-4;
      const double travel = (robot->cameraPose(moved).translation() - robot->cameraPose(q).translation()).norm();
      worst = std::max(worst, travel / (1e-4 * robot->cameraLeverArm()));
    }
  }
  EXPECT_LE(worst, 1.0);
  EXPECT_GT(worst, 0.8) << "the bound should not be far looser than the arm's real reach";
}

}  // namespace
}  // namespace fruitcover::robot
