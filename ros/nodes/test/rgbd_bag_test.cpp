// The rosbag reader behind `fruitcover map --bag`: observations are colour, depth and camera info
// matched by stamp, posed by the bag's tf at that stamp; what cannot be matched or posed is counted.

#include "fruitcover/ros_nodes/rgbd_bag.hpp"

#include <geometry_msgs/TransformStamped.h>
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>
#include <iterator>
#include <string>
#include <vector>

namespace fruitcover::ros_nodes {
namespace {

std::string temporaryPath(const std::string& name) { return ::testing::TempDir() + "fruitcover_rgbd_bag_" + name; }

sensor_msgs::Image image(double stamp, const std::string& encoding) {
  sensor_msgs::Image m;
  m.header.stamp = ros::Time(stamp);
  m.header.frame_id = "cam";
  m.width = 4;
  m.height = 2;
  m.encoding = encoding;
  m.step = encoding == "bgr8" ? 12 : 16;
  m.data.assign(m.step * m.height, 7);
  return m;
}

sensor_msgs::CameraInfo info(double stamp) {
  sensor_msgs::CameraInfo m;
  m.header.stamp = ros::Time(stamp);
  m.header.frame_id = "cam";
  m.width = 4;
  m.height = 2;
  m.K = {2, 0, 2, 0, 2, 1, 0, 0, 1};
  return m;
}

// The camera at x = t (m) in "world" at t = 1, 2, 3 s.
void writeTf(rosbag::Bag& bag) {
  for (const double t : {1.0, 2.0, 3.0}) {
    tf2_msgs::TFMessage tf;
    geometry_msgs::TransformStamped transform;
    transform.header.stamp = ros::Time(t);
    transform.header.frame_id = "world";
    transform.child_frame_id = "cam";
    transform.transform.translation.x = t;
    transform.transform.rotation.w = 1.0;
    tf.transforms.push_back(transform);
    bag.write("/tf", ros::Time(t), tf);
  }
}

void writeFrame(rosbag::Bag& bag, double stamp, bool with_depth) {
  bag.write("/c", ros::Time(stamp), image(stamp, "bgr8"));
  if (with_depth) bag.write("/d", ros::Time(stamp), image(stamp, "32FC1"));
  bag.write("/i", ros::Time(stamp), info(stamp));
}

RgbdBagTopics testTopics() {
  RgbdBagTopics topics;
  topics.color = "/c";
  topics.depth = "/d";
  topics.info = "/i";
  return topics;
}

TEST(RgbdBag, FramesAreMatchedByStampAndPosedByTheBagsTf) {
  const std::string path = temporaryPath("frames.bag");
  {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    writeTf(bag);
    writeFrame(bag, 1.5, true);
    writeFrame(bag, 2.25, false);  // no depth image: unmatched
    writeFrame(bag, 2.5, true);
    writeFrame(bag, 9.0, true);  // after the last transform: no pose
    std_msgs::String text;
    text.data = "trial: {seed: 4}";
    bag.write("/config", ros::Time(1.0), text);
  }
  std::vector<double> stamps, xs;
  const RgbdBagSummary summary = readRgbdBag(path, testTopics(), [&](const ros_bridge::RgbdMsg& frame, double stamp) {
    stamps.push_back(stamp);
    xs.push_back(frame.world_from_optical.translation[0]);
    EXPECT_EQ(frame.color.encoding, "bgr8");
    EXPECT_EQ(frame.depth.encoding, "32FC1");
    EXPECT_EQ(frame.info.k[0], 2.0);
  });
  EXPECT_EQ(summary.frames, 2U);
  EXPECT_EQ(summary.unmatched, 1U);
  EXPECT_EQ(summary.no_tf, 1U);
  ASSERT_EQ(stamps.size(), 2U);
  EXPECT_DOUBLE_EQ(stamps[0], 1.5);
  EXPECT_DOUBLE_EQ(xs[0], 1.5);  // interpolated between the transforms at 1 s and 2 s
  EXPECT_DOUBLE_EQ(xs[1], 2.5);
  EXPECT_EQ(readBagString(path, "/config"), "trial: {seed: 4}");
  EXPECT_EQ(readBagString(path, "/absent"), "");

  RgbdBagTopics thinned = testTopics();
  thinned.min_interval_s = 2.0;
  const RgbdBagSummary thin = readRgbdBag(path, thinned, [](const ros_bridge::RgbdMsg&, double) {});
  EXPECT_EQ(thin.frames, 1U);
  EXPECT_EQ(thin.thinned, 1U);
  std::remove(path.c_str());
}

TEST(RgbdBag, AMissingTopicOrAFileThatIsNoBagIsNamed) {
  const std::string path = temporaryPath("topics.bag");
  {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    writeTf(bag);
    writeFrame(bag, 1.5, true);
  }
  RgbdBagTopics topics = testTopics();
  topics.depth = "/camera/depth";
  try {
    readRgbdBag(path, topics, [](const ros_bridge::RgbdMsg&, double) {});
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("/camera/depth"), std::string::npos) << message;
    EXPECT_NE(message.find("/d (sensor_msgs/Image)"), std::string::npos) << message;  // what the bag has
  }
  topics = testTopics();
  topics.depth = "/i";  // camera infos where images are expected
  EXPECT_THROW(readRgbdBag(path, topics, [](const ros_bridge::RgbdMsg&, double) {}), std::runtime_error);

  const std::string text = temporaryPath("not_a_bag.bag");
  std::ofstream(text) << "no bag";
  try {
    bagTopics(text);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not a readable rosbag"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
  std::remove(text.c_str());
}

// Issue 35, item 12: an empty, a random and a cut bag ended as "internal error" (exit 1); each is
// a BagError naming the file, which the CLI reports as bad input (exit 2).
TEST(RgbdBag, EmptyRandomAndCutBagsAreBagErrors) {
  const std::string whole = temporaryPath("whole.bag");
  {
    rosbag::Bag bag(whole, rosbag::bagmode::Write);
    writeTf(bag);
    for (int i = 0; i < 20; ++i) writeFrame(bag, 1.0 + 0.05 * i, true);
  }
  std::string bytes;
  {
    std::ifstream in(whole, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  ASSERT_GT(bytes.size(), 4000U);
  std::string random(2000, '\0');
  for (std::size_t i = 0; i < random.size(); ++i) random[i] = static_cast<char>((i * 2654435761U) >> 13U);
  for (const auto& [name, content] : std::vector<std::pair<std::string, std::string>>{
           {"empty.bag", ""}, {"random.bag", random}, {"cut.bag", bytes.substr(0, bytes.size() / 2)},
           {"header-only.bag", bytes.substr(0, 4200)}}) {
    const std::string path = temporaryPath(name);
    std::ofstream(path, std::ios::binary) << content;
    try {
      readRgbdBag(path, testTopics(), [](const ros_bridge::RgbdMsg&, double) {});
      ADD_FAILURE() << name << ": read without an error";
    } catch (const BagError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
    std::remove(path.c_str());
  }
  std::remove(whole.c_str());
}

}  // namespace
}  // namespace fruitcover::ros_nodes
