#pragma once
/// @file
/// Candidate viewpoints around ROI frontiers (paper "ROI Targeted Sampling") and general frontiers
/// (paper "Exploration Sampling").

#include "fruitcover/core/rng.hpp"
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

/// Unit vector pointing away from the occupied 26-neighbours of `key` (zero when none or when they
/// balance out).
Vec3 surfaceNormal(const map::RoiMap& map, const map::Key& key);

}  // namespace fruitcover::planning
