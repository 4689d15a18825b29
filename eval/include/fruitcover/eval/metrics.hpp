#pragma once
/// @file
/// Fruit coverage metrics: the paper's detected ROIs and covered ROI volume (REFERENCE §7), and
/// ours for fruit size estimation (surface coverage, centre error, box-volume accuracy).

#include "fruitcover/map/roi_map.hpp"
#include "fruitcover/scene/ground_truth.hpp"

#include <optional>
#include <vector>

namespace fruitcover::eval {

/// Metric parameters (REFERENCE §7).
struct MetricParams {
  std::size_t min_cluster_voxels = 10;  ///< clusters smaller than this are not detections
  double match_distance = 0.2;          ///< centre distance below which a cluster may match a fruit (m)
};

/// Per ground-truth fruit.
struct FruitScore {
  int fruit_id = 0;
  bool detected = false;              ///< matched one-to-one to a cluster
  double center_error = 0.0;          ///< m, when detected
  double box_volume_accuracy = 0.0;   ///< 1 − |V_det − V_gt| / V_gt, when detected (may be < 0)
  double surface_coverage = 0.0;      ///< share of its surface voxels that the map holds as ROI
};

/// All metrics of one map against the ground truth.
struct Metrics {
  int detected_rois = 0;              ///< the paper's "detected ROIs": matched fruits
  int gt_fruits = 0;
  int clusters = 0;                   ///< clusters of at least min_cluster_voxels
  double covered_roi_volume = 0.0;    ///< the paper's: |∪ cluster boxes ∩ ∪ fruit boxes| / |∪ fruit boxes|
  double mean_surface_coverage = 0.0; ///< over all fruits
  double mean_center_error = 0.0;     ///< over detected fruits (0 when none)
  double mean_box_volume_accuracy = 0.0;  ///< over detected fruits (0 when none)
  std::vector<FruitScore> fruits;
};

/// Matches clusters to fruits one-to-one, greedily by ascending centre distance, accepting only
/// pairs closer than `max_distance`; returns, per fruit, the index of its cluster or −1.
std::vector<int> matchClusters(const std::vector<map::RoiCluster>& clusters, const std::vector<scene::Fruit>& fruits,
                               double max_distance);

/// Computes every metric of `map` against `truth`.
Metrics evaluate(const map::RoiMap& map, const scene::GroundTruth& truth, const MetricParams& params = {});

}  // namespace fruitcover::eval
