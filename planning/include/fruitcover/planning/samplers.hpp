#pragma once
/// @file
/// Candidate viewpoints around ROI frontiers (paper "ROI Targeted Sampling") and general frontiers
/// (paper "Exploration Sampling").

#include "fruitcover/core/rng.hpp"
#include "fruitcover/fruits/fruit_instances.hpp"
#include "fruitcover/map/roi_map.hpp"
#include "fruitcover/planning/interfaces.hpp"
#include "fruitcover/planning/viewpoint.hpp"

#include <vector>

namespace fruitcover::planning {

/// Sampling parameters (REFERENCE §5 defaults).
struct SamplingParams {
  int roi_attempts = 100;         ///< ROI-targeted draws per round
  int exploration_targets = 100;  ///< distinct general frontiers per round
  double min_distance = 0.3;      ///< camera distance from its target (m)
  double max_distance = 0.5;
  /// Shape-aware draws per round (0: none): cameras facing the unseen side of a fitted fruit.
  int shape_attempts = 0;
  double shape_max_seen = 0.9;    ///< … of fruits with at most this share of their surface seen
};

/// Why candidates were dropped, for reports and tests.
struct SamplingStats {
  int drawn = 0;
  int outside_map = 0;
  int in_occupied = 0;
  int outside_workspace = 0;
  int occluded = 0;
  int unreachable = 0;
  int kept = 0;
};

/// A direction drawn uniformly on the unit sphere.
Vec3 randomDirection(Rng& rng);

/// True when no occupied voxel lies on the segment from `from` to `to` (the voxels of both ends
/// included): the camera at one end sees the other.
bool lineOfSightFree(const map::RoiMap& map, const Vec3& from, const Vec3& to);

/// ROI-targeted sampling: `roi_attempts` draws of a random ROI frontier as target and a camera at a
/// uniformly random direction and distance U[min, max] from it, kept when the camera is in free or
/// unknown space, in the workspace, sees the target (no occupied voxel between) and the upright
/// view is reachable.
std::vector<Viewpoint> sampleRoiTargeted(const map::RoiMap& map, const std::vector<map::Key>& roi_frontiers,
                                         const RobotInterface& robot, const SamplingParams& params, Rng& rng,
                                         SamplingStats* stats = nullptr);

/// Exploration sampling: up to `exploration_targets` distinct general frontiers, each with a camera
/// U[min, max] along the local surface normal (away from the occupied 26-neighbours) looking back,
/// kept on the same tests as ROI-targeted candidates.
std::vector<Viewpoint> sampleExploration(const map::RoiMap& map, const std::vector<map::Key>& frontiers,
                                         const RobotInterface& robot, const SamplingParams& params, Rng& rng,
                                         SamplingStats* stats = nullptr);

/// Shape-aware sampling (next best view at a fitted fruit's unseen side, as Menon et al. 2022):
/// `shape_attempts` draws, each of a fruit instance with at most `shape_max_seen` of its surface
/// seen and a camera U[min, max] beyond its surface in a direction within 45° of the mean unseen
/// direction, looking at its centre; kept on the tests of the other samplers (the line of sight
/// to the surface point facing the camera). Fruits whose unseen part leans nowhere (seen round a
/// ring) are skipped.
std::vector<Viewpoint> sampleShapeAware(const map::RoiMap& map, const std::vector<fruits::FruitInstance>& fruits,
                                        const RobotInterface& robot, const SamplingParams& params, Rng& rng,
                                        SamplingStats* stats = nullptr);

/// Unit vector pointing away from the occupied 26-neighbours of `key` (zero when none or when they
/// balance out).
Vec3 surfaceNormal(const map::RoiMap& map, const map::Key& key);

}  // namespace fruitcover::planning
