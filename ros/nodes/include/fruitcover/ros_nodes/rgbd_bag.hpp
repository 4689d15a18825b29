#pragma once
/// @file
/// RGB-D observations read back from a rosbag: what `fruitcover map --bag` builds a map from. A
/// bag recorded by `fruitcover_ros_planner` holds exactly the frames the planner integrated (on
/// its `observation/*` topics, with the camera pose it used on /tf); a bag recorded on a robot
/// with `rosbag record` holds the camera's topics and the robot's whole tf tree. C++17-clean and
/// free of ROS headers, so that the C++20 command line can include it.

#include "fruitcover/ros_bridge/messages.hpp"

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace fruitcover::ros_nodes {

/// Which topics and frames make an observation.
struct RgbdBagTopics {
  std::string color = "/fruitcover_planner/observation/color";
  std::string depth = "/fruitcover_planner/observation/depth";
  std::string info = "/fruitcover_planner/observation/camera_info";
  std::string world_frame = "world";
  /// Colour, depth and camera info whose header stamps are this close (s) belong together.
  double max_skew_s = 0.005;
  /// Frames closer in time than this (s) to the last one used are skipped (0 = use every frame).
  double min_interval_s = 0.0;
};

/// What reading a bag found.
struct RgbdBagSummary {
  std::size_t frames = 0;     ///< observations handed to the visitor
  std::size_t no_tf = 0;      ///< matched frames without a camera pose in the bag's tf
  std::size_t unmatched = 0;  ///< colour images with no depth or camera info within max_skew_s
  std::size_t thinned = 0;    ///< frames skipped by min_interval_s
};

/// A bag the reader cannot use: not a bag, cut or corrupt, or without a topic it needs. The
/// message names the file (and the topic, listing the bag's topics). Bad input, not a bug: the
/// program exits 2 on it.
struct BagError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Calls `visit` with each observation in time order (its `world_from_optical` from the bag's
/// /tf and /tf_static at the image's stamp). BagError on a bag that cannot be read (also one cut
/// in the middle) or lacks a topic; what `visit` throws passes through.
RgbdBagSummary readRgbdBag(const std::string& path, const RgbdBagTopics& topics,
                           const std::function<void(const ros_bridge::RgbdMsg&, double stamp_s)>& visit);

/// The first std_msgs/String on `topic` ("" when the bag has none): the planner records its
/// configuration on `/fruitcover_planner/configuration`.
std::string readBagString(const std::string& path, const std::string& topic);

/// The bag's topics with their message types, one "topic (type)" per entry.
std::vector<std::string> bagTopics(const std::string& path);

}  // namespace fruitcover::ros_nodes
