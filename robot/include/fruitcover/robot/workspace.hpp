#pragma once
/// @file
/// The reachable camera positions, found as in the paper: the first five arm joints sampled at a
/// fixed step (10°), for the gantry also over the base's travel; stored as a voxel set.

#include "fruitcover/core/bit_grid.hpp"
#include "fruitcover/core/geometry.hpp"
#include "fruitcover/robot/robot_model.hpp"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

namespace fruitcover::robot {

/// A dense bit set of voxels holding reachable camera positions, with O(1) membership.
class Workspace {
 public:
  /// Samples the arm (joint 6 only rolls the camera, so it is left out). Joint 1 turns the whole
  /// arm about the base axis, so the camera positions of joints 2–5 are computed once and rotated
  /// for each joint-1 sample. For the gantry the arm's set is swept over the base's travel box.
  static Workspace compute(const RobotModel& robot, double resolution, double step_rad);
  /// Reads a cached workspace for exactly these inputs from `cache_dir`, or computes and writes it
  /// (atomically). The cache key is a hash of the arm parameters, base, resolution and step.
  static Workspace loadOrCompute(const RobotModel& robot, double resolution, double step_rad,
                                 const std::filesystem::path& cache_dir);
  /// The default cache folder: $FRUITCOVER_CACHE_DIR, else $XDG_CACHE_HOME/fruitcover, else
  /// ~/.cache/fruitcover.
  static std::filesystem::path defaultCacheDir();

  /// True when the camera position lies in a reachable voxel.
  bool contains(const Vec3& camera_position) const;
  std::size_t voxelCount() const;
  double resolution() const { return resolution_; }
  Aabb bounds() const;

  void save(const std::filesystem::path& path) const;
  /// Throws InputError naming the file when it is missing, of another kind or truncated.
  static Workspace load(const std::filesystem::path& path);

 private:
  double resolution_ = 0.02;
  Vec3 origin_ = Vec3::Zero();               ///< corner of cell (0, 0, 0)
  BitGrid3 cells_;
};

}  // namespace fruitcover::robot
