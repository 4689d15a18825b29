#include "fruitcover/ros_nodes/rgbd_bag.hpp"

#include "ros_messages.hpp"

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <std_msgs/String.h>
#include <tf2/buffer_core.h>
#include <tf2/exceptions.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <memory>
#include <optional>
#include <stdexcept>

namespace fruitcover::ros_nodes {
namespace {

std::unique_ptr<rosbag::Bag> openBag(const std::string& path) {
  auto bag = std::make_unique<rosbag::Bag>();
  try {
    bag->open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throw BagError(path + ": not a readable rosbag (" + e.what() + ")");
  }
  return bag;
}

std::string topicList(const rosbag::Bag& bag) {
  std::string out;
  for (const std::string& entry : bagTopics(bag.getFileName())) out += (out.empty() ? "" : ", ") + entry;
  return out.empty() ? "none" : out;
}

// Every transform of the bag's /tf and /tf_static, kept for the whole bag (tf's default cache
// holds only 10 s).
std::unique_ptr<tf2::BufferCore> bagTransforms(const rosbag::Bag& bag) {
  rosbag::View everything(bag);
  const double span = everything.size() == 0 ? 1.0 : (everything.getEndTime() - everything.getBeginTime()).toSec();
  auto buffer = std::make_unique<tf2::BufferCore>(ros::Duration(span + 60.0));
  rosbag::View tf_view(bag, rosbag::TopicQuery(std::vector<std::string>{"/tf", "/tf_static"}));
  for (const rosbag::MessageInstance& m : tf_view) {
    const tf2_msgs::TFMessage::ConstPtr message = m.instantiate<tf2_msgs::TFMessage>();
    if (!message) continue;
    for (const geometry_msgs::TransformStamped& t : message->transforms) {
      buffer->setTransform(t, "bag", m.getTopic() == "/tf_static");
    }
  }
  return buffer;
}

void requireTopic(const rosbag::Bag& bag, const std::string& topic, const std::string& type) {
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  if (view.size() == 0) {
    throw BagError(bag.getFileName() + ": topic " + topic + ": no messages (" + type +
                             " expected); the bag has: " + topicList(bag));
  }
  for (const rosbag::ConnectionInfo* connection : view.getConnections()) {
    if (connection->datatype != type) {
      throw BagError(bag.getFileName() + ": topic " + topic + ": " + connection->datatype + ", expected " + type);
    }
  }
}

double skew(const ros::Time& a, const ros::Time& b) { return std::abs((a - b).toSec()); }

}  // namespace

std::vector<std::string> bagTopics(const std::string& path) {
  const std::unique_ptr<rosbag::Bag> bag = openBag(path);
  rosbag::View view(*bag);
  std::vector<std::string> out;
  for (const rosbag::ConnectionInfo* connection : view.getConnections()) {
    const std::string entry = connection->topic + " (" + connection->datatype + ")";
    if (std::find(out.begin(), out.end(), entry) == out.end()) out.push_back(entry);
  }
  return out;
}

std::string readBagString(const std::string& path, const std::string& topic) {
  const std::unique_ptr<rosbag::Bag> bag = openBag(path);
  rosbag::View view(*bag, rosbag::TopicQuery(topic));
  for (const rosbag::MessageInstance& m : view) {
    if (const std_msgs::String::ConstPtr text = m.instantiate<std_msgs::String>()) return text->data;
  }
  return "";
}

namespace {

RgbdBagSummary readFrames(const std::string& path, const RgbdBagTopics& topics,
                          const std::function<void(const ros_bridge::RgbdMsg&, double)>& visit) {
  const std::unique_ptr<rosbag::Bag> bag = openBag(path);
  requireTopic(*bag, topics.color, "sensor_msgs/Image");
  requireTopic(*bag, topics.depth, "sensor_msgs/Image");
  requireTopic(*bag, topics.info, "sensor_msgs/CameraInfo");
  const std::unique_ptr<tf2::BufferCore> transforms = bagTransforms(*bag);

  // Colour images wait for their depth image and camera info (a few may come later in the bag);
  // one is matched or given up once a depth image more than a second newer has been read.
  std::deque<sensor_msgs::Image::ConstPtr> colors, depths;
  std::deque<sensor_msgs::CameraInfo::ConstPtr> infos;
  RgbdBagSummary summary;
  std::optional<ros::Time> last_used;
  const auto match = [&](bool flush) {
    while (!colors.empty()) {
      const sensor_msgs::Image::ConstPtr color = colors.front();
      const auto near = [&](const auto& m) { return skew(m->header.stamp, color->header.stamp) <= topics.max_skew_s; };
      const auto depth = std::find_if(depths.begin(), depths.end(), near);
      const auto info = std::find_if(infos.begin(), infos.end(), near);
      if (depth == depths.end() || info == infos.end()) {
        const bool hopeless = flush || (!depths.empty() && (depths.back()->header.stamp - color->header.stamp).toSec() > 1.0);
        if (!hopeless) return;
        ++summary.unmatched;
        colors.pop_front();
        continue;
      }
      const ros::Time stamp = color->header.stamp;
      colors.pop_front();
      if (last_used && (stamp - *last_used).toSec() < topics.min_interval_s) {
        ++summary.thinned;
        continue;
      }
      ros_bridge::RgbdMsg frame;
      try {
        frame.world_from_optical =
            fromRos(transforms->lookupTransform(topics.world_frame, color->header.frame_id, stamp).transform);
      } catch (const tf2::TransformException&) {
        ++summary.no_tf;
        continue;
      }
      frame.color = fromRos(*color);
      frame.depth = fromRos(**depth);
      frame.info = fromRos(**info);
      visit(frame, stamp.toSec());
      last_used = stamp;
      ++summary.frames;
      // Older depth images and infos can match nothing newer.
      while (!depths.empty() && depths.front()->header.stamp < stamp) depths.pop_front();
      while (infos.size() > 1 && infos.front()->header.stamp < stamp) infos.pop_front();
    }
  };
  rosbag::View view(*bag, rosbag::TopicQuery(std::vector<std::string>{topics.color, topics.depth, topics.info}));
  for (const rosbag::MessageInstance& m : view) {
    if (m.getTopic() == topics.info) {
      infos.push_back(m.instantiate<sensor_msgs::CameraInfo>());
      if (infos.size() > 64) infos.pop_front();
    } else if (m.getTopic() == topics.depth) {
      depths.push_back(m.instantiate<sensor_msgs::Image>());
      if (depths.size() > 64) depths.pop_front();
    }
    // A topic may be both colour and depth in a misconfigured call; colour is read in any case.
    if (m.getTopic() == topics.color) colors.push_back(m.instantiate<sensor_msgs::Image>());
    match(false);
  }
  match(true);
  return summary;
}

}  // namespace

RgbdBagSummary readRgbdBag(const std::string& path, const RgbdBagTopics& topics,
                           const std::function<void(const ros_bridge::RgbdMsg&, double)>& visit) {
  try {
    return readFrames(path, topics, visit);
  } catch (const rosbag::BagException& e) {
    // rosbag reads chunks as it goes: a bag cut in the middle (or corrupted) fails there.
    throw BagError(path + ": cannot read the bag (cut or corrupt?): " + e.what());
  } catch (const ros::Exception& e) {
    throw BagError(path + ": cannot read a message of the bag (cut or corrupt?): " + e.what());
  }
}

}  // namespace fruitcover::ros_nodes
