#include "fruitcover/perception/scan_builder.hpp"
#include "fruitcover/core/rng.hpp"
#include "fruitcover/perception/roi_detector.hpp"
#include "fruitcover/robot/motion_planner.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/scene/scenarios.hpp"
#include "fruitcover/renderer/renderer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>

namespace fruitcover::robot {
namespace {

ObstacleGrid structureGrid(const scene::Scene& s, const RobotModel& robot) { return structureObstacles(s, robot); }

// paper-1 mapped from four views, as a planner would see it after a few steps.
struct MappedScene {
  scene::Scene scene = scene::builtInScenario("paper-1");
  map::RoiMap map;
  MappedScene() {
    const sensor::Renderer renderer(scene, scene::extractGroundTruth(scene));
    const perception::ScanBuilder scans(perception::RoiDetectorParams::globalPlanner(), 0.01);
    for (const Vec3& eye : {Vec3(0.2, 0.0, 0.7), Vec3(-0.3, 0.05, 0.6), Vec3(0.6, 0.1, 0.6), Vec3(0.0, 0.1, 0.9)}) {
      const sensor::RgbdFrame frame = renderer.renderRgbd(lookAtPose(eye, Vec3(0.0, 0.56, 0.4))).frame;
      map.insert(scans.build(frame));
    }
  }
};

const MappedScene& mapped() {
  static const MappedScene instance;
  return instance;
}

TEST(Collision, SegmentDistanceClosedForms) {
  EXPECT_NEAR(segmentDistance(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, 1, 0), Vec3(0.5, 2, 0)), 1.0, 1e-12);
  EXPECT_NEAR(segmentDistance(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 0, 1), Vec3(1, 0, 1)), 1.0, 1e-12);  // parallel
  EXPECT_NEAR(segmentDistance(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0), Vec3(3, 0, 0)), 1.0, 1e-12);  // collinear
  EXPECT_NEAR(segmentDistance(Vec3(0, -1, 0), Vec3(0, 1, 0), Vec3(-1, 0, 0.3), Vec3(1, 0, 0.3)), 0.3, 1e-12);
  EXPECT_NEAR(pointSegmentDistance(Vec3(2, 1, 0), Vec3(0, 0, 0), Vec3(1, 0, 0)), std::sqrt(2.0), 1e-12);
}

TEST(Collision, StartPosesAreFreeAndThePoleBlocks) {
  for (const char* scenario : {"paper-1", "paper-2"}) {
    const scene::Scene s = scene::builtInScenario(scenario);
    const RobotModel robot(UrParams::ur5(), BaseConfig::byName(s.base == scene::BaseKind::StaticPole ? "static" : "gantry", "base"));
    const ObstacleGrid grid = structureGrid(s, robot);
    const CollisionModel model(robot);
    EXPECT_FALSE(model.inCollision(robot.base().start, grid)) << scenario;
  }
  const scene::Scene s = scene::builtInScenario("paper-1");
  const RobotModel robot(UrParams::ur5(), BaseConfig::staticPole());
  ObstacleGrid grid = structureGrid(s, robot);
  MotionPlanner planner(robot);
  planner.setObstacles(&grid);
  // A camera inside the pole, looking at its axis: the wrist is outside and reachable, the camera
  // and flange are in the pole.
  const Pose inside = lookAtPose(Vec3(0.04, 0.0, 0.5), Vec3(-0.3, 0.0, 0.5));
  ASSERT_FALSE(robot.inverseCamera(inside, robot.base().start).empty());
  const MotionPlan plan = planner.planToCamera(robot.base().start, inside);
  EXPECT_FALSE(plan.ok());
  EXPECT_EQ(plan.failure, PlanFailure::GoalInCollision) << plan.message;
}

