#pragma once
/// @file
/// The paper's information gain of a candidate camera pose (section "Viewpoint Evaluation"):
/// IG = (1/|R|) · Σ_r W_r / N_r over a bundle of rays through the camera's image, where N_r counts
/// the voxels on ray r up to the sensor range and W_r sums, up to the first occupied voxel, the
/// proximity weight of each unknown voxel (known voxels weigh 0).

#include "fruitcover/core/parameters.hpp"
#include "fruitcover/core/geometry.hpp"
#include "fruitcover/map/roi_map.hpp"
#include "fruitcover/sensor/camera.hpp"

#include <array>
#include <span>
#include <string>
#include <vector>

namespace fruitcover::map {
class RayCursor;
}

namespace fruitcover::planning {

/// Which rays a gain is computed over.
enum class GainModel {
  RayBundle,  ///< a grid of rays over the camera's field of view (the paper's)
  SingleRay,  ///< one ray from the camera to the target (the reference code's default)
};

inline std::span<const EnumName<GainModel>> enumNames(GainModel) {
  static constexpr EnumName<GainModel> names[] = {{GainModel::RayBundle, "bundle"}, {GainModel::SingleRay, "single-ray"}};
  return names;
}

/// "bundle" or "single-ray"; throws InputError naming `what` otherwise.
GainModel parseGainModel(const std::string& text, const std::string& what);
std::string toString(GainModel model);

/// How the gain is computed.
struct GainParams {
  GainModel model = GainModel::RayBundle;
  int rays_x = 16;     ///< rays across the image (default chosen by measurement: docs/global_planner.md)
  int rays_y = 12;     ///< rays down the image
  double range = 3.0;  ///< depth along the view axis where every ray ends (the camera's 3 m)
};

/// Evaluates gains on one map state. Reads the map's flat KnownSpace and a dense copy of its
/// proximity weights taken at construction, so it is cheap to evaluate many candidates; make a
/// new one after the map changes. Thread-safe.
class GainEvaluator {
 public:
  GainEvaluator(const map::RoiMap& map, const sensor::CameraIntrinsics& camera, GainParams params);

  /// The gain of a camera at `camera`; `target` is used by the single-ray model only.
  double gain(const Pose& camera, const Vec3& target) const;
  /// Gains of many candidates, in parallel; the result does not depend on the thread count.
  std::vector<double> gains(std::span<const Pose> cameras, std::span<const Vec3> targets) const;
  /// End points (world) of the rays of a camera pose, in the order they are summed.
  std::vector<Vec3> rayEnds(const Pose& camera, const Vec3& target) const;
  /// W_r / N_r of one ray from `origin` to `end` (0 when the ray has no voxels).
  double rayGain(const Vec3& origin, const Vec3& end) const;

  const GainParams& params() const { return params_; }

 private:
  double rayGain(const Vec3& origin, const Vec3& end, map::KnownSpace::Reader& reader) const;
  // The two steps of rayGain's walk, from the cursor's voxel (already counted in `voxels`): voxel
  // by voxel through a mixed brick, or at once through a block of alike voxels. Each adds the
  // weights and counts the voxels it crosses and returns true when the cursor has moved to the
  // first voxel past the block, false when the walk is over (`voxels` then is N_r).
  bool walkMixedBrick(map::RayCursor& ray, const map::KnownSpace::Block& brick, double& weight, long long& voxels) const;
  bool crossAlikeBlock(map::RayCursor& ray, map::KnownSpace::Block& block, double& weight, long long& voxels) const;
  // Proximity weight of an unknown voxel by key: per-axis tables from key to the grid cell's share
  // of the weight index, the same cells `ProximityGrid::weightAt(centerOf(key))` picks, without
  // the float work per voxel. A key outside the grid on any axis adds kOutside, making the sum
  // negative.
  double unknownWeight(const map::Key& key) const {
    long long index = 0;
    for (std::size_t a = 0; a < 3; ++a) {
      const unsigned i = static_cast<unsigned>(key[a]) - static_cast<unsigned>(first_key_[a]);
      index += i < axis_offset_[a].size() ? axis_offset_[a][i] : kOutside;
    }
    return index >= 0 ? proximity_.weights[static_cast<std::size_t>(index)] : 0.5;
  }
  // The weight every unknown voxel of a box around `key` has (unknownWeight's), narrowing the box
  // lo..hi to the keys that share it: one proximity cell, a cube of 0.5 cells (half_level_), or
  // the slab of keys outside the grid on one side along one axis.
  double unknownBoxWeight(const unsigned key[3], unsigned lo[3], unsigned hi[3]) const;
  void buildAxisTables();
  void buildHalfCubes();
  static constexpr long long kOutside = -(1LL << 40);

  const map::RoiMap& map_;
  map::KnownSpace::Directory chunks_;  ///< the map's chunks by index, for the walks
  GainParams params_;
  map::ProximityGrid proximity_;
  std::array<int, 3> first_key_{};                   ///< key of entry 0 of each axis table
  std::array<std::vector<long long>, 3> axis_offset_;  ///< weight-index share per key, kOutside off the grid
  std::array<unsigned, 3> grid_first_{1, 1, 1};         ///< first key on the grid per axis
  std::array<unsigned, 3> grid_last_{0, 0, 0};          ///< last key on the grid (< grid_first_: none)
  std::array<std::vector<unsigned>, 3> cell_of_entry_;  ///< per table entry on the grid, its cell
  std::array<std::vector<unsigned>, 3> first_key_of_cell_;  ///< per grid cell, its first key on the axis
  std::array<std::vector<unsigned>, 3> last_key_of_cell_;   ///< per grid cell, its last key on the axis
  // Per grid cell of weight 0.5, the largest L ≤ kMaxHalfLevel such that the aligned cube of
  // 2^L cells around it lies on the grid and weighs 0.5 throughout, so that the walk crosses it
  // as one block (cells beyond the distance reach of every ROI weigh exactly 0.5).
  static constexpr unsigned kMaxHalfLevel = 4;
  std::vector<std::uint8_t> half_level_;
  std::vector<Vec3> directions_;  ///< body-frame ray offsets, depth = range
};

/// `sum` after `count` additions of `value` one at a time (as the reference adds one weight per
/// voxel), bit for bit, in a few operations when `value` is 0.5 and in `count` otherwise.
double addRepeated(double sum, double value, long long count);

/// The same gain computed the reference way, as the authors' code does: OctoMap's
/// `computeRayKeys` per ray, then a tree `search` per key and a hash lookup of the proximity
/// weight. For benchmarks and equality tests.
double referenceGain(const map::RoiMap& map, const Vec3& origin, std::span<const Vec3> ray_ends);

}  // namespace fruitcover::planning
