#pragma once
/// @file
/// From a camera frame to the map's input: back-projected depth, fruit flags from the detector's
/// mask, filtered to one point per map voxel (REFERENCE §4). The one place where a frame becomes a
/// scan, for the simulator, the ROS bridge and the tools alike.

#include "fruitcover/core/geometry.hpp"
#include "fruitcover/core/scan.hpp"
#include "fruitcover/perception/fruit_segmentation.hpp"
#include "fruitcover/perception/roi_detector.hpp"
#include "fruitcover/sensor/frame.hpp"

#include <opencv2/core.hpp>

#include <cstddef>

namespace fruitcover::perception {

/// Statistics of one conversion, for logs and tests.
struct ScanStats {
  std::size_t valid_pixels = 0;    ///< finite depth within the camera's range
  std::size_t invalid_pixels = 0;  ///< no return, NaN, ±inf or outside [min_depth, max_depth]
  double detection_ms = 0.0;       ///< ScanBuilder::build's ROI colour mask (wall time, not a result)
};

/// Back-projects every valid depth pixel (u, v, d) to d · rayDirection(u, v) in the camera body
/// frame, moves it into the world by the frame's pose, and labels it from `roi_mask` (non-zero =
/// fruit; an empty mask labels nothing).
///
/// With `voxel_size` > 0 the scan is voxel-filtered on the map's grid (voxel = floor(p / size)):
/// one point per occupied voxel, at the mean of its points, and ROI if *any* of its points is ROI —
/// the same "ROI wins within one scan" rule the map applies to its voxels. Points keep the order of
/// the first pixel that reached their voxel, so the result does not depend on threads.
///
/// Pixels with NaN or infinite depth, or outside the camera's depth range, are skipped and counted
/// in `stats`. Throws InputError when the pose is not a rigid transform (e.g. a non-unit quaternion)
/// or the images do not match the intrinsics.
LabelledScan makeScan(const sensor::RgbdFrame& frame, const cv::Mat& roi_mask, double voxel_size,
                      ScanStats* stats = nullptr);

/// As above, and each point carries its fruit segment from `segments` (CV_16UC1 as segmentFruit
/// gives, or empty for none): a voxel-filtered point takes the segment most of its fruit pixels
/// have (ties: the one seen first).
LabelledScan makeScan(const sensor::RgbdFrame& frame, const cv::Mat& roi_mask, const cv::Mat& segments,
                      double voxel_size, ScanStats* stats = nullptr);

/// The frame → detector → segmentation → scan chain with its settings fixed: what every caller
/// that turns camera frames into map input uses.
class ScanBuilder {
 public:
  ScanBuilder(RoiDetectorParams detector, double voxel_size, SegmentationParams segmentation = {});

  /// The fruit mask of the frame's colour image, its segments (when enabled) and the
  /// voxel-filtered scan they label.
  LabelledScan build(const sensor::RgbdFrame& frame, ScanStats* stats = nullptr) const;
  const RoiDetector& detector() const { return detector_; }
  const SegmentationParams& segmentation() const { return segmentation_; }
  double voxelSize() const { return voxel_size_; }

 private:
  RoiDetector detector_;
  double voxel_size_;
  SegmentationParams segmentation_;
};

}  // namespace fruitcover::perception