void expectWithinLimits(const MotionPlan& plan, const RobotModel& robot, const MotionPlanner& planner) {
  const Trajectory& t = plan.trajectory;
  const Eigen::VectorXd v = robot.maxVelocity();
  const Eigen::VectorXd a = robot.maxAcceleration();
  const double dt = 0.002;
  Vec3 last_camera = robot.cameraPose(t.position(0.0)).translation();
  for (double time = 0.0; time <= t.duration(); time += dt) {
    const Configuration q = t.position(time);
    ASSERT_TRUE(((t.velocity(time).cwiseAbs() - v).array() <= 1e-9).all()) << "velocity at t = " << time;
    ASSERT_TRUE(((t.acceleration(time).cwiseAbs() - a).array() <= 1e-9).all()) << "acceleration at t = " << time;
    // Dense re-check: consecutive samples ≤ 1 cm of camera motion apart, all collision-free.
    const Vec3 camera = robot.cameraPose(q).translation();
    ASSERT_LE((camera - last_camera).norm(), 0.01);
    last_camera = camera;
    ASSERT_TRUE(planner.valid(q)) << "collision at t = " << time;
  }
  EXPECT_LT((t.position(t.duration()) - t.waypoints().back()).norm(), 1e-9);
}

// Twelve camera poses 40 cm in front of paper-1's plants, looking at them, from one seed.
std::vector<Pose> viewpointsAroundPlants() {
  Rng rng(5);
  std::vector<Pose> poses;
  for (int n = 0; n < 12; ++n) {
    // z before x: the order GCC evaluated the former one-expression draws in, so the viewpoints
    // stay the ones these tests were written against, now the same under every compiler.
    const double z = rng.uniform(0.3, 0.55);
    const double x = rng.uniform(-0.3, 0.25);
    const Vec3 target(x, 0.56, z);
    const double a = rng.uniform(-2.6, -0.5);
    const Vec3 eye = target + Vec3(0.4 * std::cos(a), 0.4 * std::sin(a), rng.uniform(-0.05, 0.2));
    poses.push_back(lookAtPose(eye, target));
  }
  return poses;
}

// The time limit is a safety net, not what these tests are about: under the sanitizers' 10×
// slower code the default 5 s would cut queries the release build answers in milliseconds.
PlannerSettings generousTimeLimit() {
  PlannerSettings settings;
  settings.time_limit = 60.0;
  return settings;
}

TEST(MotionPlanner, PlansBetweenViewpointsAroundMappedPlants) {
  const RobotModel robot(UrParams::ur5(), BaseConfig::staticPole());
  ObstacleGrid grid = structureGrid(mapped().scene, robot);
  grid.addOccupiedVoxels(mapped().map);
  MotionPlanner planner(robot, generousTimeLimit(), 7);
  planner.setObstacles(&grid);
  Configuration current = robot.base().start;
  int planned = 0;
  std::string failures;
  for (const Pose& view : viewpointsAroundPlants()) {
    const Vec3 eye = view.translation();
    const MotionPlan plan = planner.planToCamera(current, view);
    if (!plan.ok()) {
      EXPECT_NE(plan.failure, PlanFailure::InvalidInput) << plan.message;
      failures += plan.message + "\n";
      continue;
    }
    ++planned;
    expectWithinLimits(plan, robot, planner);
    EXPECT_LT((robot.cameraPose(plan.goal()).translation() - eye).norm(), 1e-6);
    EXPECT_GT(plan.duration(), 0.0);
    current = plan.goal();
  }
  EXPECT_GE(planned, 8) << "most viewpoints around the plants are reachable; failures:\n" << failures;
}

