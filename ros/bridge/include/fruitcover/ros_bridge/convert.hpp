#pragma once
/// @file
/// Conversions between the ROS messages (messages.hpp) and fruitcover's own types: RGB-D frames in
/// the camera body frame, joint trajectories, the map as a cloud. Every message a robot sends is
/// checked; errors are InputError naming `what` (the topic) and the field.

#include "fruitcover/core/geometry.hpp"
#include "fruitcover/fruits/fruit_map.hpp"
#include "fruitcover/map/roi_map.hpp"
#include "fruitcover/robot/motion_planner.hpp"
#include "fruitcover/robot/robot_model.hpp"
#include "fruitcover/ros_bridge/messages.hpp"
#include "fruitcover/sensor/camera.hpp"
#include "fruitcover/sensor/frame.hpp"

#include <string>
#include <vector>

namespace fruitcover::ros_bridge {

/// The pose a transform message holds (its quaternion normalised; a zero quaternion is an error).
Pose poseFrom(const TransformMsg& transform, const std::string& what);
TransformMsg transformFrom(const Pose& pose);

/// fruitcover's camera body frame (x forward, y left, z up) in the camera's optical frame
/// (z forward, x right, y down): world_from_body = world_from_optical · opticalFromBody().
Pose opticalFromBody();

/// Intrinsics from a camera info (K; depth range from `depth_range`, which the message lacks).
sensor::CameraIntrinsics intrinsicsFrom(const CameraInfoMsg& info, const sensor::CameraIntrinsics& depth_range,
                                        const std::string& what);
CameraInfoMsg cameraInfoFrom(const sensor::CameraIntrinsics& intrinsics);

/// An RGB-D frame from registered colour and depth images: colour rgb8/bgr8/rgba8/bgra8, depth
/// 32FC1 in metres or 16UC1 in millimetres (0 and non-finite values are no return), both of the
/// camera info's size; the pose converted from the optical frame to the body frame.
sensor::RgbdFrame rgbdFrameFrom(const RgbdMsg& message, const sensor::CameraIntrinsics& depth_range, const std::string& what);
/// A colour image (rgb8, bgr8, rgba8, bgra8) as CV_8UC3 BGR; errors name `what` and `field`.
cv::Mat bgrImageFrom(const ImageMsg& image, const std::string& what, const std::string& field);
/// A colour image (CV_8UC3 BGR) as bgr8, a depth image (CV_32FC1, m) as 32FC1.
ImageMsg colorImageFrom(const cv::Mat& bgr);
ImageMsg depthImageFrom(const cv::Mat& depth);
/// The message an RGB-D camera at `frame`'s pose would send (what the simulator node publishes).
RgbdMsg rgbdMessageFrom(const sensor::RgbdFrame& frame);

/// The joint names ur_robot_driver's controllers take, after the gantry's axes when it has them.
std::vector<std::string> defaultJointNames(const robot::RobotModel& model);
/// A trajectory sampled every `period` seconds (and at its end), with positions and velocities:
/// a joint trajectory controller's splines through dense samples keep the planned profile, so
/// the arm stays within the limits the planner used.
JointTrajectoryMsg trajectoryMessageFrom(const robot::Trajectory& trajectory, const std::vector<std::string>& joint_names,
                                         double period);
/// The configuration in `positions` ordered by `names` as `joint_names` orders the robot's joints;
/// InputError when one is missing.
robot::Configuration configurationFrom(const std::vector<std::string>& names, const std::vector<double>& positions,
                                       const std::vector<std::string>& joint_names, const std::string& what);

/// The map's occupied voxels with their ROI flag and fruit instance, ROI red and others grey.
std::vector<MapPointMsg> mapCloudFrom(const fruits::FruitMap& map, const std::vector<fruits::FruitInstance>& fruits);

}  // namespace fruitcover::ros_bridge
