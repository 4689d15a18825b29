// fruitcover_ros_sim: the simulator as a ROS robot. It loads the same scenes as `fruitcover run`,
// publishes what a UR arm with an RGB-D camera and the 3×3 camera array publishes (joint states,
// tf, colour, registered depth, camera info, array images) at a camera's rates, and executes the
// joint trajectories it receives in time, as ros_control's joint trajectory controller does.
// C++17: ROS 1 message headers do not compile as C++20; it reaches fruitcover through the
// C++17-clean SimulatedCell.

#include "fruitcover/ros_bridge/simulated_cell.hpp"
#include "ros_messages.hpp"

#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/JointState.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <optional>
#include <thread>

namespace fruitcover::ros_nodes {
namespace {

using ros_bridge::SimulatedCell;

// The node's parameters, declared in ros_bridge (node_params.hpp) and read once at start;
// docs/ros.md's table is generated from the same declarations.
using SimParams = ros_bridge::SimNodeParams;

SimParams readParams(const ros::NodeHandle& private_nh) {
  return ros_bridge::readSimNodeParams(private_nh.getNamespace(), privateParams(private_nh));
}

geometry_msgs::TransformStamped stamped(const ros_bridge::TransformMsg& transform, const std::string& parent,
                                        const std::string& child, const ros::Time& stamp) {
  geometry_msgs::TransformStamped out;
  out.header.stamp = stamp;
  out.header.frame_id = parent;
  out.child_frame_id = child;
  out.transform = toRos(transform);
  return out;
}

// What the node publishes, and the images it last rendered (reused while the arm stands still:
// the scene is static, so a new render at rest would give the same picture).
class SimNode {
 public:
  SimNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh, SimParams params)
      : params_(std::move(params)), cell_(ros_bridge::CellOptions{params_.config, params_.overrides}) {
    if (!params_.write_config.empty()) writeTextAtomic(params_.write_config, cell_.configurationYaml());
    if (params_.clock == "sim") clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
    joint_pub_ = nh.advertise<sensor_msgs::JointState>("joint_states", 10);
    color_pub_ = nh.advertise<sensor_msgs::Image>("camera/color/image_raw", 2);
    depth_pub_ = nh.advertise<sensor_msgs::Image>("camera/aligned_depth_to_color/image_raw", 2);
    info_pub_ = nh.advertise<sensor_msgs::CameraInfo>("camera/color/camera_info", 2);
    for (int i = 0; i < 9; ++i) {
      array_pubs_.push_back(nh.advertise<sensor_msgs::Image>("array/camera_" + std::to_string(i) + "/image_raw", 2));
    }
    trajectory_sub_ = nh.subscribe(params_.trajectory_topic, 5, &SimNode::onTrajectory, this);
    (void)private_nh;
  }

  void run() {
    const auto wall_start = std::chrono::steady_clock::now();
    const double tick = 1.0 / params_.joint_state_rate;
    // Wall mode reads the wall clock itself: a /use_sim_time left on the master by an earlier
    // simulated-clock run must not stop its time.
    const double start_time = params_.clock == "sim" ? 1.0 : ros::WallTime::now().toSec();
    sim_time_ = start_time;
    publishClock();
    static_broadcaster_.sendTransform(
        stamped(cell_.worldFromBaseLink(), params_.world_frame, params_.base_frame, ros::Time(sim_time_)));
    ROS_INFO("fruitcover_ros_sim: %zu joints, %s clock, trajectories on %s", cell_.jointNames().size(),
             params_.clock.c_str(), ros::NodeHandle().resolveName(params_.trajectory_topic).c_str());
    double next_rgbd = sim_time_;
    double next_array = sim_time_;
    std::uint64_t ticks = 0;
    while (ros::ok()) {
      ros::spinOnce();
      const bool was_moving = cell_.moving();
      cell_.advance(sim_time_);
      if (was_moving && !cell_.moving()) images_stale_ = array_stale_ = true;  // arrived: a fresh render
      if (cell_.moving()) images_stale_ = array_stale_ = true;
      const ros::Time stamp(sim_time_);
      publishJointsAndTf(stamp);
      if (sim_time_ >= next_rgbd) {
        publishRgbd(stamp);
        next_rgbd += 1.0 / params_.rgbd_rate;
        if (next_rgbd < sim_time_) next_rgbd = sim_time_;  // rendering fell behind: skip frames, never burst
      }
      if (params_.array_rate > 0.0 && sim_time_ >= next_array) {
        publishArray(stamp);
        next_array += 1.0 / params_.array_rate;
        if (next_array < sim_time_) next_array = sim_time_;
      }
      ++ticks;
      if (params_.clock == "sim") {
        // Simulated time advances one tick per iteration, paced at real_time_factor on the wall.
        sim_time_ = start_time + static_cast<double>(ticks) * tick;
        publishClock();
        const auto due = wall_start + std::chrono::duration<double>((sim_time_ - start_time) / params_.real_time_factor);
        std::this_thread::sleep_until(due);
      } else {
        const auto due = wall_start + std::chrono::duration<double>(static_cast<double>(ticks) * tick);
        std::this_thread::sleep_until(due);
        sim_time_ = ros::WallTime::now().toSec();
      }
    }
  }

