#pragma once
/// @file
/// ROS 1 messages to and from the bridge's plain values (C++17: the ROS side of the facade).

#include "fruitcover/ros_bridge/messages.hpp"
#include "fruitcover/ros_bridge/node_params.hpp"

#include <geometry_msgs/Transform.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <trajectory_msgs/JointTrajectory.h>

#include <string>
#include <vector>

#include <ros/node_handle.h>

namespace fruitcover::ros_nodes {

/// Every private parameter set on the server for the node of `private_nh` (names relative to the
/// node's namespace), for ros_bridge's declared readers: bool, int, double, string or a list of
/// strings; ros_bridge::ParamError naming the parameter for any other type.
ros_bridge::ParamList privateParams(const ros::NodeHandle& private_nh);

/// Writes `text` to `path` through a temporary file and a rename, so that a reader (the planner
/// waiting for the simulator's configuration, a user) never sees half of it; std::runtime_error
/// naming the file otherwise.
void writeTextAtomic(const std::string& path, const std::string& text);

ros_bridge::ImageMsg fromRos(const sensor_msgs::Image& image);
ros_bridge::CameraInfoMsg fromRos(const sensor_msgs::CameraInfo& info);
ros_bridge::TransformMsg fromRos(const geometry_msgs::Transform& transform);

sensor_msgs::Image toRos(const ros_bridge::ImageMsg& image);
sensor_msgs::CameraInfo toRos(const ros_bridge::CameraInfoMsg& info);
geometry_msgs::Transform toRos(const ros_bridge::TransformMsg& transform);
/// The trajectory with its header left for the caller (stamp 0 starts it on arrival).
trajectory_msgs::JointTrajectory toRos(const ros_bridge::JointTrajectoryMsg& trajectory);
/// The map cloud as PointCloud2 with fields x, y, z (float32), rgb (packed float32, as RViz
/// reads it), roi (uint8) and instance (int32); unordered (height 1), dense.
sensor_msgs::PointCloud2 toRos(const std::vector<ros_bridge::MapPointMsg>& cloud, const std::string& frame_id);

/// An organized RGB-D camera cloud (fields x, y, z as float32 in the camera's optical frame and a
/// packed `rgb` or `rgba`, one point per pixel) as the colour and depth images of an observation
/// with the configured intrinsics `info` (the pose is left to the caller). std::runtime_error
/// naming the field on a cloud of another size, unorganized or without those fields.
ros_bridge::RgbdMsg rgbdFromCloud(const sensor_msgs::PointCloud2& cloud, const ros_bridge::CameraInfoMsg& info,
                                  const std::string& topic);

}  // namespace fruitcover::ros_nodes
