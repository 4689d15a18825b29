#include "ros_messages.hpp"

#include <sensor_msgs/point_cloud2_iterator.h>

#include <cstring>

namespace fruitcover::ros_nodes {

ros_bridge::ImageMsg fromRos(const sensor_msgs::Image& image) {
  return {image.width, image.height, image.encoding, image.is_bigendian != 0, image.step, image.data};
}

ros_bridge::CameraInfoMsg fromRos(const sensor_msgs::CameraInfo& info) {
  ros_bridge::CameraInfoMsg out;
  out.width = info.width;
  out.height = info.height;
  for (std::size_t i = 0; i < 9; ++i) out.k[i] = info.K[i];
  return out;
}

ros_bridge::TransformMsg fromRos(const geometry_msgs::Transform& t) {
  return {{t.translation.x, t.translation.y, t.translation.z}, {t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w}};
}

sensor_msgs::Image toRos(const ros_bridge::ImageMsg& image) {
  sensor_msgs::Image out;
  out.width = image.width;
  out.height = image.height;
  out.encoding = image.encoding;
  out.is_bigendian = image.is_bigendian ? 1 : 0;
  out.step = image.step;
  out.data = image.data;
  return out;
}

sensor_msgs::CameraInfo toRos(const ros_bridge::CameraInfoMsg& info) {
  sensor_msgs::CameraInfo out;
  out.width = info.width;
  out.height = info.height;
  out.distortion_model = "plumb_bob";
  out.D.assign(5, 0.0);  // rectified: no distortion
  for (std::size_t i = 0; i < 9; ++i) out.K[i] = info.k[i];
  out.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  out.P = {info.k[0], 0, info.k[2], 0, 0, info.k[4], info.k[5], 0, 0, 0, 1, 0};
  return out;
}

geometry_msgs::Transform toRos(const ros_bridge::TransformMsg& t) {
  geometry_msgs::Transform out;
  out.translation.x = t.translation[0];
  out.translation.y = t.translation[1];
  out.translation.z = t.translation[2];
  out.rotation.x = t.rotation_xyzw[0];
  out.rotation.y = t.rotation_xyzw[1];
  out.rotation.z = t.rotation_xyzw[2];
  out.rotation.w = t.rotation_xyzw[3];
  return out;
}

trajectory_msgs::JointTrajectory toRos(const ros_bridge::JointTrajectoryMsg& trajectory) {
  trajectory_msgs::JointTrajectory out;
  out.joint_names = trajectory.joint_names;
  for (const ros_bridge::TrajectoryPointMsg& p : trajectory.points) {
    trajectory_msgs::JointTrajectoryPoint point;
    point.positions = p.positions;
    point.velocities = p.velocities;
    point.time_from_start = ros::Duration(p.time_from_start);
    out.points.push_back(point);
  }
  return out;
}

sensor_msgs::PointCloud2 toRos(const std::vector<ros_bridge::MapPointMsg>& cloud, const std::string& frame_id) {
  sensor_msgs::PointCloud2 out;
  out.header.frame_id = frame_id;
  sensor_msgs::PointCloud2Modifier modifier(out);
  modifier.setPointCloud2Fields(6, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1, sensor_msgs::PointField::FLOAT32, "z", 1,
                                sensor_msgs::PointField::FLOAT32, "rgb", 1, sensor_msgs::PointField::FLOAT32, "roi", 1,
                                sensor_msgs::PointField::UINT8, "instance", 1, sensor_msgs::PointField::INT32);
  modifier.resize(cloud.size());
  out.is_dense = true;
  sensor_msgs::PointCloud2Iterator<float> x(out, "x");
  sensor_msgs::PointCloud2Iterator<std::uint8_t> rgb(out, "rgb");  // packed b, g, r, 0 (RViz's order)
  sensor_msgs::PointCloud2Iterator<std::uint8_t> roi(out, "roi");
  sensor_msgs::PointCloud2Iterator<std::int32_t> instance(out, "instance");
  for (const ros_bridge::MapPointMsg& p : cloud) {
    x[0] = p.x;
    x[1] = p.y;
    x[2] = p.z;
    rgb[0] = p.b;
    rgb[1] = p.g;
    rgb[2] = p.r;
    rgb[3] = 0;
    *roi = p.roi;
    *instance = p.instance;
    ++x, ++rgb, ++roi, ++instance;
  }
  return out;
}

}  // namespace fruitcover::ros_nodes
