// fruitcover_ros_planner: fruitcover's planners on a ROS 1 robot. It observes through the robot's
// RGB-D camera (colour, registered depth, camera info) and camera array, reads the arm's joint
// states and tf, plans the next view and its collision-free motion exactly as in trials (the
// bridge's PlannerSession), sends the motion as a trajectory_msgs/JointTrajectory to the arm's
// joint trajectory controller and waits for the arm to arrive before it observes again. It
// publishes the map, the fruits, the candidates and the chosen view for RViz, and can record the
// session to a rosbag for `fruitcover map --bag`.
// C++17: ROS 1 message headers do not compile as C++20; fruitcover is reached through the
// C++17-clean session.hpp.

#include "fruitcover/ros_bridge/session.hpp"
#include "ros_messages.hpp"

#include <boost/make_shared.hpp>
#include <geometry_msgs/PoseStamped.h>
#include <message_filters/subscriber.h>
#include <message_filters/sync_policies/approximate_time.h>
#include <message_filters/synchronizer.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <future>
#include <mutex>
#include <optional>
#include <sstream>
#include <sys/stat.h>

namespace fruitcover::ros_nodes {
namespace {

using ros_bridge::ArrayMsg;
using ros_bridge::JointStateMsg;
using ros_bridge::JointTrajectoryMsg;
using ros_bridge::PlannerSession;
using ros_bridge::RgbdMsg;
using ros_bridge::StepMsg;
using SteadyClock = std::chrono::steady_clock;

// The node's parameters (private namespace), declared in ros_bridge (node_params.hpp) and read
// once at start; docs/ros.md's table is generated from the same declarations.
using NodeParams = ros_bridge::PlannerNodeParams;

NodeParams readParams(const ros::NodeHandle& private_nh) {
  return ros_bridge::readPlannerNodeParams(private_nh.getNamespace(), privateParams(private_nh));
}

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  const double position = q * static_cast<double>(values.size() - 1);
  const auto lower = static_cast<std::size_t>(std::floor(position));
  const std::size_t upper = std::min(lower + 1, values.size() - 1);
  return values[lower] + (position - static_cast<double>(lower)) * (values[upper] - values[lower]);
}

// v rotated by the unit quaternion (x, y, z, w).
std::array<double, 3> rotate(const std::array<double, 4>& q, const std::array<double, 3>& v) {
  const std::array<double, 3> u{q[0], q[1], q[2]};
  const auto cross = [](const std::array<double, 3>& a, const std::array<double, 3>& b) {
    return std::array<double, 3>{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  };
  const std::array<double, 3> t = cross(u, v);
  const std::array<double, 3> t2{2 * t[0], 2 * t[1], 2 * t[2]};
  const std::array<double, 3> c = cross(u, t2);
  return {v[0] + q[3] * t2[0] + c[0], v[1] + q[3] * t2[1] + c[1], v[2] + q[3] * t2[2] + c[2]};
}

geometry_msgs::Point point(double x, double y, double z) {
  geometry_msgs::Point p;
  p.x = x;
  p.y = y;
  p.z = z;
  return p;
}

std_msgs::ColorRGBA rgba(float r, float g, float b, float a) {
  std_msgs::ColorRGBA c;
  c.r = r;
  c.g = g;
  c.b = b;
  c.a = a;
  return c;
}

// An arrow along a viewpoint's optical axis (z of the optical frame), 10 cm long.
visualization_msgs::Marker viewArrow(const ros_bridge::TransformMsg& optical, int id, const std::string& ns,
                                     const std_msgs::ColorRGBA& color, double length) {
  visualization_msgs::Marker m;
  m.ns = ns;
  m.id = id;
  m.type = visualization_msgs::Marker::ARROW;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  const std::array<double, 3> axis = rotate(optical.rotation_xyzw, {0.0, 0.0, length});
  const auto& t = optical.translation;
  m.points = {point(t[0], t[1], t[2]), point(t[0] + axis[0], t[1] + axis[1], t[2] + axis[2])};
  m.scale.x = 0.008;
  m.scale.y = 0.016;
  m.scale.z = 0.02;
  m.color = color;
  return m;
}

// One step as the node logs and writes it.
struct StepRecord {
  int index = 0;
  StepMsg step;
  std::optional<double> latency_s;  // observation in → motion out (s), when the step moved
  double wall_s = 0.0;              // the step's wall time
};

class PlannerNode {
 public:
  PlannerNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh, NodeParams params)
      : nh_(nh),
        private_nh_(private_nh),
        params_(std::move(params)),
        tf_buffer_(ros::Duration(120.0)),
        tf_listener_(tf_buffer_),
        color_sub_(nh, "camera/color/image_raw", 2),
        depth_sub_(nh, "camera/aligned_depth_to_color/image_raw", 2),
        info_sub_(nh, "camera/color/camera_info", 2),
        rgbd_sync_(RgbdPolicy(10), color_sub_, depth_sub_, info_sub_) {
    rgbd_sync_.registerCallback(&PlannerNode::onRgbd, this);
    joint_sub_ = nh.subscribe("joint_states", 20, &PlannerNode::onJointState, this);
    if (params_.lazy_subscriptions || !params_.cloud_topic.empty()) unsubscribeRgbd();
    if (!params_.lazy_subscriptions) {
      subscribeRgbd();
      subscribeArray();
    }
    trajectory_pub_ = nh.advertise<trajectory_msgs::JointTrajectory>(params_.trajectory_topic, 2);
    planned_pub_ = private_nh.advertise<trajectory_msgs::JointTrajectory>("planned_trajectory", 2);
    map_pub_ = private_nh.advertise<sensor_msgs::PointCloud2>("map", 1, true);
    markers_pub_ = private_nh.advertise<visualization_msgs::MarkerArray>("markers", 1, true);
    view_pub_ = private_nh.advertise<geometry_msgs::PoseStamped>("view", 1, true);
    step_pub_ = private_nh.advertise<std_msgs::String>("step", 10);
    services_.push_back(private_nh.advertiseService("start", &PlannerNode::onStart, this));
    services_.push_back(private_nh.advertiseService("pause", &PlannerNode::onPause, this));
    services_.push_back(private_nh.advertiseService("step", &PlannerNode::onStepOnce, this));
    services_.push_back(private_nh.advertiseService("reset", &PlannerNode::onReset, this));
    services_.push_back(private_nh.advertiseService("save_map", &PlannerNode::onSaveMap, this));
    running_ = params_.auto_start;
  }

  // The planning loop, on the main thread; callbacks and services run on the spinner's threads.
  int run() {
    ros_bridge::SessionOptions options;
    options.config_file = params_.config;
    options.overrides = params_.overrides;
    options.structure_world = params_.structure_world;
    options.structure_scenario = params_.structure_scenario;
    options.model_paths = params_.model_paths;
    options.trajectory_period = params_.trajectory_period;
    PlannerSession::checkConfiguration(options);  // bad input named before waiting for the robot
    options.world_from_base_link = lookup(params_.world_frame, params_.base_frame, ros::Time(0), 30.0);
    ros_bridge::RobotHooks hooks;
    hooks.execute = [this](const JointTrajectoryMsg& trajectory) { return execute(trajectory); };
    hooks.joint_state = [this]() { return jointState(); };
    hooks.observe = [this]() { return observe(); };
    hooks.observe_array = [this]() { return observeArray(); };
    session_ = std::make_unique<PlannerSession>(options, hooks);
    if (!params_.output_dir.empty()) {
      ::mkdir(params_.output_dir.c_str(), 0755);
      writeTextAtomic(params_.output_dir + "/configuration.yaml", session_->configurationYaml());
    }
    if (!params_.record_bag.empty()) openBag();
    ROS_INFO("fruitcover_ros_planner: %s, trajectories on %s%s", running_ ? "running" : "waiting for ~start",
             nh_.resolveName(params_.trajectory_topic).c_str(), params_.dry_run ? " (dry run: the arm is not commanded)" : "");
    while (ros::ok()) {
      serveRequests();
      if (!running_ && !step_once_) {
        last_observation_.reset();  // a pause is no latency: the next step after it has none
        ros::WallDuration(0.02).sleep();
        continue;
      }
      if (!started_) {
        if (!guarded([this] { session_->start(); })) continue;
        started_ = true;
        publishState(nullptr);
        continue;
      }
      if (session_->finished()) {
        if (!finished_logged_) finish();
        if (params_.exit_when_finished) break;
        running_ = false;
        continue;
      }
      stepOnce();
      if (params_.dry_run) running_ = false;  // dry run: one plan at a time (~start or ~step for the next)
      step_once_ = false;
    }
    closeBag();
    return 0;
  }

 private:
  using RgbdPolicy =
      message_filters::sync_policies::ApproximateTime<sensor_msgs::Image, sensor_msgs::Image, sensor_msgs::CameraInfo>;

  struct RgbdSample {
    sensor_msgs::ImageConstPtr color, depth;
    sensor_msgs::CameraInfoConstPtr info;
  };

  // --- callbacks (spinner threads) ---
  void onRgbd(const sensor_msgs::ImageConstPtr& color, const sensor_msgs::ImageConstPtr& depth,
              const sensor_msgs::CameraInfoConstPtr& info) {
    std::lock_guard<std::mutex> lock(mutex_);
    rgbd_ = RgbdSample{color, depth, info};
    arrived_.notify_all();
  }
  void onCloud(const sensor_msgs::PointCloud2ConstPtr& cloud) {
    std::lock_guard<std::mutex> lock(mutex_);
    cloud_ = cloud;
    arrived_.notify_all();
  }
  void onJointState(const sensor_msgs::JointStateConstPtr& state) {
    std::lock_guard<std::mutex> lock(mutex_);
    joints_ = state;
    arrived_.notify_all();
  }
  void onArrayImage(std::size_t index, const sensor_msgs::ImageConstPtr& image) {
    std::lock_guard<std::mutex> lock(mutex_);
    array_[index] = image;
    arrived_.notify_all();
  }

  bool onStart(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& response) {
    running_ = true;
    response.success = true;
    response.message = started_ ? "resumed" : "started";
    return true;
  }
  bool onPause(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& response) {
    running_ = false;
    response.success = true;
    response.message = "paused after the current step";
    return true;
  }
  bool onStepOnce(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& response) {
    step_once_ = true;
    response.success = true;
    response.message = "one step queued";
    return true;
  }
  bool onReset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& response) {
    running_ = false;
    reset_requested_ = true;
    response.success = true;
    response.message = "reset after the current step; paused (call ~start)";
    return true;
  }
  // Saving waits for the planning loop (the session is not shared between threads).
  bool onSaveMap(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& response) {
    std::string path = params_.map_file;
    private_nh_.getParam("map_file", path);
    std::future<std::string> done;
    {
      std::lock_guard<std::mutex> lock(requests_mutex_);
      save_requests_.emplace_back(path, std::promise<std::string>());
      done = save_requests_.back().second.get_future();
    }
    if (done.wait_for(std::chrono::seconds(600)) != std::future_status::ready) {
      response.success = false;
      response.message = "the planning loop did not answer within 600 s";
      return true;
    }
    const std::string error = done.get();
    response.success = error.empty();
    response.message = error.empty() ? "saved " + path : error;
    return true;
  }

