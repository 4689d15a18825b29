// The simulator as a robot: it starts at the base's start joints, follows a received trajectory in
// time through its points, refuses trajectories that do not fit its joints, and renders at its
// current joints with tf that matches them.

#include "fruitcover/core/error.hpp"
#include "fruitcover/robot/robot_model.hpp"
#include "fruitcover/ros_bridge/convert.hpp"
#include "fruitcover/ros_bridge/simulated_cell.hpp"

#include <gtest/gtest.h>

namespace fruitcover::ros_bridge {
namespace {

TEST(SimulatedCell, FollowsATrajectoryInTimeAndRendersWhereItIs) {
  SimulatedCell cell(CellOptions{});  // paper-1, static pole
  const robot::RobotModel model(robot::UrParams::ur5(), robot::BaseConfig::staticPole());
  const JointStateMsg start = cell.jointState();
  ASSERT_EQ(start.names, defaultJointNames(model));
  for (std::size_t j = 0; j < 6; ++j) EXPECT_DOUBLE_EQ(start.positions[j], model.base().start[static_cast<Eigen::Index>(j)]);

  JointTrajectoryMsg trajectory;
  trajectory.joint_names = start.names;
  std::vector<double> goal = start.positions;
  goal[0] += 0.4;
  trajectory.points = {{start.positions, {}, 0.0}, {goal, {}, 2.0}};
  cell.execute(trajectory, 10.0);
  EXPECT_TRUE(cell.moving());
  cell.advance(11.0);  // half way in time: Hermite with zero end velocities is half way in position
  EXPECT_NEAR(cell.jointState().positions[0], start.positions[0] + 0.2, 1e-12);
  cell.advance(12.5);
  EXPECT_FALSE(cell.moving());
  EXPECT_DOUBLE_EQ(cell.jointState().positions[0], goal[0]);

  const RgbdMsg rgbd = cell.renderRgbd();
  const sensor::RgbdFrame frame = rgbdFrameFrom(rgbd, sensor::CameraIntrinsics::paperCamera(), "rgbd");
  robot::Configuration q(6);
  for (std::size_t j = 0; j < 6; ++j) q[static_cast<Eigen::Index>(j)] = goal[j];
  EXPECT_TRUE(frame.camera_pose.isApprox(model.cameraPose(q), 1e-12));
  EXPECT_TRUE(poseFrom(cell.worldFromOptical(), "tf").isApprox(frame.camera_pose * opticalFromBody().inverse(), 1e-12));
  EXPECT_EQ(cell.renderArray().color[4].width, 640U);
  EXPECT_NE(cell.configurationYaml().find("sampling_region"), std::string::npos);
}

TEST(SimulatedCell, RefusesTrajectoriesThatDoNotFitAndStaysWhereItIs) {
  SimulatedCell cell(CellOptions{});
  const JointStateMsg start = cell.jointState();
  const auto refused = [&](const JointTrajectoryMsg& t) {
    try {
      cell.execute(t, 0.0);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  JointTrajectoryMsg t{start.names, {{start.positions, {}, 0.0}, {start.positions, {}, 1.0}}};
  JointTrajectoryMsg missing = t;
  missing.joint_names[2] = "knee_joint";
  EXPECT_NE(refused(missing).find("no 'elbow_joint'"), std::string::npos);
  JointTrajectoryMsg backwards = t;
  backwards.points[1].time_from_start = 0.0;
  EXPECT_NE(refused(backwards).find("points[1].time_from_start"), std::string::npos);
  JointTrajectoryMsg short_point = t;
  short_point.points[1].positions.pop_back();
  EXPECT_NE(refused(short_point).find("points[1].positions: 5 values for 6 joints"), std::string::npos);
  EXPECT_FALSE(cell.moving());
  EXPECT_EQ(cell.jointState().positions, start.positions);
  EXPECT_THROW(SimulatedCell(CellOptions{"", {"scene.scenario=nowhere"}}), InputError);
  // Every check a trial makes (run --check's), not only the configuration's own: a rail far away.
  try {
    SimulatedCell far(CellOptions{"", {"scene.scenario=row-12", "robot.rail_start=[0, 1000, 0.1]"}});
    ADD_FAILURE() << "a rail 1 km from the plants was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("robot.rail_start: the rail passes"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fruitcover::ros_bridge
