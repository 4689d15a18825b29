#pragma once
/// @file
/// The map's input: points in the world frame seen from one sensor origin, each with an ROI
/// (fruit) flag. As OctoMap keeps its `Pointcloud` apart from every sensor, this type knows no
/// camera: perception makes scans from camera frames, a ROS bridge from `PointCloud2`, a test by
/// hand, and the map takes any of them. It lives in `core` so that perception can make scans and
/// the map can take them without either depending on the other.

#include "fruitcover/core/geometry.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace fruitcover {

/// World-frame points from one origin, one ROI flag each (1 = fruit). Usually voxel-filtered on
/// the map's grid by the one who makes it. Fruit points may also carry the fruit *segment* they
/// belong to in this scan (a per-frame instance id from the image, 1, 2, …; 0 = none), which the
/// map associates with the fruit instances it already holds.
struct LabelledScan {
  Vec3 origin = Vec3::Zero();  ///< sensor origin in the world frame
  std::vector<Eigen::Vector3f> points;
  std::vector<std::uint8_t> roi;  ///< 1 = fruit, per point; empty = no ROI information
  std::vector<std::uint16_t> segment;  ///< per point, this scan's fruit segment (0 = none); empty = not segmented

  std::size_t size() const { return points.size(); }
  std::size_t roiCount() const {
    std::size_t n = 0;
    for (const std::uint8_t r : roi) {
      n += r != 0 ? 1 : 0;
    }
    return n;
  }
};

}  // namespace fruitcover