  // --- the planning loop (main thread) ---
  void serveRequests() {
    std::vector<std::pair<std::string, std::promise<std::string>>> requests;
    {
      std::lock_guard<std::mutex> lock(requests_mutex_);
      requests.swap(save_requests_);
    }
    for (auto& [path, promise] : requests) {
      try {
        session_->saveMap(path);
        promise.set_value("");
      } catch (const std::exception& e) {
        promise.set_value(e.what());
      }
    }
    if (reset_requested_.exchange(false)) {
      session_->reset();
      started_ = false;
      finished_logged_ = false;
      steps_.clear();
      ROS_INFO("fruitcover_ros_planner: reset (empty map); paused");
    }
  }

  // Runs `work`; a failure (no images, no tf) is logged and pauses the loop instead of ending it.
  template <typename Work>
  bool guarded(Work work) {
    try {
      work();
      return true;
    } catch (const std::exception& e) {
      ROS_ERROR("fruitcover_ros_planner: %s; paused (call ~start to go on)", e.what());
      running_ = false;
      return false;
    }
  }

  void stepOnce() {
    step_latency_.reset();
    const auto start = SteadyClock::now();
    StepRecord record;
    if (!guarded([&] { record.step = session_->step(); })) return;
    record.index = static_cast<int>(steps_.size()) + 1;
    record.latency_s = step_latency_;
    record.wall_s = std::chrono::duration<double>(SteadyClock::now() - start).count();
    ROS_INFO("step %d %s: %s (plan duration %.1f s)", record.index, record.step.kind.c_str(), record.step.message.c_str(),
             record.step.plan_duration_s);
    steps_.push_back(record);
    publishState(&steps_.back());
  }

