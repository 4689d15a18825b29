#pragma once
/// @file
/// The planner's map: a RoiOcTree with fast insertion and the queries the planners need
/// (voxel states, ROI voxels, frontiers, ray walks, the ROI proximity field, ROI clusters).

#include "fruitcover/core/geometry.hpp"
#include "fruitcover/core/parameters.hpp"
#include "fruitcover/map/frame_inserter.hpp"
#include "fruitcover/map/known_space.hpp"
#include "fruitcover/map/roi_octree.hpp"
#include "fruitcover/core/scan.hpp"

#include <octomap/OcTreeKey.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <unordered_map>
#include <vector>

namespace fruitcover::map {

using Key = octomap::OcTreeKey;
using KeySet = octomap::KeySet;

/// Map parameters; defaults are REFERENCE §4. (The fruit instances' own parameters, in the same
/// `map` section of a configuration, are fruits::FruitMapParams.)
struct MapParams {
  double resolution = 0.01;
  double prob_hit = 0.7;     ///< log-odds +0.847
  double prob_miss = 0.4;    ///< log-odds −0.405
  double clamp_min = 0.1192;  ///< log-odds −2.0 (both values)
  double clamp_max = 0.971;   ///< log-odds +3.5
  RoiUpdateRule roi;          ///< ROI hit/miss and threshold (> 0: one net ROI hit)
  double proximity_max_distance = 0.3;  ///< d_max of the paper's weight formula
  double proximity_resolution = 0.05;   ///< grid of the proximity field

  /// The fields as the `map` section of a configuration names them (roi flat, as roi_hit, ...).
  template <class Archive>
  void serialize(Archive& a) {
    a.visit("resolution", resolution, "voxel edge length (m)", Range{0.001, 1.0});
    a.visit("prob_hit", prob_hit, "occupancy probability of a scan endpoint", Range{0.5, 1.0});
    a.visit("prob_miss", prob_miss, "occupancy probability of a voxel a ray passes", Range{0.0, 0.5});
    a.visit("clamp_min", clamp_min, "lower clamp of the occupancy and ROI values (probability)", Range{0.0, 0.5});
    a.visit("clamp_max", clamp_max, "upper clamp of the occupancy and ROI values (probability)", Range{0.5, 1.0});
    a.visit("roi_hit", roi.hit, "ROI log-odds added at an endpoint with a fruit point", Range{0.0, 10.0});
    a.visit("roi_miss", roi.miss, "ROI log-odds added at an endpoint without one", Range{-10.0, 0.0});
    a.visit("roi_threshold", roi.threshold, "an occupied voxel is ROI when its ROI log-odds exceed this", Range{-10.0, 10.0});
    a.visit("proximity_max_distance", proximity_max_distance, "d_max of the proximity weight (m)", Range{0.0, 10.0});
    a.visit("proximity_resolution", proximity_resolution, "cell size of the proximity grid (m)", Range{0.001, 1.0});
  }
  /// Reads a map parameter file (the fields above); errors name the file and the field.
  static MapParams fromYaml(const YamlField& node);
  /// Throws InputError naming `what` (the file or section the values came from) and the field
  /// for values that do not fit together.
  void validate(const std::string& what) const;
};

/// State of one voxel.
enum class VoxelState : std::uint8_t { Unknown, Free, Occupied };

/// A connected set of ROI voxels (26-connectivity).
struct RoiCluster {
  std::vector<Key> voxels;
  Vec3 center = Vec3::Zero();  ///< mean of the voxel centres
  Aabb box;                    ///< union of the voxel cubes
};

/// A dense copy of the map's states inside a box, for scans that would otherwise search the
/// tree per voxel (frontiers, ray walks).
class DenseRegion {
 public:
  DenseRegion() = default;
  Key min_key;                  ///< key of cell (0, 0, 0)
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();
  std::vector<std::uint8_t> cells;  ///< VoxelState, plus bit 4 for ROI

  bool contains(int x, int y, int z) const {
    return x >= 0 && y >= 0 && z >= 0 && x < dims.x() && y < dims.y() && z < dims.z();
  }
  std::uint8_t at(int x, int y, int z) const {
    return cells[static_cast<std::size_t>(x) + static_cast<std::size_t>(dims.x()) *
                                                   (static_cast<std::size_t>(y) + static_cast<std::size_t>(dims.y()) * static_cast<std::size_t>(z))];
  }
  static constexpr std::uint8_t kRoiBit = 0x10;
};

/// The proximity weights of unknown voxels on a dense grid over the cells near ROIs (0.5
/// elsewhere), for ray walks that look up a weight per voxel.
struct ProximityGrid {
  double cell_size = 0.05;
  Eigen::Vector3i min_cell = Eigen::Vector3i::Zero();  ///< cell index of entry (0, 0, 0)
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();
  std::vector<double> weights;  ///< x fastest