// Each planner owns its seed: the same seed gives the same motions whatever another planner in
// the process did in between, and reseed() replays the sequence (no process-wide state).
TEST(MotionPlanner, PlannersOwnTheirSeeds) {
  const RobotModel robot(UrParams::ur5(), BaseConfig::staticPole());
  ObstacleGrid grid = structureGrid(mapped().scene, robot);
  grid.addOccupiedVoxels(mapped().map);
  const PlannerSettings settings = generousTimeLimit();
  // The viewpoints around the plants, chained: some need RRTConnect, which is what the seed
  // decides. `other` plans a query of its own before each one.
  const auto plans = [&](MotionPlanner& planner, MotionPlanner* other) {
    std::vector<std::vector<Configuration>> paths;
    Configuration current = robot.base().start;
    for (const Pose& view : viewpointsAroundPlants()) {
      if (other != nullptr) (void)other->planToCamera(robot.base().start, view);
      const MotionPlan plan = planner.planToCamera(current, view);
      paths.push_back(plan.trajectory.waypoints());
      if (plan.ok()) current = plan.goal();
    }
    return paths;
  };
  MotionPlanner first(robot, settings, 7);
  first.setObstacles(&grid);
  const auto alone = plans(first, nullptr);
  ASSERT_GE(std::count_if(alone.begin(), alone.end(), [](const auto& p) { return p.size() > 2; }), 1)
      << "no query sampled: the test would not see the seed";
  MotionPlanner second(robot, settings, 7);
  second.setObstacles(&grid);
  MotionPlanner other(robot, settings, 9);
  other.setObstacles(&grid);
  EXPECT_EQ(plans(second, &other), alone);
  first.reseed(7);
  EXPECT_EQ(plans(first, nullptr), alone);
  // A different seed samples differently: at least one of the sampled paths changes.
  MotionPlanner reseeded(robot, settings, 8);
  reseeded.setObstacles(&grid);
  EXPECT_NE(plans(reseeded, nullptr), alone);
}

TEST(MotionPlanner, StraightCameraMove) {
  const RobotModel robot(UrParams::ur5(), BaseConfig::staticPole());
  const ObstacleGrid grid = structureGrid(mapped().scene, robot);
  MotionPlanner planner(robot);
  planner.setObstacles(&grid);
  const Pose from = robot.cameraPose(robot.base().start);
  Pose to = from;
  to.translation() += from.linear() * Vec3(0.0, 0.04, 0.03);  // 4 cm left, 3 cm up in the camera frame
  const MotionPlan plan = planner.straightCameraMove(robot.base().start, to);
  ASSERT_TRUE(plan.ok()) << plan.message;
  EXPECT_LT(poseError(robot.cameraPose(plan.goal()), to).position, 1e-9);
  EXPECT_GT(plan.trajectory.waypoints().size(), 5U) << "a dense straight line, not a planned detour";
  expectWithinLimits(plan, robot, planner);
}

// A servo step (3D Move to See on a real arm): the IK solution nearest the arm's configuration,
// one rest-to-rest joint-space segment that puts the camera exactly at the goal, every joint
// within the step limit; a goal that needs a joint to move farther, or a segment through a box,
// is refused, not planned around.
TEST(MotionPlanner, ServoStepIsOneShortJointSegmentOrRefused) {
  const RobotModel robot(UrParams::ur5(), BaseConfig::staticPole());
  const ObstacleGrid grid = structureGrid(mapped().scene, robot);
  MotionPlanner planner(robot);
  planner.setObstacles(&grid);
  const Configuration start = robot.base().start;
  const Pose from = robot.cameraPose(start);
  Pose to = from;
  to.translation() += from.linear() * Vec3(0.0, 0.04, 0.03);  // 5 cm in the camera frame
  const MotionPlan servo = planner.servoCameraMove(start, to, 0.35);
  ASSERT_TRUE(servo.ok()) << servo.message;
  ASSERT_EQ(servo.trajectory.waypoints().size(), 2U);
  EXPECT_EQ(servo.trajectory.waypoints().front(), start);
  EXPECT_LT(poseError(robot.cameraPose(servo.goal()), to).position, 1e-9);
  EXPECT_LT(poseError(robot.cameraPose(servo.goal()), to).rotation, 1e-9);
  EXPECT_LE((servo.goal() - start).cwiseAbs().maxCoeff(), 0.35);
  expectWithinLimits(servo, robot, planner);
  // The straight camera move ends at the same configuration (the same IK branch all along).
  const MotionPlan straight = planner.straightCameraMove(start, to);
  ASSERT_TRUE(straight.ok());
  EXPECT_LT((straight.goal() - servo.goal()).cwiseAbs().maxCoeff(), 1e-9);

  const double needed = (servo.goal() - start).cwiseAbs().maxCoeff();
  EXPECT_EQ(planner.servoCameraMove(start, to, 0.5 * needed).failure, PlanFailure::Unreachable);
  EXPECT_EQ(planner.servoCameraMove(start, to, 0.0).failure, PlanFailure::InvalidInput);

  // 20 cm, with a box half-way that leaves both ends free.
  Pose far = from;
  far.translation() += from.linear() * Vec3(0.0, 0.16, 0.12);
  const MotionPlan clear = planner.servoCameraMove(start, far, 1.5);
  ASSERT_TRUE(clear.ok()) << clear.message;
  ObstacleGrid blocked = grid;
  StaticBox box;
  box.pose.translation() = 0.5 * (from.translation() + far.translation());
  box.size = Vec3(0.03, 0.03, 0.03);
  blocked.addBox(box);
  MotionPlanner blocked_planner(robot);
  blocked_planner.setObstacles(&blocked);
  ASSERT_TRUE(blocked_planner.valid(start) && blocked_planner.valid(clear.goal())) << "the box must leave both ends free";
  EXPECT_EQ(blocked_planner.servoCameraMove(start, far, 1.5).failure, PlanFailure::Blocked);
}