  void finish() {
    finished_logged_ = true;
    ROS_INFO("fruitcover_ros_planner: budget spent (plan duration %.1f s, %zu steps, %zu fruits)",
             session_->planDuration(), steps_.size(), session_->fruits().size());
    publishState(steps_.empty() ? nullptr : &steps_.back(), true);  // latched: the final map for late listeners
    if (!params_.output_dir.empty()) writeOutputs();
  }

  // --- image subscriptions: while observing only, with lazy_subscriptions ---
  // Images stream at tens of megabytes a second; receiving them while the planner computes costs
  // both processes CPU on the way from an observation to the next motion.
  void subscribeRgbd() {
    if (!params_.cloud_topic.empty()) {
      if (!cloud_sub_) cloud_sub_ = nh_.subscribe(params_.cloud_topic, 2, &PlannerNode::onCloud, this);
      return;
    }
    color_sub_.subscribe();
    depth_sub_.subscribe();
    info_sub_.subscribe();
  }
  void unsubscribeRgbd() {
    cloud_sub_.shutdown();
    color_sub_.unsubscribe();
    depth_sub_.unsubscribe();
    info_sub_.unsubscribe();
  }
  void subscribeArray() {
    if (!array_subs_.empty()) return;
    for (std::size_t i = 0; i < array_.size(); ++i) {
      array_subs_.push_back(nh_.subscribe<sensor_msgs::Image>(
          "array/camera_" + std::to_string(i) + "/image_raw", 2,
          [this, i](const sensor_msgs::ImageConstPtr& image) { onArrayImage(i, image); }));
    }
  }
  void unsubscribeArray() {
    for (ros::Subscriber& subscriber : array_subs_) subscriber.shutdown();
    array_subs_.clear();
  }