  /// The weight `RoiMap::proximityWeight` gives at `point`.
  double weightAt(const Vec3& point) const {
    const Eigen::Vector3i c = (point / cell_size).array().floor().cast<int>().matrix() - min_cell;
    if ((c.array() < 0).any() || (c.array() >= dims.array()).any()) {
      return 0.5;
    }
    return weights[static_cast<std::size_t>(c.x()) +
                   static_cast<std::size_t>(dims.x()) * (static_cast<std::size_t>(c.y()) + static_cast<std::size_t>(dims.y()) * static_cast<std::size_t>(c.z()))];
  }
};

/// Summary counts for logs and the CLI.
struct MapCounts {
  std::size_t known_voxels = 0;  ///< resolution-sized voxels that are free or occupied
  std::size_t occupied_voxels = 0;
  std::size_t roi_voxels = 0;
  std::size_t tree_nodes = 0;
};

/// One occupied voxel of the map (leaves larger than a voxel expanded).
struct OccupiedVoxel {
  Key key;
  Vec3 center = Vec3::Zero();
  bool roi = false;  ///< ROI log-odds above the threshold

  /// Its colour in map.ply and the ROS map cloud: ROI red, others grey.
  std::array<std::uint8_t, 3> color() const {
    return roi ? std::array<std::uint8_t, 3>{220, 30, 30} : std::array<std::uint8_t, 3>{160, 160, 160};
  }
};

/// Where a map changed, so that what is derived from it elsewhere (the motion planner's obstacle
/// grid) can be brought up to date where it changed instead of from the whole map, whose size
/// grows with a row's length. A value type.
class MapChangeLog {
 public:
  /// Counts the map's changes; 0 before the first.
  std::uint64_t revision() const { return revision_; }
  /// A change inside `box` (world coordinates): every voxel whose value changed lies in it.
  void record(const Aabb& box);
  /// A change anywhere (cleared, loaded, set by hand).
  void recordEverywhere();
  /// The union of the changes after `revision`: an empty box when there were none, nullopt when
  /// one of them was everywhere or the log (the last kKept changes) no longer reaches back.
  std::optional<Aabb> since(std::uint64_t revision) const;

  static constexpr std::size_t kKept = 64;

 private:
  std::uint64_t revision_ = 0;
  std::uint64_t everywhere_at_ = 0;  ///< revision of the last change everywhere
  std::deque<std::pair<std::uint64_t, Aabb>> changes_;
};

/// The ROI map. Owns its tree and the derived structures (ROI key set, proximity field), which
/// `clear` and `load` reset together — the reference code never cleared its proximity structure
/// between trials; this one cannot leak ROIs from an earlier map.
class RoiMap {
 public:
  explicit RoiMap(MapParams params = {});
  ~RoiMap();
  RoiMap(RoiMap&&) noexcept;
  RoiMap& operator=(RoiMap&&) noexcept;

  /// Tells this map apart from every other map of the process, so that a change log's revisions
  /// are compared with the same map's only; clear() gives the map a new one (a moved-from map
  /// shares its identity with the map it moved into until then).
  std::uint64_t identity() const { return identity_; }
  /// Where the map changed, revision by revision.
  const MapChangeLog& changes() const { return changes_; }
  /// Follows one map's changes for something kept beside it (see MapChangeCursor).
  friend class MapChangeCursor;

  /// Inserts one labelled cloud (free rays, endpoint hits, ROI updates) and updates the ROI set
  /// and the proximity field.
  InsertStats insert(const LabelledScan& cloud);
  /// Removes everything.
  void clear();
  /// Sets one voxel by hand (occupied: clamped high, free: clamped low, unknown: removed), with its
  /// ROI value at the clamp in the given direction. For hand-built maps in tests and tools.
  void setVoxel(const Key& key, VoxelState state, bool roi = false);

  const MapParams& params() const { return params_; }
  const RoiOcTree& tree() const { return *tree_; }
  /// The states of all voxels in flat chunks, always in step with the tree (for fast ray walks).
  const KnownSpace& knownSpace() const { return *known_; }
  double resolution() const { return params_.resolution; }

