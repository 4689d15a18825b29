#pragma once
/// @file
/// Fruit instances in one image: the detector's fruit mask split into segments, one per visible
/// fruit, at depth edges. Two fruits that touch in 3D (the VG07_6 pairs are 7.5 mm apart, less
/// than one 1 cm map voxel) are apart in most images: either background shows between them or the
/// nearer one hides part of the farther one, and then their pixels meet at a jump in depth. The
/// map associates these per-frame segments with its fruit instances (fruits/fruit_instances.hpp).

#include "fruitcover/core/parameters.hpp"

#include <opencv2/core.hpp>

#include <string>

namespace fruitcover::perception {

/// How the fruit mask is split (the `segmentation` section of a configuration).
struct SegmentationParams {
  bool enabled = true;           ///< false: scans carry no segments and the map keeps no instances
  double depth_jump = 0.01;      ///< depth step between 4-neighbouring fruit pixels that separates them (m) …
  double depth_jump_per_m = 0.01;  ///< … plus this much per metre of depth (noise grows with depth)
  int min_pixels = 20;           ///< segments with fewer pixels are dropped (their pixels stay fruit, unsegmented)

  template <class Archive>
  void serialize(Archive& a) {
    a.visit("enabled", enabled, "segment fruit instances in every frame (the map then keeps fruit instances)");
    a.visit("depth_jump", depth_jump, "depth step between neighbouring fruit pixels that separates two fruits (m)",
            Range{0.0, 1.0});
    a.visit("depth_jump_per_m", depth_jump_per_m, "added to depth_jump per metre of depth (m/m)", Range{0.0, 1.0});
    a.visit("min_pixels", min_pixels, "fruit segments with fewer pixels are dropped", Range{1, 1e7});
  }
};

/// Splits the fruit pixels of `mask` (CV_8UC1, non-zero = fruit) into segments: pixels with a
/// finite depth in `depth` (CV_32FC1, same size) are joined to their 4-neighbours unless the depth
/// between them jumps by more than depth_jump + depth_jump_per_m · depth; both pixels of such a
/// jump belong to no segment. Returns CV_16UC1 labels: 0 = no segment, 1…n in the order of each
/// segment's first pixel (row-major), so the result is deterministic. Throws InputError when the
/// images do not match.
cv::Mat segmentFruit(const cv::Mat& mask, const cv::Mat& depth, const SegmentationParams& params);

}  // namespace fruitcover::perception