  // --- hooks (called by the session from the planning loop) ---
  JointStateMsg jointState() {
    std::unique_lock<std::mutex> lock(mutex_);
    waitFor(lock, params_.observation_timeout, [this] { return joints_ != nullptr; }, "joint_states");
    return {joints_->name, joints_->position};
  }

  std::string execute(const JointTrajectoryMsg& trajectory) {
    if (trajectory.points.empty()) return "an empty trajectory";
    if (!step_latency_ && last_observation_) {
      step_latency_ = std::chrono::duration<double>(SteadyClock::now() - *last_observation_).count();
    }
    trajectory_msgs::JointTrajectory message = toRos(trajectory);
    message.header.stamp = ros::Time(0);  // ros_control: start on arrival
    planned_pub_.publish(message);
    writeToBag(ros::this_node::getName() + "/planned_trajectory", ros::Time::now(), message);
    if (params_.dry_run) return "";
    if (!waitForController()) return "no joint trajectory controller subscribes to " + trajectory_pub_.getTopic();
    const ros::Time sent = ros::Time::now();
    trajectory_pub_.publish(message);
    const double duration = trajectory.points.empty() ? 0.0 : trajectory.points.back().time_from_start;
    const std::vector<double>& goal = trajectory.points.back().positions;
    std::unique_lock<std::mutex> lock(mutex_);
    std::string worst;
    const auto arrived = [&] {
      if (!joints_ || (ros::Time::now() - sent).toSec() < duration) return false;
      for (std::size_t j = 0; j < trajectory.joint_names.size(); ++j) {
        const auto it = std::find(joints_->name.begin(), joints_->name.end(), trajectory.joint_names[j]);
        if (it == joints_->name.end()) {
          worst = "no joint state of " + trajectory.joint_names[j];
          return false;
        }
        const double error = std::abs(joints_->position[static_cast<std::size_t>(it - joints_->name.begin())] - goal[j]);
        if (error > params_.joint_tolerance) {
          worst = trajectory.joint_names[j] + " off by " + std::to_string(error);
          return false;
        }
      }
      return true;
    };
    const double limit = duration + params_.arrival_timeout;
    while (!arrived()) {
      if (!ros::ok()) return "shutting down";
      if ((ros::Time::now() - sent).toSec() > limit) {
        return "the arm did not reach the trajectory's end within " + std::to_string(limit) + " s (" + worst + ")";
      }
      arrived_.wait_for(lock, std::chrono::milliseconds(20));
    }
    return "";
  }