 private:
  void onTrajectory(const trajectory_msgs::JointTrajectory& message) {
    ros_bridge::JointTrajectoryMsg trajectory;
    trajectory.joint_names = message.joint_names;
    for (const trajectory_msgs::JointTrajectoryPoint& p : message.points) {
      trajectory.points.push_back({p.positions, p.velocities, p.time_from_start.toSec()});
    }
    // ros_control's convention: a zero stamp starts the trajectory now, a stamp in the future then.
    const double start = message.header.stamp.isZero() ? sim_time_ : std::max(sim_time_, message.header.stamp.toSec());
    try {
      cell_.execute(trajectory, start);
      ROS_DEBUG("trajectory of %zu points, %.2f s", trajectory.points.size(),
                trajectory.points.empty() ? 0.0 : trajectory.points.back().time_from_start);
    } catch (const std::exception& e) {
      ROS_ERROR("fruitcover_ros_sim: trajectory refused: %s", e.what());
    }
  }

  void publishClock() {
    if (params_.clock != "sim") return;
    rosgraph_msgs::Clock clock;
    clock.clock = ros::Time(sim_time_);
    clock_pub_.publish(clock);
  }

  void publishJointsAndTf(const ros::Time& stamp) {
    const ros_bridge::JointStateMsg state = cell_.jointState();
    sensor_msgs::JointState joints;
    joints.header.stamp = stamp;
    joints.name = state.names;
    joints.position = state.positions;
    joint_pub_.publish(joints);
    // The array's centre camera is where the RGB-D camera is (the paper's rig), in its own frame.
    const ros_bridge::TransformMsg optical = cell_.baseLinkFromOptical();
    std::vector<geometry_msgs::TransformStamped> transforms;
    transforms.push_back(stamped(optical, params_.base_frame, params_.camera_frame, stamp));
    if (params_.array_rate > 0.0) transforms.push_back(stamped(optical, params_.base_frame, params_.array_frame, stamp));
    broadcaster_.sendTransform(transforms);
  }

  // Nobody listening (the planner subscribes while it observes): nothing rendered or sent, and
  // the next listener gets a fresh render.
  void publishRgbd(const ros::Time& stamp) {
    if (cell_.moving() && !params_.render_while_moving) return;
    if (color_pub_.getNumSubscribers() + depth_pub_.getNumSubscribers() + info_pub_.getNumSubscribers() == 0) return;
    if (images_stale_ || !last_rgbd_) {
      last_rgbd_ = cell_.renderRgbd();
      images_stale_ = false;
    }
    sensor_msgs::Image color = toRos(last_rgbd_->color);
    sensor_msgs::Image depth = toRos(last_rgbd_->depth);
    sensor_msgs::CameraInfo info = toRos(last_rgbd_->info);
    for (std_msgs::Header* header : {&color.header, &depth.header, &info.header}) {
      header->stamp = stamp;
      header->frame_id = params_.camera_frame;
    }
    color_pub_.publish(color);
    depth_pub_.publish(depth);
    info_pub_.publish(info);
  }

  void publishArray(const ros::Time& stamp) {
    if (cell_.moving() && !params_.render_while_moving) return;
    const bool listened = std::any_of(array_pubs_.begin(), array_pubs_.end(),
                                      [](const ros::Publisher& p) { return p.getNumSubscribers() > 0; });
    if (!listened) return;
    if (array_stale_ || !last_array_) {
      last_array_ = cell_.renderArray();
      array_stale_ = false;
    }
    for (std::size_t i = 0; i < array_pubs_.size(); ++i) {
      sensor_msgs::Image image = toRos(last_array_->color[i]);
      image.header.stamp = stamp;
      image.header.frame_id = params_.array_frame;
      array_pubs_[i].publish(image);
    }
  }

  SimParams params_;
  SimulatedCell cell_;
  double sim_time_ = 0.0;
  bool images_stale_ = true;
  bool array_stale_ = true;
  std::optional<ros_bridge::RgbdMsg> last_rgbd_;
  std::optional<ros_bridge::ArrayMsg> last_array_;
  ros::Publisher clock_pub_, joint_pub_, color_pub_, depth_pub_, info_pub_;
  std::vector<ros::Publisher> array_pubs_;
  ros::Subscriber trajectory_sub_;
  tf2_ros::TransformBroadcaster broadcaster_;
  tf2_ros::StaticTransformBroadcaster static_broadcaster_;
};

}  // namespace
}  // namespace fruitcover::ros_nodes

int main(int argc, char** argv) {
  if (argc == 2 && std::string(argv[1]) == "--params-markdown") {
    std::fputs(fruitcover::ros_bridge::simNodeParamsMarkdown().c_str(), stdout);  // docs/ros.md's table
    return 0;
  }
  ros::init(argc, argv, "fruitcover_sim");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try {
    const fruitcover::ros_nodes::SimParams params = fruitcover::ros_nodes::readParams(private_nh);
    // The simulated clock's source keeps wall time itself; nodes started after it follow /clock.
    if (params.clock == "sim") {
      ros::param::set("/use_sim_time", true);
    } else if (bool sim_time = false; ros::param::get("/use_sim_time", sim_time) && sim_time) {
      ROS_WARN("fruitcover_ros_sim: /use_sim_time was left true (an earlier simulated-clock run?); set false for the wall clock");
      ros::param::set("/use_sim_time", false);
    }
    fruitcover::ros_nodes::SimNode node(nh, private_nh, params);
    node.run();
  } catch (const fruitcover::ros_bridge::ParamError& e) {
    ROS_FATAL("fruitcover_ros_sim: %s", e.what());
    std::fprintf(stderr, "fruitcover_ros_sim: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    ROS_FATAL("fruitcover_ros_sim: %s", e.what());
    std::fprintf(stderr, "fruitcover_ros_sim: %s\n", e.what());
    return 1;
  }
  return 0;
}
