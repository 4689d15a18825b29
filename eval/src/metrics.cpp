#include "fruitcover/eval/metrics.hpp"

#include <fmt/format.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

namespace fruitcover::eval {
namespace {

// A voxel index as one sortable integer: 21 bits per axis, offset so that indices within
// ±2^20 voxels (10 km at 1 cm) are non-negative.
std::uint64_t pack(int x, int y, int z) {
  constexpr std::int64_t kOffset = 1 << 20;
  return (static_cast<std::uint64_t>(x + kOffset) << 42) | (static_cast<std::uint64_t>(y + kOffset) << 21) |
         static_cast<std::uint64_t>(z + kOffset);
}

// OctoMap's coordToKey without the tree offset: floor(coordinate × (1 / resolution)), which is
// what the authors' evaluator calls for the box ends.
Eigen::Vector3i keyOf(const Vec3& p, double resolution) {
  const double factor = 1.0 / resolution;
  return (p * factor).array().floor().cast<int>();
}

Vec3 centreOf(const Eigen::Vector3i& index, double resolution) {
  return (index.cast<double>() + Vec3::Constant(0.5)) * resolution;
}

// The box of a set of voxel centres, centred on `centre`.
PaperBox boxAround(const Vec3& centre, const Vec3& min_centre, const Vec3& max_centre, double resolution) {
  PaperBox box;
  box.center = centre;
  box.size = max_centre - min_centre;
  box.lo = keyOf(centre - 0.5 * box.size, resolution);
  box.hi = keyOf(centre + 0.5 * box.size, resolution);
  return box;
}

void appendCells(const PaperBox& box, std::vector<std::uint64_t>& cells) {
  for (int x = box.lo.x(); x <= box.hi.x(); ++x) {
    for (int y = box.lo.y(); y <= box.hi.y(); ++y) {
      for (int z = box.lo.z(); z <= box.hi.z(); ++z) cells.push_back(pack(x, y, z));
    }
  }
}

void sortUnique(std::vector<std::uint64_t>& cells) {
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
}

bool contains(const std::vector<std::uint64_t>& sorted, std::uint64_t cell) {
  return std::binary_search(sorted.begin(), sorted.end(), cell);
}

double accuracy(double detected, double truth) { return truth > 0.0 ? 1.0 - std::abs(detected - truth) / truth : 0.0; }

}  // namespace

std::vector<int> matchCentres(const std::vector<Vec3>& fruit_centres, const std::vector<Vec3>& cluster_centres,
                              double max_distance) {
  // Only pairs within reach are kept and sorted: a row's thousands of fruits and clusters make
  // millions of pairs, nearly all too far apart to match (the greedy order is the same).
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t f = 0; f < fruit_centres.size(); ++f) {
    for (std::size_t c = 0; c < cluster_centres.size(); ++c) {
      const double distance = (cluster_centres[c] - fruit_centres[f]).norm();
      if (distance <= max_distance) pairs.emplace_back(distance, f, c);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> fruit_to_cluster(fruit_centres.size(), -1);
  std::vector<bool> cluster_taken(cluster_centres.size(), false);
  for (const auto& [distance, f, c] : pairs) {
    if (fruit_to_cluster[f] < 0 && !cluster_taken[c]) {
      fruit_to_cluster[f] = static_cast<int>(c);
      cluster_taken[c] = true;
    }
  }
  return fruit_to_cluster;
}

PaperBox clusterBox(const map::RoiMap& map, const map::RoiCluster& cluster) {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  Vec3 sum = Vec3::Zero();
  for (const map::Key& key : cluster.voxels) {
    const Vec3 c = map.centerOf(key);
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
    sum += c;
  }
  const Vec3 mean = cluster.voxels.empty() ? Vec3::Zero() : Vec3(sum / static_cast<double>(cluster.voxels.size()));
  return boxAround(mean, cluster.voxels.empty() ? mean : lo, cluster.voxels.empty() ? mean : hi, map.resolution());
}

PaperBox fruitBox(const scene::Fruit& fruit, double resolution) {
  scene::Fruit local = fruit;
  for (auto& triangle : local.triangles) {
    for (Vec3& p : triangle) p -= fruit.plant_origin;
  }
  const Eigen::Vector3i offset = keyOf(fruit.plant_origin, resolution);
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  for (const scene::VoxelIndex& v : local.surfaceVoxels(resolution)) {
    const Vec3 c = centreOf(v + offset, resolution);
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  if (!lo.allFinite()) return boxAround(fruit.center, fruit.center, fruit.center, resolution);
  return boxAround(0.5 * (lo + hi), lo, hi, resolution);
}

double enclosedVolume(const std::vector<std::array<Vec3, 3>>& triangles) {
  // Centred on the first vertex: the same value for a closed surface, less cancellation.
  if (triangles.empty()) return 0.0;
  const Vec3 o = triangles.front()[0];
  double six_volume = 0.0;
  for (const auto& t : triangles) six_volume += (t[0] - o).dot((t[1] - o).cross(t[2] - o));
  return std::abs(six_volume) / 6.0;
}

Evaluator::Evaluator(const scene::GroundTruth& truth, double resolution, const MetricParams& params)
    : truth_(&truth), resolution_(resolution), params_(params) {
  for (const scene::Fruit& fruit : truth.fruits) {
    true_volumes_.push_back(enclosedVolume(fruit.triangles));
    fruit_boxes_.push_back(fruitBox(fruit, resolution));
    appendCells(fruit_boxes_.back(), truth_cells_);
    std::vector<Vec3> centres;
    for (const scene::VoxelIndex& v : fruit.surfaceVoxels(resolution)) centres.push_back(centreOf(v, resolution));
    surface_voxel_centres_.push_back(std::move(centres));
  }
  sortUnique(truth_cells_);
}

Metrics Evaluator::evaluate(const fruits::FruitMap& fruit_map) const {
  // The fruit instances and the paper's metrics read the map and nothing else, so they are found
  // side by side (after every motion of a long row both walk every ROI voxel).
  std::vector<fruits::FruitInstance> instances;
  Metrics m;
  tbb::this_task_arena::isolate([&] {
    tbb::parallel_invoke([&] { instances = fruit_map.fruitInstances(); }, [&] { m = paperMetrics(fruit_map.roi()); });
  });
  evaluateInstances(instances, m);
  return m;
}

Metrics Evaluator::paperMetrics(const map::RoiMap& map) const {
  const scene::GroundTruth& truth = *truth_;
  Metrics m;
  const std::vector<map::RoiCluster> clusters = map.clusters(params_.min_cluster_voxels);
  m.clusters = static_cast<int>(clusters.size());
  m.gt_fruits = static_cast<int>(truth.fruits.size());

  std::vector<PaperBox> cluster_boxes;
  std::vector<std::uint64_t> cluster_cells;
  for (const map::RoiCluster& cluster : clusters) {
    cluster_boxes.push_back(clusterBox(map, cluster));
    appendCells(cluster_boxes.back(), cluster_cells);
  }
  sortUnique(cluster_cells);
  const auto inside = static_cast<std::size_t>(std::count_if(
      cluster_cells.begin(), cluster_cells.end(), [&](std::uint64_t cell) { return contains(truth_cells_, cell); }));
  m.covered_roi_volume =
      truth_cells_.empty() ? 0.0 : static_cast<double>(inside) / static_cast<double>(truth_cells_.size());
  m.false_roi_volume = cluster_cells.empty() ? 0.0
                                             : static_cast<double>(cluster_cells.size() - inside) /
                                                   static_cast<double>(cluster_cells.size());
  for (const map::Key& key : map.roiVoxels()) {
    const Eigen::Vector3i index = keyOf(map.centerOf(key), resolution_);
    (contains(truth_cells_, pack(index.x(), index.y(), index.z())) ? m.roi_voxels_inside : m.roi_voxels_outside) += 1;
  }

  std::vector<Vec3> fruit_centres;
  for (const PaperBox& box : fruit_boxes_) fruit_centres.push_back(box.center);
  std::vector<Vec3> cluster_centres;
  for (const PaperBox& box : cluster_boxes) cluster_centres.push_back(box.center);
  const std::vector<int> match = matchCentres(fruit_centres, cluster_centres, params_.match_distance);

  double coverage_sum = 0.0;
  double distance_sum = 0.0;
  double accuracy_sum = 0.0;
  double error_sum = 0.0;
  double box_accuracy_sum = 0.0;
  for (std::size_t i = 0; i < truth.fruits.size(); ++i) {
    const scene::Fruit& fruit = truth.fruits[i];
    FruitScore score;
    score.fruit_id = fruit.id;
    const std::vector<Vec3>& surface = surface_voxel_centres_[i];
    const auto seen = std::count_if(surface.begin(), surface.end(), [&](const Vec3& c) {
      map::Key key;
      return map.keyOf(c, key) && map.isRoi(key);
    });
    score.surface_coverage = surface.empty() ? 0.0 : static_cast<double>(seen) / static_cast<double>(surface.size());
    coverage_sum += score.surface_coverage;
    if (match[i] >= 0) {
      const auto c = static_cast<std::size_t>(match[i]);
      score.detected = true;
      score.cluster = match[i];
      score.match_distance = (cluster_boxes[c].center - fruit_boxes_[i].center).norm();
      score.volume_accuracy = accuracy(cluster_boxes[c].volume(), fruit_boxes_[i].volume());
      score.center_error = (clusters[c].center - fruit.center).norm();
      score.box_volume_accuracy = accuracy(clusters[c].box.size().prod(), fruit.box.size().prod());
      ++m.detected_rois;
      m.detected_rois_ma0 += score.volume_accuracy > 0.0 ? 1 : 0;
      m.detected_rois_ma50 += score.volume_accuracy > 0.5 ? 1 : 0;
      distance_sum += score.match_distance;
      accuracy_sum += score.volume_accuracy;
      error_sum += score.center_error;
      box_accuracy_sum += score.box_volume_accuracy;
    }
    m.fruits.push_back(score);
  }
  m.false_positive_clusters = m.clusters - m.detected_rois;
  m.mean_surface_coverage = truth.fruits.empty() ? 0.0 : coverage_sum / static_cast<double>(truth.fruits.size());
  if (m.detected_rois > 0) {
    m.mean_match_distance = distance_sum / m.detected_rois;
    m.mean_volume_accuracy = accuracy_sum / m.detected_rois;
    m.mean_center_error = error_sum / m.detected_rois;
    m.mean_box_volume_accuracy = box_accuracy_sum / m.detected_rois;
  }
  return m;
}

void Evaluator::evaluateInstances(const std::vector<fruits::FruitInstance>& instances, Metrics& m) const {
  m.instances = static_cast<int>(instances.size());
  std::vector<Vec3> fruit_centres;
  for (const scene::Fruit& fruit : truth_->fruits) fruit_centres.push_back(fruit.center);
  std::vector<Vec3> instance_centres;
  for (const fruits::FruitInstance& instance : instances) instance_centres.push_back(instance.center());
  const std::vector<int> match = matchCentres(fruit_centres, instance_centres, params_.instance_match_distance);
  m.instance_scores.resize(instances.size());
  for (std::size_t k = 0; k < instances.size(); ++k) m.instance_scores[k].id = instances[k].id;
  double error_sum = 0.0;
  double volume_error_sum = 0.0;
  for (std::size_t i = 0; i < m.fruits.size(); ++i) {
    FruitScore& score = m.fruits[i];
    score.true_volume = true_volumes_[i];
    if (match[i] < 0) continue;
    const fruits::FruitInstance& instance = instances[static_cast<std::size_t>(match[i])];
    score.instance = instance.id;
    score.instance_center_error = (instance.center() - truth_->fruits[i].center).norm();
    score.instance_volume_error = score.true_volume > 0.0 ? std::abs(instance.volume - score.true_volume) / score.true_volume : 0.0;
    InstanceScore& is = m.instance_scores[static_cast<std::size_t>(match[i])];
    is.fruit_id = score.fruit_id;
    is.center_error = score.instance_center_error;
    is.volume_error = score.instance_volume_error;
    ++m.detected_fruits;
    error_sum += score.instance_center_error;
    volume_error_sum += score.instance_volume_error;
  }
  m.false_positive_instances = m.instances - m.detected_fruits;
  if (m.detected_fruits > 0) {
    m.mean_instance_center_error = error_sum / m.detected_fruits;
    m.mean_instance_volume_error = volume_error_sum / m.detected_fruits;
  }
}

Metrics evaluate(const fruits::FruitMap& map, const scene::GroundTruth& truth, const MetricParams& params) {
  return Evaluator(truth, map.roi().resolution(), params).evaluate(map);
}

std::string fruitsCsv(const std::vector<fruits::FruitInstance>& instances, const std::vector<InstanceScore>& scores) {
  std::string csv =
      "id,center_x,center_y,center_z,axis_a,axis_b,axis_c,epsilon1,epsilon2,volume_m3,voxels,surface_seen,fit_rms_m,"
      "fruit_id,center_error_m,volume_error\n";
  for (std::size_t k = 0; k < instances.size(); ++k) {
    const fruits::FruitInstance& f = instances[k];
    const InstanceScore score = k < scores.size() ? scores[k] : InstanceScore{};
    csv += fmt::format("{},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.4f},{:.4f},{:.9f},{},{:.4f},{:.6f},{},", f.id,
                       f.shape.center.x(), f.shape.center.y(), f.shape.center.z(), f.shape.axes.x(), f.shape.axes.y(),
                       f.shape.axes.z(), f.shape.epsilon1, f.shape.epsilon2, f.volume, f.voxels.size(), f.surface_seen,
                       f.fit_rms, score.fruit_id);
    csv += score.fruit_id != 0 ? fmt::format("{:.6f},{:.6f}\n", score.center_error, score.volume_error) : std::string(",\n");
  }
  return csv;
}

}  // namespace fruitcover::eval