  bool keyOf(const Vec3& point, Key& key) const;
  Vec3 centerOf(const Key& key) const;
  VoxelState state(const Key& key) const;
  VoxelState state(const Vec3& point) const;
  bool isRoi(const Key& key) const;
  /// All ROI voxels (occupied, ROI log-odds above the threshold).
  const KeySet& roiVoxels() const { return roi_voxels_; }

  /// Free voxels that are 6-neighbours of an ROI voxel and have an unknown 6-neighbour; only those
  /// inside `box` when given.
  std::vector<Key> roiFrontiers(const Aabb* box = nullptr) const;
  /// Free voxels inside `box` with an unknown and an occupied 6-neighbour.
  std::vector<Key> generalFrontiers(const Aabb& box) const;
  /// Dense copy of the states inside `box` (plus one voxel of margin).
  DenseRegion snapshot(const Aabb& box) const;

  /// One cell met by a ray walk.
  struct RayCell {
    Key key;
    VoxelState state = VoxelState::Unknown;
    bool roi = false;
  };
  /// Walks the voxels from `origin` towards `end` (OctoMap's ray voxels, then the end voxel) and
  /// calls `visit(cell)` for each, stopping after the first occupied one or when `visit` returns
  /// false. Returns the number of cells visited (0 when a point is outside the map's range). This
  /// is the tree-search walk, one lookup per cell; planners that cast many rays into one region
  /// should take a `snapshot` first.
  std::size_t walkRay(const Vec3& origin, const Vec3& end, const std::function<bool(const RayCell&)>& visit) const;

  /// The paper's proximity weight of an *unknown* voxel at `point`:
  /// w = 0.5 + 0.5·(d_max − d)/d_max within d_max of a known ROI, else 0.5. (Known voxels weigh 0;
  /// that is the caller's business because it knows the state.)
  double proximityWeight(const Vec3& point) const;
  /// A dense copy of the proximity weights (see ProximityGrid).
  ProximityGrid proximityGrid() const;
  /// Distance, on the proximity grid, from the cell of `point` to the nearest cell holding an ROI
  /// voxel (between cell centres, as the reference's 5 cm grid); ∞ beyond d_max.
  double proximityDistance(const Vec3& point) const;

  /// ROI clusters of at least `min_voxels` voxels, largest first.
  std::vector<RoiCluster> clusters(std::size_t min_voxels = 10) const;
  MapCounts counts() const;
  /// Bytes of the tree (OcTree::memoryUsage) and of the known-space chunks beside it: what the
  /// map's size costs (the ROI set and proximity field, a few per cent more, are left out).
  std::size_t memoryBytes() const;

  /// Saves the tree (.ot, both values) atomically.
  void save(const std::filesystem::path& path) const;
  /// Loads an .ot written by save; rebuilds the ROI set and the proximity field.
  static RoiMap load(const std::filesystem::path& path, MapParams params = {});
  /// Standard OcTree binary (.bt) for octovis.
  void exportBinaryOcTree(const std::filesystem::path& path) const;
  /// Every occupied voxel (leaves larger than a voxel expanded), in the tree's leaf order.
  std::vector<OccupiedVoxel> occupiedVoxels() const;

 private:
  void applyTransitions(const std::vector<RoiTransition>& transitions);
  void rebuildDerived();
  void addToProximity(std::uint64_t cell);
  /// How many proximity cells d_max reaches.
  int proximityReach() const;
  std::uint64_t proximityCell(const Vec3& point) const;

  MapParams params_;
  std::uint64_t identity_ = 0;  ///< new on construction and on clear()
  MapChangeLog changes_;
  std::unique_ptr<RoiOcTree> tree_;
  std::unique_ptr<FrameInserter> inserter_;
  std::unique_ptr<KnownSpace> known_;
  KeySet roi_voxels_;
  std::unordered_map<std::uint64_t, std::uint32_t> roi_cells_;  // proximity cell → ROI voxels in it
  std::unordered_map<std::uint64_t, float> proximity_;          // proximity cell → distance to nearest ROI cell
};

/// Follows a map's changes for something derived from it and kept beside it (the motion
/// planner's obstacle grid, a trial's voxel history): each `advance` says where the map changed
/// since the previous one, so the derived thing is redone only there. A value type.
class MapChangeCursor {
 public:
  /// The box holding every change since the last call (empty: none), or nullopt when the derived
  /// thing must be redone from the whole map: the first call, another map than last time, a
  /// change everywhere, or more changes than the log keeps.
  std::optional<Aabb> advance(const RoiMap& map);

 private:
  std::uint64_t identity_ = 0;  ///< the map followed (0 = none yet)
  std::uint64_t revision_ = 0;  ///< its revision at the last call
};

}  // namespace fruitcover::map