  RgbdMsg observe() {
    const ros::Time wanted = ros::Time::now() + ros::Duration(params_.settle_time);
    if (params_.lazy_subscriptions) {
      subscribeRgbd();
      if (session_->usesCameraArray()) subscribeArray();  // connecting while the RGB-D frame comes
    }
    RgbdSample sample = params_.cloud_topic.empty() ? waitForImages(wanted) : waitForCloud(wanted);
    if (params_.lazy_subscriptions) unsubscribeRgbd();
    RgbdMsg message;
    message.color = fromRos(*sample.color);
    message.depth = fromRos(*sample.depth);
    message.info = fromRos(*sample.info);
    const ros::Time stamp = sample.color->header.stamp;
    message.world_from_optical = lookup(params_.world_frame, sample.color->header.frame_id, stamp, params_.observation_timeout);
    last_observation_ = SteadyClock::now();
    recordObservation(sample, message.world_from_optical);
    return message;
  }

  RgbdSample waitForImages(const ros::Time& wanted) {
    std::unique_lock<std::mutex> lock(mutex_);
    try {
      waitFor(lock, params_.settle_time + params_.observation_timeout,
              [&] { return rgbd_ && rgbd_->color->header.stamp >= wanted; }, "an RGB-D image after the arm arrived");
    } catch (const std::runtime_error& e) {
      // Images stamped on another clock than this node's are the usual cause: say so.
      if (!rgbd_) throw std::runtime_error(std::string(e.what()) + " (none at all: check the topics' remapping)");
      throw std::runtime_error(std::string(e.what()) + " (wanted a stamp after " + std::to_string(wanted.toSec()) +
                               " s, the latest is " + std::to_string(rgbd_->color->header.stamp.toSec()) +
                               " s: do the camera and this node share a clock? /use_sim_time must match)");
    }
    return *rgbd_;
  }

