// The ROS side of the facade (C++17): messages keep every field through the plain values, and the
// map cloud has the layout RViz and PCL read.

#include "ros_messages.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <ros/serialization.h>
#include <sensor_msgs/point_cloud2_iterator.h>

namespace fruitcover::ros_nodes {
namespace {

TEST(RosMessages, ImagesCameraInfosAndTransformsRoundTrip) {
  const ros_bridge::ImageMsg image{3, 2, "rgb8", false, 9, std::vector<std::uint8_t>(18, 7)};
  const ros_bridge::ImageMsg back = fromRos(toRos(image));
  EXPECT_EQ(back.width, 3U);
  EXPECT_EQ(back.encoding, "rgb8");
  EXPECT_EQ(back.step, 9U);
  EXPECT_EQ(back.data, image.data);
  ros_bridge::CameraInfoMsg info;
  info.width = 640;
  info.height = 480;
  info.k = {381.36, 0, 320.5, 0, 381.36, 240.5, 0, 0, 1};
  const sensor_msgs::CameraInfo ros_info = toRos(info);
  EXPECT_DOUBLE_EQ(ros_info.P[2], 320.5);  // projection matrix of a rectified camera
  EXPECT_EQ(fromRos(ros_info).k, info.k);
  const ros_bridge::TransformMsg t{{1, 2, 3}, {0, 0, 0.6, 0.8}};
  const ros_bridge::TransformMsg t_back = fromRos(toRos(t));
  EXPECT_EQ(t_back.translation, t.translation);
  EXPECT_EQ(t_back.rotation_xyzw, t.rotation_xyzw);
}

TEST(RosMessages, TrajectoriesKeepTheirTimingAndSerialise) {
  ros_bridge::JointTrajectoryMsg trajectory{{"a", "b"}, {{{0, 0}, {0, 0}, 0.0}, {{1, -1}, {0, 0}, 2.5}}};
  const trajectory_msgs::JointTrajectory ros_trajectory = toRos(trajectory);
  ASSERT_EQ(ros_trajectory.points.size(), 2U);
  EXPECT_DOUBLE_EQ(ros_trajectory.points[1].time_from_start.toSec(), 2.5);
  EXPECT_EQ(ros_trajectory.points[1].positions[1], -1.0);
  // What goes on the wire comes back the same (the TCPROS/rosbag serialisation).
  std::vector<std::uint8_t> buffer(ros::serialization::serializationLength(ros_trajectory));
  ros::serialization::OStream out(buffer.data(), static_cast<std::uint32_t>(buffer.size()));
  ros::serialization::serialize(out, ros_trajectory);
  trajectory_msgs::JointTrajectory read;
  ros::serialization::IStream in(buffer.data(), static_cast<std::uint32_t>(buffer.size()));
  ros::serialization::deserialize(in, read);
  EXPECT_EQ(read.joint_names, trajectory.joint_names);
  EXPECT_DOUBLE_EQ(read.points[1].time_from_start.toSec(), 2.5);
}

TEST(RosMessages, TheMapCloudHasRvizsLayout) {
  const std::vector<ros_bridge::MapPointMsg> cloud{{0.5f, 0.0f, 0.25f, 220, 30, 40, 1, 7}, {0.6f, 0.1f, 0.3f, 160, 160, 160, 0, 0}};
  const sensor_msgs::PointCloud2 ros_cloud = toRos(cloud, "world");
  EXPECT_EQ(ros_cloud.header.frame_id, "world");
  EXPECT_EQ(ros_cloud.width, 2U);
  EXPECT_EQ(ros_cloud.height, 1U);
  ASSERT_EQ(ros_cloud.fields.size(), 6U);
  EXPECT_EQ(ros_cloud.fields[3].name, "rgb");
  sensor_msgs::PointCloud2ConstIterator<float> x(ros_cloud, "x");
  sensor_msgs::PointCloud2ConstIterator<std::uint8_t> rgb(ros_cloud, "rgb");
  sensor_msgs::PointCloud2ConstIterator<std::uint8_t> roi(ros_cloud, "roi");
  sensor_msgs::PointCloud2ConstIterator<std::int32_t> instance(ros_cloud, "instance");
  EXPECT_FLOAT_EQ(x[2], 0.25f);
  EXPECT_EQ(rgb[0], 40);  // blue first
  EXPECT_EQ(rgb[2], 220);
  EXPECT_EQ(*roi, 1);
  EXPECT_EQ(*instance, 7);
  ++x, ++roi, ++instance;
  EXPECT_FLOAT_EQ(x[1], 0.1f);
  EXPECT_EQ(*roi, 0);
  EXPECT_EQ(*instance, 0);
}

// A camera's organized cloud (x, y, z, packed rgb as the RealSense driver writes it).
sensor_msgs::PointCloud2 organizedCloud(std::uint32_t width, std::uint32_t height) {
  sensor_msgs::PointCloud2 cloud;
  cloud.width = width;
  cloud.height = height;
  sensor_msgs::PointCloud2Modifier modifier(cloud);
  modifier.setPointCloud2FieldsByString(2, "xyz", "rgb");
  modifier.resize(static_cast<std::size_t>(width) * height);
  cloud.width = width;  // resize() makes it one row
  cloud.height = height;
  cloud.row_step = width * cloud.point_step;
  sensor_msgs::PointCloud2Iterator<float> z(cloud, "z");
  sensor_msgs::PointCloud2Iterator<std::uint8_t> rgb(cloud, "rgb");
  for (std::uint32_t i = 0; i < width * height; ++i, ++z, ++rgb) {
    *z = i == 1 ? std::numeric_limits<float>::quiet_NaN() : 0.5f + 0.1f * static_cast<float>(i);
    rgb[0] = 10;   // b
    rgb[1] = 20;   // g
    rgb[2] = static_cast<std::uint8_t>(200 + i);  // r
  }
  return cloud;
}

TEST(RosMessages, AnOrganizedCloudBecomesTheColourAndDepthImages) {
  ros_bridge::CameraInfoMsg info;
  info.width = 3;
  info.height = 2;
  info.k = {2, 0, 1, 0, 2, 1, 0, 0, 1};
  const ros_bridge::RgbdMsg frame = rgbdFromCloud(organizedCloud(3, 2), info, "/cloud");
  ASSERT_EQ(frame.color.encoding, "bgr8");
  ASSERT_EQ(frame.depth.encoding, "32FC1");
  ASSERT_EQ(frame.color.data.size(), 18U);
  for (std::uint32_t i = 0; i < 6; ++i) {
    EXPECT_EQ(frame.color.data[3 * i], 10);
    EXPECT_EQ(frame.color.data[3 * i + 1], 20);
    EXPECT_EQ(frame.color.data[3 * i + 2], 200 + i);
    float depth = 0.0f;
    std::memcpy(&depth, frame.depth.data.data() + 4 * i, 4);
    if (i == 1) {
      EXPECT_TRUE(std::isnan(depth));  // no return stays no return
    } else {
      EXPECT_EQ(depth, 0.5f + 0.1f * static_cast<float>(i));
    }
  }
  EXPECT_EQ(frame.info.k[0], 2.0);

  sensor_msgs::PointCloud2 flat = organizedCloud(6, 1);
  info.width = 6;
  info.height = 1;
  try {
    rgbdFromCloud(flat, info, "/cloud");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("organized"), std::string::npos) << e.what();
  }
  info.width = 4;
  info.height = 2;
  EXPECT_THROW(rgbdFromCloud(organizedCloud(3, 2), info, "/cloud"), std::runtime_error);  // another size
}

}  // namespace
}  // namespace fruitcover::ros_nodes
