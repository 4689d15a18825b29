#pragma once
/// @file
/// What the cameras deliver, as plain value types that a real camera driver can fill as well as
/// the simulator: an RGB-D frame and the nine images of the camera array. No scene, no ground
/// truth: the simulator's fruit labels travel beside a frame (`sensor::RenderedFrame`), never in it.

#include "fruitcover/core/geometry.hpp"
#include "fruitcover/sensor/camera.hpp"

#include <opencv2/core.hpp>

#include <array>

namespace fruitcover::sensor {

/// One RGB-D frame: colour and depth registered to one pinhole camera at a known pose.
struct RgbdFrame {
  Pose camera_pose = Pose::Identity();  ///< world pose of the camera body frame
  CameraIntrinsics intrinsics;
  cv::Mat color;  ///< CV_8UC3, BGR (OpenCV order)
  cv::Mat depth;  ///< CV_32FC1, metres along the view axis; NaN where there is no return
};

/// The nine colour images of one camera-array step, in array order (index 4 = centre).
struct ArrayImages {
  std::array<Pose, kArrayCameras> poses;
  std::array<cv::Mat, kArrayCameras> color;  ///< CV_8UC3, BGR
};

}  // namespace fruitcover::sensor