  // A cloud camera's observation as the images the rest of the node (and the recording) reads.
  RgbdSample waitForCloud(const ros::Time& wanted) {
    sensor_msgs::PointCloud2ConstPtr cloud;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      waitFor(lock, params_.settle_time + params_.observation_timeout,
              [&] { return cloud_ && cloud_->header.stamp >= wanted; }, "a point cloud after the arm arrived");
      cloud = cloud_;
    }
    const RgbdMsg message = rgbdFromCloud(*cloud, session_->cameraInfo(), nh_.resolveName(params_.cloud_topic));
    const auto stamped = [&](auto m) {
      m.header = cloud->header;
      return boost::make_shared<const decltype(m)>(m);
    };
    return RgbdSample{stamped(toRos(message.color)), stamped(toRos(message.depth)), stamped(toRos(message.info))};
  }

  std::optional<ArrayMsg> observeArray() {
    const ros::Time wanted = ros::Time::now();
    subscribeArray();
    struct Unsubscribe {
      PlannerNode& node;
      ~Unsubscribe() {
        if (node.params_.lazy_subscriptions) node.unsubscribeArray();
      }
    } unsubscribe{*this};
    std::array<sensor_msgs::ImageConstPtr, 9> images;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      const auto all_fresh = [&] {
        return std::all_of(array_.begin(), array_.end(),
                           [&](const sensor_msgs::ImageConstPtr& image) { return image && image->header.stamp >= wanted; });
      };
      const auto deadline = SteadyClock::now() + std::chrono::duration<double>(params_.observation_timeout);
      while (!all_fresh()) {
        if (!ros::ok() || SteadyClock::now() > deadline) {
          ROS_WARN_THROTTLE(30.0, "fruitcover_ros_planner: no complete camera-array capture within %.1f s; "
                                  "3D Move to See skipped", params_.observation_timeout);
          return std::nullopt;
        }
        arrived_.wait_for(lock, std::chrono::milliseconds(20));
      }
      images = array_;
    }
    ArrayMsg array;
    for (std::size_t i = 0; i < images.size(); ++i) array.color[i] = fromRos(*images[i]);
    array.world_from_center_optical =
        lookup(params_.world_frame, images[4]->header.frame_id, images[4]->header.stamp, params_.observation_timeout);
    last_observation_ = SteadyClock::now();  // the observation is complete with the array's images
    return array;
  }

  template <typename Ready>
  void waitFor(std::unique_lock<std::mutex>& lock, double timeout_s, Ready ready, const std::string& what) {
    const auto deadline = SteadyClock::now() + std::chrono::duration<double>(timeout_s);
    while (!ready()) {
      if (!ros::ok()) throw std::runtime_error("shutting down");
      if (SteadyClock::now() > deadline) {
        throw std::runtime_error("no " + what + " within " + std::to_string(timeout_s) + " s");
      }
      arrived_.wait_for(lock, std::chrono::milliseconds(20));
    }
  }

  bool waitForController() {
    const auto deadline = SteadyClock::now() + std::chrono::duration<double>(params_.observation_timeout);
    while (trajectory_pub_.getNumSubscribers() == 0) {
      if (!ros::ok() || SteadyClock::now() > deadline) return false;
      ros::WallDuration(0.02).sleep();
    }
    return true;
  }

  ros_bridge::TransformMsg lookup(const std::string& target, const std::string& source, const ros::Time& stamp,
                                  double timeout_s) {
    try {
      return fromRos(tf_buffer_.lookupTransform(target, source, stamp, ros::Duration(timeout_s)).transform);
    } catch (const tf2::TransformException& e) {
      throw std::runtime_error("tf " + target + " ← " + source + ": " + e.what());
    }
  }

  // --- what the node publishes and writes ---
  // The displays are built only for topics someone listens to (the map cloud and the fruit fits
  // cost tens of milliseconds, on the way from one observation to the next motion); the step
  // line and the view always go out.
  void publishState(const StepRecord* record, bool force = false) {
    const ros::Time now = ros::Time::now();
    if (force || map_pub_.getNumSubscribers() > 0) {
      sensor_msgs::PointCloud2 cloud = toRos(session_->mapCloud(), params_.world_frame);
      cloud.header.stamp = now;
      map_pub_.publish(cloud);
    }
    if (force || markers_pub_.getNumSubscribers() > 0) markers_pub_.publish(markers(record ? &record->step : nullptr, now));
    if (!record) return;
    geometry_msgs::PoseStamped view;
    view.header.stamp = now;
    view.header.frame_id = params_.world_frame;
    const ros_bridge::TransformMsg& camera = record->step.camera_optical;
    view.pose.position = point(camera.translation[0], camera.translation[1], camera.translation[2]);
    view.pose.orientation.x = camera.rotation_xyzw[0];
    view.pose.orientation.y = camera.rotation_xyzw[1];
    view.pose.orientation.z = camera.rotation_xyzw[2];
    view.pose.orientation.w = camera.rotation_xyzw[3];
    view_pub_.publish(view);
    std_msgs::String line;
    line.data = stepLine(*record);
    step_pub_.publish(line);
    writeToBag(ros::this_node::getName() + "/view", now, view);
    writeToBag(ros::this_node::getName() + "/step", now, line);
  }

  visualization_msgs::MarkerArray markers(const StepMsg* step, const ros::Time& now) const {
    visualization_msgs::MarkerArray out;
    visualization_msgs::Marker clear;
    clear.action = visualization_msgs::Marker::DELETEALL;
    out.markers.push_back(clear);
    for (const ros_bridge::FruitMsg& fruit : session_->fruits()) {
      visualization_msgs::Marker m;
      m.ns = "fruits";
      m.id = fruit.id;
      m.type = visualization_msgs::Marker::SPHERE;
      m.pose.position = point(fruit.center[0], fruit.center[1], fruit.center[2]);
      m.pose.orientation.x = fruit.rotation_xyzw[0];
      m.pose.orientation.y = fruit.rotation_xyzw[1];
      m.pose.orientation.z = fruit.rotation_xyzw[2];
      m.pose.orientation.w = fruit.rotation_xyzw[3];
      m.scale.x = 2 * fruit.axes[0];
      m.scale.y = 2 * fruit.axes[1];
      m.scale.z = 2 * fruit.axes[2];
      m.color = rgba(0.9f, 0.1f, 0.1f, 0.6f);
      out.markers.push_back(m);
    }
    visualization_msgs::Marker frontiers;
    frontiers.ns = "roi_frontiers";
    frontiers.type = visualization_msgs::Marker::CUBE_LIST;
    frontiers.pose.orientation.w = 1.0;
    frontiers.scale.x = frontiers.scale.y = frontiers.scale.z = session_->resolution();
    frontiers.color = rgba(1.0f, 0.85f, 0.0f, 0.5f);
    for (const std::array<float, 3>& c : session_->roiFrontiers()) frontiers.points.push_back(point(c[0], c[1], c[2]));
    if (!frontiers.points.empty()) out.markers.push_back(frontiers);
    if (step) {
      const std::size_t shown = std::min<std::size_t>(step->candidates.size(), 100);  // the best ones; RViz slows beyond
      for (std::size_t i = 0; i < shown; ++i) {
        const ros_bridge::ViewpointMsg& v = step->candidates[i];
        out.markers.push_back(viewArrow(v.camera_optical, static_cast<int>(i), "candidates",
                                        v.kind == "roi" ? rgba(1.0f, 0.5f, 0.0f, 0.7f) : rgba(0.2f, 0.4f, 1.0f, 0.7f), 0.08));
      }
      out.markers.push_back(viewArrow(step->camera_optical, 0, "chosen", rgba(0.1f, 0.9f, 0.1f, 1.0f), 0.15));
    }
    for (visualization_msgs::Marker& m : out.markers) {
      m.header.frame_id = params_.world_frame;
      m.header.stamp = now;
    }
    return out;
  }

  static std::string stepLine(const StepRecord& r) {
    char latency[32] = "";
    if (r.latency_s) std::snprintf(latency, sizeof latency, "%.4f", *r.latency_s);
    std::ostringstream line;
    line << r.index << ',' << r.step.kind << ',' << (r.step.moved ? 1 : 0) << ',' << r.step.motion_duration_s << ','
         << r.step.plan_duration_s << ',' << latency << ',' << r.step.integrate_ms / 1000.0 << ',' << r.wall_s << ",\"";
    for (const char c : r.step.message) line << (c == '"' ? '\'' : c);
    line << '"';
    return line.str();
  }

  void writeOutputs() const {
    const std::string& dir = params_.output_dir;
    session_->saveMap(dir + "/map.ot");
    writeTextAtomic(dir + "/fruits.csv", session_->fruitsCsv());
    std::string csv = "step,kind,moved,motion_duration_s,plan_duration_s,latency_s,integrate_s,wall_s,message\n";
    std::vector<double> global, m2s;
    for (const StepRecord& r : steps_) {
      csv += stepLine(r) + "\n";
      if (r.latency_s) (r.step.kind == "m2s" ? m2s : global).push_back(*r.latency_s);
    }
    writeTextAtomic(dir + "/steps.csv", csv);
    const auto summary = [](const std::vector<double>& v) {
      char text[160];
      std::snprintf(text, sizeof text, "{\"n\": %zu, \"median_s\": %.4f, \"p95_s\": %.4f}", v.size(),
                    v.empty() ? 0.0 : percentile(v, 0.5), v.empty() ? 0.0 : percentile(v, 0.95));
      return std::string(text);
    };
    char budget[64];
    std::snprintf(budget, sizeof budget, "%.6f", session_->planDuration());
    writeTextAtomic(dir + "/latency.json", "{\"global\": " + summary(global) + ", \"m2s\": " + summary(m2s) +
                                               ", \"plan_duration_s\": " + budget + "}\n");
    ROS_INFO("latency observation → motion: global step median %.3f s (p95 %.3f, %zu), 3DMTS median %.3f s (p95 %.3f, %zu)",
             percentile(global, 0.5), percentile(global, 0.95), global.size(), percentile(m2s, 0.5), percentile(m2s, 0.95),
             m2s.size());
  }

  // --- recording ---
  void openBag() {
    bag_.open(params_.record_bag, rosbag::bagmode::Write);
    bag_open_ = true;
    std_msgs::String configuration;
    configuration.data = session_->configurationYaml();
    writeToBag(ros::this_node::getName() + "/configuration", ros::Time::now(), configuration);
  }
  void closeBag() {
    std::lock_guard<std::mutex> lock(bag_mutex_);
    if (bag_open_) bag_.close();
    bag_open_ = false;
  }
  template <typename Message>
  void writeToBag(const std::string& topic, const ros::Time& stamp, const Message& message) {
    std::lock_guard<std::mutex> lock(bag_mutex_);
    if (!bag_open_) return;
    bag_.write(topic, stamp.isZero() ? ros::TIME_MIN : stamp, message);
  }
  // What the session integrated, under the node's own names, with the camera pose it used: replaying
  // these with `fruitcover map --bag` gives the live map.
  void recordObservation(const RgbdSample& sample, const ros_bridge::TransformMsg& world_from_optical) {
    const std::string prefix = ros::this_node::getName() + "/observation/";
    const ros::Time stamp = sample.color->header.stamp;
    tf2_msgs::TFMessage tf;
    geometry_msgs::TransformStamped transform;
    transform.header.stamp = stamp;
    transform.header.frame_id = params_.world_frame;
    transform.child_frame_id = sample.color->header.frame_id;
    transform.transform = toRos(world_from_optical);
    tf.transforms.push_back(transform);
    writeToBag("/tf", stamp, tf);
    writeToBag(prefix + "color", stamp, *sample.color);
    writeToBag(prefix + "depth", stamp, *sample.depth);
    writeToBag(prefix + "camera_info", stamp, *sample.info);
  }

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  NodeParams params_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  message_filters::Subscriber<sensor_msgs::Image> color_sub_;
  message_filters::Subscriber<sensor_msgs::Image> depth_sub_;
  message_filters::Subscriber<sensor_msgs::CameraInfo> info_sub_;
  message_filters::Synchronizer<RgbdPolicy> rgbd_sync_;
  ros::Subscriber joint_sub_;
  std::vector<ros::Subscriber> array_subs_;
  ros::Publisher trajectory_pub_, planned_pub_, map_pub_, markers_pub_, view_pub_, step_pub_;
  std::vector<ros::ServiceServer> services_;

  std::mutex mutex_;  // guards the latest messages below
  std::condition_variable arrived_;
  std::optional<RgbdSample> rgbd_;
  sensor_msgs::JointStateConstPtr joints_;
  std::array<sensor_msgs::ImageConstPtr, 9> array_;
  sensor_msgs::PointCloud2ConstPtr cloud_;
  ros::Subscriber cloud_sub_;

  std::atomic<bool> running_{false};
  std::atomic<bool> step_once_{false};
  std::atomic<bool> reset_requested_{false};
  std::atomic<bool> started_{false};
  bool finished_logged_ = false;
  std::mutex requests_mutex_;
  std::vector<std::pair<std::string, std::promise<std::string>>> save_requests_;

  std::unique_ptr<PlannerSession> session_;
  std::vector<StepRecord> steps_;
  std::optional<SteadyClock::time_point> last_observation_;
  std::optional<double> step_latency_;

  std::mutex bag_mutex_;
  rosbag::Bag bag_;
  bool bag_open_ = false;
};

}  // namespace
}  // namespace fruitcover::ros_nodes

int main(int argc, char** argv) {
  if (argc == 2 && std::string(argv[1]) == "--params-markdown") {
    std::fputs(fruitcover::ros_bridge::plannerNodeParamsMarkdown().c_str(), stdout);  // docs/ros.md's table
    return 0;
  }
  ros::init(argc, argv, "fruitcover_planner");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  int status = 0;
  std::unique_ptr<fruitcover::ros_nodes::PlannerNode> node;
  try {
    node = std::make_unique<fruitcover::ros_nodes::PlannerNode>(nh, private_nh, fruitcover::ros_nodes::readParams(private_nh));
    status = node->run();
  } catch (const fruitcover::ros_bridge::ParamError& e) {
    ROS_FATAL("fruitcover_ros_planner: %s", e.what());
    std::fprintf(stderr, "fruitcover_ros_planner: %s\n", e.what());
    status = 2;
  } catch (const std::exception& e) {
    ROS_FATAL("fruitcover_ros_planner: %s", e.what());
    std::fprintf(stderr, "fruitcover_ros_planner: %s\n", e.what());
    status = 1;
  }
  // The spinner's threads run the node's callbacks: stop them before the node goes away.
  spinner.stop();
  node.reset();
  ros::shutdown();
  return status;
}