// On a gantry a servo step that only translates the camera is the base's: the arm keeps its
// posture, the axes move by the camera's shift (3 cm in x, 4 cm down), and the step takes the
// rest-to-rest time of the longer axis move, 4 cm at 1 m/s²: 2·√(0.04 / 1) = 0.4 s.
TEST(MotionPlanner, ServoStepOnAGantryCarriesTheArmAlong) {
  const RobotModel robot(UrParams::ur5(), BaseConfig::ceilingGantry());
  MotionPlanner planner(robot);
  const Configuration start = robot.base().start;
  const Pose from = robot.cameraPose(start);
  Pose to = from;
  to.translation() += Vec3(0.03, 0.0, -0.04);
  const MotionPlan servo = planner.servoCameraMove(start, to, 0.35);
  ASSERT_TRUE(servo.ok()) << servo.message;
  EXPECT_LT(poseError(robot.cameraPose(servo.goal()), to).position, 1e-9);
  EXPECT_LT((servo.goal().tail<6>() - start.tail<6>()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((servo.goal().head<3>() - start.head<3>() - Vec3(0.03, 0.0, -0.04)).norm(), 1e-9);
  EXPECT_NEAR(servo.duration(), 2.0 * std::sqrt(0.04 / robot.base().gantry_max_acceleration), 1e-9);
}

TEST(MotionPlanner, VelocityAndAccelerationScalingSlowTheSameMotion) {
  const RobotModel robot(UrParams::ur5(), BaseConfig::staticPole());
  const ObstacleGrid grid = structureGrid(mapped().scene, robot);
  const Pose from = robot.cameraPose(robot.base().start);
  Pose to = from;
  to.translation() += from.linear() * Vec3(0.0, 0.04, 0.03);
  MotionPlanner full(robot);
  full.setObstacles(&grid);
  PlannerSettings slow_settings;
  slow_settings.velocity_scaling = 0.5;
  slow_settings.acceleration_scaling = 0.25;
  MotionPlanner slow(robot, slow_settings);
  slow.setObstacles(&grid);
  const MotionPlan a = full.straightCameraMove(robot.base().start, to);
  const MotionPlan b = slow.straightCameraMove(robot.base().start, to);
  ASSERT_TRUE(a.ok() && b.ok());
  // The same path; half the velocity and a quarter of the acceleration take exactly twice as long
  // (a time-optimal profile under limits v, a lasts T; under v/2, a/4 it lasts 2T).
  ASSERT_EQ(a.trajectory.waypoints().size(), b.trajectory.waypoints().size());
  EXPECT_NEAR(b.trajectory.duration(), 2.0 * a.trajectory.duration(), 1e-9 * a.trajectory.duration());
}

// A retreat back the way the arm came: the same path backwards, as long as it took and within
// the limits, with no search; refused when the map has since put something on it, or when the
// arm is not where that motion ended.
TEST(MotionPlanner, RetraceGoesBackTheWayTheArmCame) {
  const RobotModel robot(UrParams::ur5(), BaseConfig::staticPole());
  ObstacleGrid grid = structureGrid(mapped().scene, robot);
  grid.addOccupiedVoxels(mapped().map);
  MotionPlanner planner(robot, generousTimeLimit(), 7);
  planner.setObstacles(&grid);
  const Configuration start = robot.base().start;
  int retraced = 0;
  for (const Pose& view : viewpointsAroundPlants()) {
    const MotionPlan there = planner.planToCamera(start, view);
    if (!there.ok()) continue;
    const MotionPlan back = planner.retrace(there.trajectory, there.goal());
    ASSERT_TRUE(back.ok()) << back.message;
    ++retraced;
    expectWithinLimits(back, robot, planner);
    EXPECT_EQ(back.goal(), start);  // exactly: the first waypoint of the way there
    EXPECT_EQ(back.trajectory.followsPath(), there.trajectory.followsPath());
    // Rest-to-rest trapezoids are symmetric in time: backwards takes as long.
    EXPECT_NEAR(back.duration(), there.duration(), 1e-9 * there.duration());
  }
  EXPECT_GE(retraced, 8);

  // A straight (dense) move back, then a box where the camera passed half-way.
  const Pose from = robot.cameraPose(start);
  Pose to = from;
  to.translation() += from.linear() * Vec3(0.0, 0.16, 0.12);  // 20 cm, left and up in the camera frame
  const MotionPlan straight = planner.straightCameraMove(start, to);
  ASSERT_TRUE(straight.ok() && straight.trajectory.followsPath()) << straight.message;
  const MotionPlan straight_back = planner.retrace(straight.trajectory, straight.goal());
  ASSERT_TRUE(straight_back.ok()) << straight_back.message;
  EXPECT_TRUE(straight_back.trajectory.followsPath());
  EXPECT_NEAR(straight_back.duration(), straight.duration(), 1e-9 * straight.duration());
  ObstacleGrid blocked = grid;
  StaticBox box;
  box.pose.translation() = 0.5 * (from.translation() + to.translation());
  box.size = Vec3(0.03, 0.03, 0.03);
  blocked.addBox(box);
  MotionPlanner blocked_planner(robot, generousTimeLimit(), 7);
  blocked_planner.setObstacles(&blocked);
  ASSERT_TRUE(blocked_planner.valid(straight.goal())) << "the box must leave the arm's end free";
  const MotionPlan refused = blocked_planner.retrace(straight.trajectory, straight.goal());
  EXPECT_EQ(refused.failure, PlanFailure::Blocked) << refused.message;
  EXPECT_EQ(toString(PlanFailure::Blocked), "blocked");
  EXPECT_EQ(planner.retrace(straight.trajectory, start).failure, PlanFailure::InvalidInput);  // not where it ended
  EXPECT_EQ(planner.retrace(Trajectory{}, start).failure, PlanFailure::InvalidInput);
}

// The arm's own share of a motion's duration: all of it on a static pole or for a move of the
// arm alone, none of it for a drive along the rail, and for a move of both what the arm's
// joints alone take (the trolley at walking pace adds the rest).
TEST(MotionPlanner, ArmDurationHoldsTheBaseAxes) {
  const RobotModel pole(UrParams::ur5(), BaseConfig::staticPole());
  const MotionPlanner pole_planner(pole);
  Configuration turned = pole.base().start;
  turned[0] += 0.8;
  const Trajectory pole_move = Trajectory::throughWaypoints({pole.base().start, turned}, pole.maxVelocity(), pole.maxAcceleration());
  EXPECT_EQ(pole_planner.armDuration(pole_move), pole_move.duration());

  const RobotModel rail(UrParams::ur5(), BaseConfig::rail(Vec3(-0.5, -0.6, 0.4), 20.0));
  const MotionPlanner rail_planner(rail);
  const Configuration start = rail.base().start;
  Configuration driven = start;
  driven[0] += 3.0;
  const Trajectory drive = Trajectory::throughWaypoints({start, driven}, rail.maxVelocity(), rail.maxAcceleration());
  EXPECT_GT(drive.duration(), 3.0);  // 3 m at 1 m/s, with ramps
  EXPECT_EQ(rail_planner.armDuration(drive), 0.0);
  Configuration arm_only = start;
  arm_only[1] += 0.8;
  const Trajectory arm_move = Trajectory::throughWaypoints({start, arm_only}, rail.maxVelocity(), rail.maxAcceleration());
  EXPECT_EQ(rail_planner.armDuration(arm_move), arm_move.duration());
  Configuration both = driven;
  both[1] += 0.8;
  const Trajectory both_move = Trajectory::throughWaypoints({start, both, start}, rail.maxVelocity(), rail.maxAcceleration());
  EXPECT_EQ(rail_planner.armDuration(both_move), 2.0 * arm_move.duration());
  EXPECT_GT(both_move.duration(), 2.0 * drive.duration() - 1e-12);
  // A dense path (a straight camera move) keeps its one profile: the arm's share is that
  // profile with the rail held.
  const Trajectory dense = Trajectory::alongPath({start, both}, rail.maxVelocity(), rail.maxAcceleration());
  EXPECT_EQ(rail_planner.armDuration(dense), Trajectory::alongPath({start, arm_only}, rail.maxVelocity(), rail.maxAcceleration()).duration());
}

TEST(MotionPlanner, FailuresAreReportedNotThrown) {
  const RobotModel robot(UrParams::ur5(), BaseConfig::staticPole());
  MotionPlanner planner(robot);
  MotionPlan plan = planner.planToCamera(robot.base().start, poseFromXyzRpy(3.0, 0, 1, 0, 0, 0));
  EXPECT_EQ(plan.failure, PlanFailure::Unreachable);
  Pose nan = Pose::Identity();
  nan.translation().y() = std::nan("");
  plan = planner.planToCamera(robot.base().start, nan);
  EXPECT_EQ(plan.failure, PlanFailure::InvalidInput);
  plan = planner.planToConfiguration(robot.base().start, Configuration::Zero(3));
  EXPECT_EQ(plan.failure, PlanFailure::InvalidInput);
  Configuration outside = robot.base().start;
  outside[1] = 10.0;
  plan = planner.planToConfiguration(robot.base().start, outside);
  EXPECT_EQ(plan.failure, PlanFailure::GoalInCollision);
  EXPECT_EQ(toString(PlanFailure::TimedOut), "timed out");
}

TEST(Trajectory, TrapezoidDurationsAreExact) {
  // One joint moving 2 rad at v = 1 rad/s, a = 1 rad/s²: 1 s up, 1 s cruise, 1 s down = 3 s.
  Configuration a = Configuration::Zero(1);
  Configuration b = Configuration::Constant(1, 2.0);
  const Trajectory t = Trajectory::throughWaypoints({a, b}, Eigen::VectorXd::Ones(1), Eigen::VectorXd::Ones(1));
  EXPECT_NEAR(t.duration(), 3.0, 1e-12);
  EXPECT_NEAR(t.position(1.5)[0], 1.0, 1e-12);
  EXPECT_NEAR(t.velocity(1.5)[0], 1.0, 1e-12);
  // 0.5 rad: a triangle of 2·√0.5 s.
  const Trajectory short_move =
      Trajectory::throughWaypoints({a, Configuration::Constant(1, 0.5)}, Eigen::VectorXd::Ones(1), Eigen::VectorXd::Ones(1));
  EXPECT_NEAR(short_move.duration(), 2.0 * std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(t.jointLength(), 2.0, 1e-12);
}

}  // namespace
}  // namespace fruitcover::robot
