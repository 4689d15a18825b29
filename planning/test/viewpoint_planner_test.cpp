#include "fruitcover/core/error.hpp"
#include "fruitcover/planning/viewpoint_planner.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/scene/scene.hpp"
#include "test_scenes.hpp"

#include <gtest/gtest.h>

namespace fruitcover::planning {
namespace {

// A robot that goes wherever it is sent inside a box (the selection logic is under test here;
// the simulated arm with real planning is tested in sim/).
class TeleportRobot : public RobotInterface {
 public:
  explicit TeleportRobot(const Pose& start) : camera_(start) {}
  Pose cameraPose() const override { return camera_; }
  bool inWorkspace(const Vec3& p) const override { return box_.contains(p); }
  bool reachable(const Pose&) const override { return true; }
  MotionResult moveTo(const Pose& pose) override { return go(pose); }
  MotionResult moveStraight(const Pose& pose) override {
    ++straight_moves;
    return go(pose);
  }
  void updateObstacles(const map::RoiMap&) override { ++obstacle_updates; }
  int straight_moves = 0;
  int obstacle_updates = 0;

 private:
  MotionResult go(const Pose& pose) {
    const double d = (pose.translation() - camera_.translation()).norm();
    camera_ = pose;
    return {true, "", d, d, 0.0};
  }
  Pose camera_;
  Aabb box_{Vec3(-0.5, -0.6, 0.5), Vec3(1.2, 0.6, 1.6)};
};

// Renders what the robot's camera sees, with the array.
class RenderingCameras : public ObservationSource {
 public:
  RenderingCameras(const sensor::Renderer& renderer, const RobotInterface& robot) : renderer_(renderer), robot_(robot) {}
  Observation observe() override {
    const Pose pose = robot_.cameraPose();
    return {renderer_.renderRgbd(pose), renderer_.renderArray(pose)};
  }

 private:
  const sensor::Renderer& renderer_;
  const RobotInterface& robot_;
};

scene::Scene occludedFruit() { return testing::fruitScene(true); }

PlannerParams paramsFor(PlannerKind kind) {
  PlannerParams p;
  p.kind = kind;
  p.global.sampling_region = Aabb{Vec3(0.25, -0.2, 0.8), Vec3(0.6, 0.2, 1.2)};
  return p;
}

const Pose kStart = lookAtPose(Vec3(0.0, 0.0, 1.0), Vec3(0.4, 0.0, 1.0));

TEST(ViewpointPlanner, CombinedMovesToSeeThenPlansGlobally) {
  const scene::Scene s = occludedFruit();
  const sensor::Renderer renderer(s, scene::extractGroundTruth(s));
  TeleportRobot robot(kStart);
  RenderingCameras cameras(renderer, robot);
  ViewpointPlanner planner(paramsFor(PlannerKind::Combined), sensor::CameraIntrinsics::paperCamera(),
                           sensor::CameraArray::paperLayout(), 1);
  planner.start(robot, cameras);
  const PlannerStep first = planner.step(robot, cameras);
  ASSERT_TRUE(first.moved) << first.message;
  EXPECT_EQ(first.kind, ViewpointKind::MoveToSee);
  EXPECT_GT(first.m2s_delta, 0.5);
  EXPECT_LT(first.camera.translation().y(), 0.0);  // away from the board
  EXPECT_EQ(robot.straight_moves, 1);
  // At most max_moves 3DMTS steps in a row, then a global step.
  int run = 1;
  bool global_seen = false;
  for (int i = 0; i < 6 && !global_seen; ++i) {
    const PlannerStep next = planner.step(robot, cameras);
    if (next.kind == ViewpointKind::MoveToSee && next.moved) {
      ++run;
      EXPECT_LE(run, 3);
    } else {
      global_seen = true;
    }
  }
  EXPECT_TRUE(global_seen);
  EXPECT_GE(robot.obstacle_updates, 2);
}

TEST(ViewpointPlanner, GlobalAndRandomNeverMoveToSee) {
  const scene::Scene s = occludedFruit();
  const sensor::Renderer renderer(s, scene::extractGroundTruth(s));
  for (const PlannerKind kind : {PlannerKind::Global, PlannerKind::Random}) {
    TeleportRobot robot(kStart);
    RenderingCameras cameras(renderer, robot);
    ViewpointPlanner planner(paramsFor(kind), sensor::CameraIntrinsics::paperCamera(),
                             sensor::CameraArray::paperLayout(), 2);
    planner.start(robot, cameras);
    for (int i = 0; i < 2; ++i) {
      const PlannerStep step = planner.step(robot, cameras);
      ASSERT_TRUE(step.moved) << toString(kind) << ": " << step.message;
      EXPECT_NE(step.kind, ViewpointKind::MoveToSee);
      if (kind == PlannerKind::Random) {
        EXPECT_EQ(step.kind, ViewpointKind::Random);
      }
    }
    EXPECT_EQ(robot.straight_moves, 0) << toString(kind);
  }
}

TEST(ViewpointPlanner, NamesAreChecked) {
  EXPECT_EQ(parsePlannerKind("m2s", "--planner"), PlannerKind::MoveToSee);
  EXPECT_EQ(toString(parsePlannerKind("combined", "--planner")), "combined");
  EXPECT_THROW(parsePlannerKind("greedy", "--planner"), InputError);
}

}  // namespace
}  // namespace fruitcover::planning
