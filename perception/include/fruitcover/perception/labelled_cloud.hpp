#pragma once
/// @file
/// Turning an RGB-D frame and its fruit mask into a world-frame point cloud with ROI labels,
/// filtered to one point per map voxel (the map's input, REFERENCE §4).

#include "fruitcover/core/geometry.hpp"
#include "fruitcover/sensor/renderer.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace fruitcover::perception {

/// Points in the world frame seen from `origin`, each with an ROI flag.
struct LabelledCloud {
  Vec3 origin = Vec3::Zero();  ///< sensor origin in the world frame
  std::vector<Eigen::Vector3f> points;
  std::vector<std::uint8_t> roi;  ///< 1 = fruit, per point

  std::size_t size() const { return points.size(); }
  std::size_t roiCount() const;
};

/// Statistics of one conversion, for logs and tests.
struct CloudStats {
  std::size_t valid_pixels = 0;    ///< finite depth within the camera's range
  std::size_t invalid_pixels = 0;  ///< no return, NaN, ±inf or outside [min_depth, max_depth]
};

/// Back-projects every valid depth pixel (u, v, d) to d · rayDirection(u, v) in the camera body
/// frame, moves it into the world by the frame's pose, and labels it from `roi_mask` (non-zero =
/// fruit; an empty mask labels nothing).
///
/// With `voxel_size` > 0 the cloud is voxel-filtered on the map's grid (voxel = floor(p / size)):
/// one point per occupied voxel, at the mean of its points, and ROI if *any* of its points is ROI —
/// the same "ROI wins within one scan" rule the map applies to its voxels. Points keep the order of
/// the first pixel that reached their voxel, so the result does not depend on threads.
///
/// Pixels with NaN or infinite depth, or outside the camera's depth range, are skipped and counted
/// in `stats`. Throws InputError when the pose is not a rigid transform (e.g. a non-unit quaternion)
/// or the images do not match the intrinsics.
LabelledCloud makeLabelledCloud(const sensor::RgbdFrame& frame, const cv::Mat& roi_mask, double voxel_size,
                                CloudStats* stats = nullptr);

}  // namespace fruitcover::perception
