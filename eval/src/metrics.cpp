#include "fruitcover/eval/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace fruitcover::eval {
namespace {

// Voxel index range [lo, hi] of the cells whose centres lie in `box` at resolution r.
std::pair<Eigen::Vector3i, Eigen::Vector3i> cellsOf(const Aabb& box, double r) {
  const Eigen::Vector3i lo = (box.min / r - Vec3::Constant(0.5)).array().ceil().cast<int>();
  const Eigen::Vector3i hi = (box.max / r - Vec3::Constant(0.5)).array().floor().cast<int>();
  return {lo, hi};
}

bool centreInside(const Eigen::Vector3i& cell, double r, const Aabb& box) {
  return box.contains((cell.cast<double>() + Vec3::Constant(0.5)) * r);
}

}  // namespace

std::vector<int> matchClusters(const std::vector<map::RoiCluster>& clusters, const std::vector<scene::Fruit>& fruits,
                               double max_distance) {
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    for (std::size_t f = 0; f < fruits.size(); ++f) {
      const double d = (clusters[c].center - fruits[f].center).norm();
      if (d < max_distance) {
        pairs.emplace_back(d, f, c);
      }
    }
  }
  std::sort(pairs.begin(), pairs.end());  // ties by fruit, then cluster index: deterministic
  std::vector<int> fruit_to_cluster(fruits.size(), -1);
  std::vector<bool> cluster_used(clusters.size(), false);
  for (const auto& [d, f, c] : pairs) {
    if (fruit_to_cluster[f] < 0 && !cluster_used[c]) {
      fruit_to_cluster[f] = static_cast<int>(c);
      cluster_used[c] = true;
    }
  }
  return fruit_to_cluster;
}

Metrics evaluate(const map::RoiMap& map, const scene::GroundTruth& truth, const MetricParams& params) {
  Metrics m;
  const double r = map.resolution();
  const std::vector<map::RoiCluster> clusters = map.clusters(params.min_cluster_voxels);
  m.clusters = static_cast<int>(clusters.size());
  m.gt_fruits = static_cast<int>(truth.fruits.size());
  const std::vector<int> match = matchClusters(clusters, truth.fruits, params.match_distance);

  // Covered ROI volume on the map's voxel grid, over the cells of the fruits' union.
  Aabb all;
  for (const scene::Fruit& f : truth.fruits) {
    all.extend(f.box.min);
    all.extend(f.box.max);
  }
  std::size_t gt_cells = 0;
  std::size_t covered_cells = 0;
  if (!truth.fruits.empty()) {
    const auto [lo, hi] = cellsOf(all, r);
    for (int z = lo.z(); z <= hi.z(); ++z) {
      for (int y = lo.y(); y <= hi.y(); ++y) {
        for (int x = lo.x(); x <= hi.x(); ++x) {
          const Eigen::Vector3i cell(x, y, z);
          const bool in_gt = std::any_of(truth.fruits.begin(), truth.fruits.end(),
                                         [&](const scene::Fruit& f) { return centreInside(cell, r, f.box); });
          if (!in_gt) {
            continue;
          }
          ++gt_cells;
          covered_cells += std::any_of(clusters.begin(), clusters.end(),
                                       [&](const map::RoiCluster& c) { return centreInside(cell, r, c.box); })
                               ? 1
                               : 0;
        }
      }
    }
  }
  m.covered_roi_volume = gt_cells > 0 ? static_cast<double>(covered_cells) / static_cast<double>(gt_cells) : 0.0;

  double coverage_sum = 0.0;
  double error_sum = 0.0;
  double accuracy_sum = 0.0;
  for (std::size_t i = 0; i < truth.fruits.size(); ++i) {
    const scene::Fruit& fruit = truth.fruits[i];
    FruitScore score;
    score.fruit_id = fruit.id;
    const std::vector<scene::VoxelIndex> surface = fruit.surfaceVoxels(r);
    std::size_t seen = 0;
    for (const scene::VoxelIndex& v : surface) {
      map::Key key;
      if (map.keyOf((v.cast<double>() + Vec3::Constant(0.5)) * r, key) && map.isRoi(key)) {
        ++seen;
      }
    }
    score.surface_coverage = surface.empty() ? 0.0 : static_cast<double>(seen) / static_cast<double>(surface.size());
    if (match[i] >= 0) {
      const map::RoiCluster& c = clusters[static_cast<std::size_t>(match[i])];
      score.detected = true;
      score.center_error = (c.center - fruit.center).norm();
      const double v_gt = fruit.box.size().prod();
      const double v_det = c.box.size().prod();
      score.box_volume_accuracy = v_gt > 0.0 ? 1.0 - std::abs(v_det - v_gt) / v_gt : 0.0;
      ++m.detected_rois;
      error_sum += score.center_error;
      accuracy_sum += score.box_volume_accuracy;
    }
    coverage_sum += score.surface_coverage;
    m.fruits.push_back(score);
  }
  m.mean_surface_coverage = truth.fruits.empty() ? 0.0 : coverage_sum / static_cast<double>(truth.fruits.size());
  m.mean_center_error = m.detected_rois > 0 ? error_sum / m.detected_rois : 0.0;
  m.mean_box_volume_accuracy = m.detected_rois > 0 ? accuracy_sum / m.detected_rois : 0.0;
  return m;
}

}  // namespace fruitcover::eval
