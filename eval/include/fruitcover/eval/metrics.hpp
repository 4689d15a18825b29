#pragma once
/// @file
/// Fruit coverage metrics. The paper's names (detected ROIs, covered ROI volume, and what the
/// authors also logged) are computed exactly as the authors' published evaluator computes them
/// (REFERENCE §7); ours for fruit size estimation keep their own names (surface coverage, centre
/// error against the mesh, box-volume accuracy against the mesh's box).

#include "fruitcover/fruits/fruit_map.hpp"
#include "fruitcover/map/roi_map.hpp"
#include "fruitcover/outputs/metrics_table.hpp"
#include "fruitcover/scene/ground_truth.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace fruitcover::eval {

/// Metric parameters (REFERENCE §7).
struct MetricParams {
  std::size_t min_cluster_voxels = 10;  ///< clusters smaller than this are not detections
  double match_distance = 0.2;          ///< centre distance up to which a cluster may match a fruit (m)
  /// Centre distance up to which a fruit instance may match a fruit (m): well inside the smallest
  /// fruit here (5 cm across), so an instance spanning two touching fruits matches neither.
  double instance_match_distance = 0.025;
};

/// An axis-aligned box as the authors' evaluator describes fruits and clusters: a centre and the
/// extent of the voxel centres (max − min, one voxel less than the voxels' outer extent), with
/// the inclusive key range [lo, hi] from key(centre − size/2) to key(centre + size/2).
struct PaperBox {
  Vec3 center = Vec3::Zero();
  Vec3 size = Vec3::Zero();
  Eigen::Vector3i lo = Eigen::Vector3i::Zero();
  Eigen::Vector3i hi = Eigen::Vector3i::Zero();

  /// The authors' volume: the product of the three sizes (m³; 0 for a flat box).
  double volume() const { return size.prod(); }
};

/// Per ground-truth fruit.
struct FruitScore {
  int fruit_id = 0;
  bool detected = false;              ///< matched one-to-one to a cluster (the authors' matching)
  int cluster = -1;                   ///< index into the evaluated clusters, when detected
  double match_distance = 0.0;        ///< m, the authors' centre distance (cluster mean to voxel-box middle)
  double volume_accuracy = 0.0;       ///< the authors' 1 − |V_det − V_gt| / V_gt of the PaperBoxes (may be < 0)
  double center_error = 0.0;          ///< m, ours: cluster mean to the mesh's box centre
  double box_volume_accuracy = 0.0;   ///< ours: 1 − |V_det − V_gt| / V_gt, voxel cubes vs the mesh's box
  double surface_coverage = 0.0;      ///< share of its surface voxels that the map holds as ROI
  // By instance (fruitcover's own fruit list).
  double true_volume = 0.0;           ///< m³, enclosed by its mesh
  int instance = 0;                   ///< id of the instance matched one-to-one to it (0 = none)
  double instance_center_error = 0.0; ///< m, fitted centre to the mesh's box centre
  double instance_volume_error = 0.0; ///< |V_fit − V_mesh| / V_mesh
};

/// Per fruit instance of the map.
struct InstanceScore {
  int id = 0;
  int fruit_id = 0;  ///< matched fruit (0 = a false positive)
  double center_error = 0.0;  ///< m, when matched
  double volume_error = 0.0;  ///< relative, when matched
};

/// All metrics of one map against the ground truth: the scalar ones (declared once, with
/// metrics.csv's columns, in outputs::MetricValues) and the per-fruit and per-instance scores.
struct Metrics : outputs::MetricValues {
  std::vector<FruitScore> fruits;
  std::vector<InstanceScore> instance_scores;  ///< in the order of FruitMap::fruitInstances
};

/// The volume a closed triangle surface encloses (divergence theorem; m³ for metre vertices).
/// Meshes that are not quite closed give the volume of their cone from the origin; the absolute
/// value is returned so that the winding does not matter.
double enclosedVolume(const std::vector<std::array<Vec3, 3>>& triangles);

/// Matches clusters to fruits one-to-one as the authors do: every (fruit, cluster) pair by
/// ascending centre distance (ties by fruit, then cluster index), stopping at the first pair
/// farther than `max_distance`, accepting a pair when neither side is taken. Returns, per fruit,
/// the index of its cluster or −1.
std::vector<int> matchCentres(const std::vector<Vec3>& fruit_centres, const std::vector<Vec3>& cluster_centres,
                              double max_distance);

/// The authors' box of a cluster: centre = mean of the voxel centres, size = their extent.
PaperBox clusterBox(const map::RoiMap& map, const map::RoiCluster& cluster);

/// The authors' box of a fruit at `resolution`: its triangles voxelised in its plant's frame,
/// shifted by the plant's position in whole voxels; centre = middle of the voxel centres' box.
PaperBox fruitBox(const scene::Fruit& fruit, double resolution);

/// Evaluates maps of one resolution against one ground truth; the fruits' voxelisations are
/// computed once, so a trial evaluates after every motion at the cost of the map's side only.
class Evaluator {
 public:
  Evaluator(const scene::GroundTruth& truth, double resolution, const MetricParams& params = {});

  /// Every metric of `map` (whose resolution must be the evaluator's).
  Metrics evaluate(const fruits::FruitMap& map) const;

  const std::vector<PaperBox>& fruitBoxes() const { return fruit_boxes_; }

 private:
  /// The paper's metrics (clusters, covered ROI volume, surface coverage, matches by cluster).
  Metrics paperMetrics(const map::RoiMap& map) const;
  /// Adds the metrics by fruit instance to `m`.
  void evaluateInstances(const std::vector<fruits::FruitInstance>& instances, Metrics& m) const;

  const scene::GroundTruth* truth_;
  double resolution_;
  MetricParams params_;
  std::vector<PaperBox> fruit_boxes_;
  std::vector<double> true_volumes_;
  std::vector<std::uint64_t> truth_cells_;                 ///< sorted, unique packed keys
  std::vector<std::vector<Vec3>> surface_voxel_centres_;   ///< per fruit, world frame
};

/// Computes every metric of `map` against `truth` (an Evaluator used once).
Metrics evaluate(const fruits::FruitMap& map, const scene::GroundTruth& truth, const MetricParams& params = {});

/// fruits.csv's text: one row per fruit instance (id, fitted centre, semi-axes, exponents, volume,
/// voxels, surface seen, fit RMS) with the fruit it matched and its errors, from `scores` in the
/// instances' order (empty columns where there is no score or no match, as on a real robot).
std::string fruitsCsv(const std::vector<fruits::FruitInstance>& instances, const std::vector<InstanceScore>& scores = {});

}  // namespace fruitcover::eval
