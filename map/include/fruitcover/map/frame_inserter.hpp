#pragma once
/// @file
/// Fast insertion of one scan into a RoiOcTree, with the same result as OctoMap's
/// insertPointCloud (free space along every ray, a hit at its end voxel, occupied preferred over
/// free) plus the ROI update at the endpoints.

#include "fruitcover/map/known_space.hpp"
#include "fruitcover/map/roi_octree.hpp"

#include <octomap/OcTreeKey.h>

#include <Eigen/Core>

#include <cstdint>
#include <span>
#include <vector>

namespace fruitcover::map {

/// A voxel whose ROI status changed during an insertion.
struct RoiTransition {
  octomap::OcTreeKey key;
  bool now_roi = false;
};

/// Figures of one insertion.
struct InsertStats {
  std::size_t points = 0;
  std::size_t free_updates = 0;      ///< distinct voxels updated as free
  std::size_t occupied_updates = 0;  ///< distinct endpoint voxels
  std::size_t roi_updates = 0;       ///< endpoint voxels with an ROI point
  std::size_t skipped_points = 0;    ///< non-finite, outside the tree or beyond max range
  std::size_t ray_steps = 0;         ///< keys the ray walks visited, with repeats (the walk's work)
  double raycast_ms = 0.0;
  double update_ms = 0.0;
  double proximity_ms = 0.0;  ///< ROI set and proximity field upkeep (RoiMap)
};

/// Rules of the ROI value (REFERENCE §4).
struct RoiUpdateRule {
  float hit = 0.847f;    ///< added for an ROI point (log-odds of 0.7)
  float miss = -0.405f;  ///< added for a non-ROI point (log-odds of 0.4)
  float threshold = 0.0f;  ///< a voxel is ROI when occupied and its ROI log-odds exceed this
};

/// Inserts scans into one tree. Keeps its scratch buffers between calls (not thread-safe itself;
/// it uses all cores internally through TBB). Hand-written instead of insertPointCloud because the
/// stock path spends its time in per-step KeyRay vectors, unordered_set inserts and one root-to-leaf
/// descent per voxel; here rays are walked straight into per-chunk bitmaps of 8³-voxel bricks,
/// de-duplicated by bit-OR, sorted once in Morton order and applied in one descent of the tree.
/// The ray walk replicates OcTreeBaseImpl::computeRayKeys step for step, so the voxels are the same.
class FrameInserter {
 public:
  FrameInserter();
  ~FrameInserter();
  FrameInserter(const FrameInserter&) = delete;
  FrameInserter& operator=(const FrameInserter&) = delete;

  /// Inserts `points` seen from `origin`; `roi` (empty, or one flag per point) marks fruit points.
  /// Points farther than `max_range` (< 0: no limit of the caller's) or than 15 m are skipped and
  /// counted, unlike OctoMap which clears their ray up to the range: cameras here see 3 m, and the
  /// bound keeps the per-frame brick index small. ROI status changes are appended to
  /// `transitions` when it is not null; `known` (when not null) receives the new state of every
  /// voxel the update touched.
  InsertStats insert(RoiOcTree& tree, const Eigen::Vector3d& origin, std::span<const Eigen::Vector3f> points,
                     std::span<const std::uint8_t> roi, const RoiUpdateRule& rule, double max_range,
                     std::vector<RoiTransition>* transitions, KnownSpace* known = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Calls `visit(key)` for every voxel OctoMap's computeRayKeys would put in the KeyRay from
/// `origin` to `end` (origin voxel included, end voxel excluded). Returns false when either point
/// is outside the tree. Exposed for tests and for the planners' ray walks.
template <class Visit>
bool walkRayKeys(const RoiOcTree& tree, const octomap::point3d& origin, const octomap::point3d& end, Visit&& visit);

}  // namespace fruitcover::map

#include "fruitcover/map/ray_walk_impl.hpp"
