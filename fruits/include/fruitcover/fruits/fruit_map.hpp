#pragma once
/// @file
/// The ROI map with the fruits it holds: every scan goes to the octree (map::RoiMap, which knows
/// no fruit) and to the instance tracker, and the instances, each with its fitted shape, are
/// computed when asked for and kept until the map changes. What the planners, the evaluator, the
/// outputs and the ROS node hold.

#include "fruitcover/core/config.hpp"
#include "fruitcover/core/scan.hpp"
#include "fruitcover/fruits/fruit_instances.hpp"
#include "fruitcover/fruits/shape_fit.hpp"
#include "fruitcover/map/roi_map.hpp"

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace fruitcover::fruits {

/// The `map` section of a configuration: the octree's parameters and, as instance_* and shape_*,
/// those of its fruit instances.
struct FruitMapParams : map::MapParams {
  InstanceParams instances;             ///< fruit instance association (instance_* fields)
  ShapeFitParams shape_fit;             ///< each instance's superellipsoid fit (shape_* fields)

  template <class Archive>
  void serialize(Archive& a) {
    MapParams::serialize(a);
    serializeFruitFields(a);
  }
  /// Reads a map parameter file (the fields above); errors name the file and the field.
  static FruitMapParams fromYaml(const YamlField& node);
  /// MapParams::validate, then the fruit fields that must fit together; throws InputError naming
  /// `what` and the field.
  void validate(const std::string& what) const;

 private:
  template <class Archive>
  void serializeFruitFields(Archive& a) {
      a.visit("instance_assign_share", instances.assign_share,
              "a frame's fruit segment joins the instance holding this share of its labelled voxels", Range{0.0, 1.0});
      a.visit("instance_labelled_share", instances.labelled_share,
              "a segment with less than this share of voxels already labelled starts a new instance", Range{0.0, 1.0});
      a.visit("instance_overlap_share", instances.overlap_share,
              "a second instance holding this share of a segment's labelled voxels gets a vote to merge", Range{0.0, 1.0});
      a.visit("instance_min_segment_voxels", instances.min_segment_voxels,
              "segments with fewer voxels add points but are not associated", Range{1, 1e6});
      a.visit("instance_split_aspect", instances.split_aspect,
              "a fruit part whose fitted shape is this much longer than wide is split in two", Range{1.0, 100.0});
      a.visit("instance_explained_share", instances.explained_share,
              "a fruit part with this share of its points on a larger touching part's fitted shape joins it", Range{0.0, 1.0});
      a.visit("instance_straddle_share", instances.straddle_share,
              "a fruit part with this share of its points on two larger touching parts' shapes together is shared out "
              "between them",
              Range{0.0, 1.0});
      a.visit("instance_fragment_gap", instances.fragment_gap,
              "fruit parts never seen apart within this gap (m) join when one compact shape explains both", Range{0.0, 1.0});
      a.visit("instance_max_semi_axis", instances.max_semi_axis,
              "a joined or fitted shape with a longer semi-axis (m) is two fruits, not one (a fitted one is split)",
              Range{0.001, 1.0});
      a.visit("instance_apart_share", instances.apart_share,
              "an oversized part's halves are two fruits when their centres lie this share of their summed mean semi-axes "
              "apart",
              Range{0.0, 10.0});
      a.visit("instance_fragment_share", instances.fragment_share,
              "… when this share of each part's points lies within a voxel of the joined surface", Range{0.0, 1.0});
      a.visit("instance_min_surface_seen", instances.min_surface_seen,
              "fruit instances with less of their fitted surface near their voxels are not reported", Range{0.0, 1.0});
      a.visit("instance_min_voxels", instances.min_voxels, "fruit instances with fewer ROI voxels are not reported",
              Range{1, 1e6});
      a.visit("shape_axis_prior", shape_fit.axis_prior,
              "fruit shape fit: residual (m per point) of a 20 % spread of the log semi-axes (towards a sphere)", Range{0.0, 1.0});
      a.visit("shape_exponent_prior", shape_fit.exponent_prior,
              "fruit shape fit: residual (m per point) of superellipsoid exponents 0.3 away from 1", Range{0.0, 1.0});
      a.visit("shape_size_prior", shape_fit.size_prior,
              "fruit shape fit: residual (m per point, as for a fruit's worth of 150 points however many were seen) of a "
              "mean semi-axis 30 % off shape_typical_axis; 0 turns it off",
              Range{0.0, 1.0});
      a.visit("shape_typical_axis", shape_fit.typical_axis, "fruit shape fit: semi-axis of a typical fruit (m)",
              Range{0.001, 1.0});
      a.visit("shape_min_axis", shape_fit.min_axis, "fruit shape fit: smallest semi-axis (m)", Range{0.0001, 1.0});
      a.visit("shape_max_axis", shape_fit.max_axis, "fruit shape fit: largest semi-axis (m)", Range{0.0001, 10.0});
  }
};

/// One occupied voxel of the map with the fruit instance it belongs to: what map.ply, the
/// viewer and the ROS map cloud show.
struct FruitVoxel {
  Vec3 center = Vec3::Zero();
  bool roi = false;  ///< ROI log-odds above the threshold
  int instance = 0;  ///< fruit instance id, 0 = none

  /// Its colour in map.ply and the ROS map cloud: ROI red, others grey.
  std::array<std::uint8_t, 3> color() const {
    return roi ? std::array<std::uint8_t, 3>{220, 30, 30} : std::array<std::uint8_t, 3>{160, 160, 160};
  }
};

/// The ROI map and its fruit instances, fed together. Movable, not copyable (as the map).
class FruitMap {
 public:
  explicit FruitMap(FruitMapParams params = {});
  /// A map built elsewhere (loaded from .ot): its instances come from its ROI voxels alone.
  FruitMap(map::RoiMap roi, FruitMapParams params);
  ~FruitMap();
  FruitMap(FruitMap&&) noexcept;
  FruitMap& operator=(FruitMap&&) noexcept;

  /// Inserts one labelled cloud into the map, then associates its fruit segments.
  map::InsertStats insert(const LabelledScan& cloud);
  /// Removes everything, the instance evidence included.
  void clear();
  /// Sets one voxel of the map by hand (map::RoiMap::setVoxel; no segment evidence).
  void setVoxel(const map::Key& key, map::VoxelState state, bool roi = false) { roi_.setVoxel(key, state, roi); }

  const map::RoiMap& roi() const { return roi_; }
  const FruitMapParams& params() const { return params_; }

  /// The fruit instances over the current ROI voxels, each with its fitted shape, sorted by id
  /// (FruitInstanceTracker). Scans without fruit segments give instances only where ROI voxels
  /// were never segmented, one per connected part. Not stored in .ot files: a loaded map starts
  /// with no segment evidence. Computed once per state of the map (a shape fit per instance).
  std::vector<FruitInstance> fruitInstances() const;
  const FruitInstanceTracker& instanceTracker() const { return *tracker_; }

  /// Every occupied voxel, in the tree's leaf order, with the instance of `fruits` it belongs to.
  std::vector<FruitVoxel> fruitVoxels(const std::vector<FruitInstance>& fruits) const;
  /// PLY of the occupied voxel centres, ROI voxels red, others grey, each with its fruit instance
  /// id (0 = none), and a `fruit` element listing the instances (id, centre, semi-axes, exponents,
  /// volume, voxels, surface seen).
  void exportPly(const std::filesystem::path& path) const { exportPly(path, fruitInstances()); }
  /// The same with instances already computed by fruitInstances().
  void exportPly(const std::filesystem::path& path, const std::vector<FruitInstance>& fruits) const;

  /// Loads an .ot written by map::RoiMap::save (map::RoiMap::load).
  static FruitMap load(const std::filesystem::path& path, FruitMapParams params = {});

 private:
  FruitMapParams params_;
  map::RoiMap roi_;
  std::unique_ptr<FruitInstanceTracker> tracker_;
  /// fruitInstances() of the map as it is (asked for after every motion by the evaluator, the
  /// ROS node and the outputs), valid while the map's identity and revision are those it was
  /// computed at.
  struct InstanceCache {
    std::mutex mutex;
    std::uint64_t identity = 0;
    std::uint64_t revision = 0;
    std::optional<std::vector<FruitInstance>> instances;
  };
  std::unique_ptr<InstanceCache> cache_;
};

}  // namespace fruitcover::fruits
