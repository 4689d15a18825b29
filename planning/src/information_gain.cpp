#include "fruitcover/planning/information_gain.hpp"

#include "fruitcover/core/error.hpp"
#include "fruitcover/map/ray_walk_impl.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace fruitcover::planning {

GainModel parseGainModel(const std::string& text, const std::string& what) { return enumFromString<GainModel>(text, what); }

std::string toString(GainModel model) { return enumToString(model); }

GainEvaluator::GainEvaluator(const map::RoiMap& map, const sensor::CameraIntrinsics& camera, GainParams params)
    : map_(map), params_(params), proximity_(map.proximityGrid()) {
  buildAxisTables();
  // Rays through the centres of a rays_x × rays_y grid of image cells, ending at depth `range`.
  for (int j = 0; j < params_.rays_y; ++j) {
    for (int i = 0; i < params_.rays_x; ++i) {
      const double u = (i + 0.5) * camera.width / params_.rays_x - 0.5;
      const double v = (j + 0.5) * camera.height / params_.rays_y - 0.5;
      directions_.push_back(camera.rayDirection(u, v) * params_.range);
    }
  }
}

std::vector<Vec3> GainEvaluator::rayEnds(const Pose& camera, const Vec3& target) const {
  if (params_.model == GainModel::SingleRay) {
    return {target};
  }
  std::vector<Vec3> ends;
  ends.reserve(directions_.size());
  for (const Vec3& d : directions_) {
    ends.push_back(camera * d);
  }
  return ends;
}

void GainEvaluator::buildAxisTables() {
  if (proximity_.weights.empty()) {
    return;
  }
  const long long strides[3] = {1, proximity_.dims.x(), static_cast<long long>(proximity_.dims.x()) * proximity_.dims.y()};
  for (std::size_t a = 0; a < 3; ++a) {
    // Keys whose centres fall in the grid's cells along this axis, one key of margin each side.
    const int axis = static_cast<int>(a);
    Vec3 lo = Vec3::Zero();
    Vec3 hi = Vec3::Zero();
    lo[axis] = proximity_.min_cell[axis] * proximity_.cell_size;
    hi[axis] = (proximity_.min_cell[axis] + proximity_.dims[axis]) * proximity_.cell_size;
    map::Key k_lo;
    map::Key k_hi;
    if (!map_.keyOf(lo, k_lo) || !map_.keyOf(hi, k_hi)) {
      continue;
    }
    first_key_[a] = static_cast<int>(k_lo[a]) - 1;
    for (int key = first_key_[a]; key <= static_cast<int>(k_hi[a]) + 1; ++key) {
      map::Key k(0, 0, 0);
      k[a] = static_cast<octomap::key_type>(key);
      const int cell =
          static_cast<int>(std::floor(map_.centerOf(k)[axis] / proximity_.cell_size)) - proximity_.min_cell[axis];
      axis_offset_[a].push_back(cell >= 0 && cell < proximity_.dims[axis] ? cell * strides[a] : kOutside);
    }
  }
}

double GainEvaluator::rayGain(const Vec3& origin, const Vec3& end) const {
  map::KnownSpace::Reader reader(map_.knownSpace());
  double weight = 0.0;
  // Weights until the first occupied voxel; after it the walk only counts N_r, which is the
  // whole ray as computeRayKeys returns it.
  const long long voxels = map::walkRayKeysUntil(map_.tree(), map::toPoint3d(origin), map::toPoint3d(end), [&](const map::Key& key) {
    const std::uint8_t state = reader.get(key);
    if (state == static_cast<std::uint8_t>(map::VoxelState::Occupied)) {
      return false;
    }
    if (state == static_cast<std::uint8_t>(map::VoxelState::Unknown)) {
      weight += unknownWeight(key);
    }
    return true;
  });
  return voxels > 0 ? weight / static_cast<double>(voxels) : 0.0;
}

double GainEvaluator::gain(const Pose& camera, const Vec3& target) const {
  // Rays one after the other. (Walking four in lockstep, to overlap their cache misses, was
  // measured 1.6× slower: the lanes' state no longer fits in registers.)
  const std::vector<Vec3> ends = rayEnds(camera, target);
  double sum = 0.0;
  for (const Vec3& end : ends) {
    sum += rayGain(camera.translation(), end);
  }
  return ends.empty() ? 0.0 : sum / static_cast<double>(ends.size());
}

std::vector<double> GainEvaluator::gains(std::span<const Pose> cameras, std::span<const Vec3> targets) const {
  // Candidates in Morton order of their camera position: neighbours in the order cast rays
  // through the same bricks, which then are still in the cache. Results keep the input order.
  std::vector<std::pair<std::uint64_t, std::size_t>> order;
  order.reserve(cameras.size());
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    map::Key k;
    std::uint64_t code = 0;
    if (map_.keyOf(cameras[i].translation(), k)) {
      for (unsigned bit = 0; bit < 16; ++bit) {
        for (unsigned a = 0; a < 3; ++a) {
          code |= static_cast<std::uint64_t>((k[a] >> bit) & 1U) << (3U * bit + a);
        }
      }
    }
    order.emplace_back(code, i);
  }
  std::sort(order.begin(), order.end());
  std::vector<double> result(cameras.size(), 0.0);
  tbb::parallel_for(std::size_t{0}, order.size(), [&](std::size_t n) {
    const std::size_t i = order[n].second;
    result[i] = gain(cameras[i], i < targets.size() ? targets[i] : Vec3(cameras[i].translation()));
  });
  return result;
}

double referenceGain(const map::RoiMap& map, const Vec3& origin, std::span<const Vec3> ray_ends) {
  const map::RoiOcTree& tree = map.tree();
  octomap::KeyRay ray;
  double sum = 0.0;
  for (const Vec3& end : ray_ends) {
    if (!tree.computeRayKeys(map::toPoint3d(origin), map::toPoint3d(end), ray) || ray.size() == 0) {
      continue;
    }
    double weight = 0.0;
    for (const octomap::OcTreeKey& key : ray) {
      const map::RoiOcTreeNode* node = tree.search(key);
      if (node == nullptr) {
        weight += map.proximityWeight(map.centerOf(key));
      } else if (tree.isNodeOccupied(node)) {
        break;
      }
    }
    sum += weight / static_cast<double>(ray.size());
  }
  return ray_ends.empty() ? 0.0 : sum / static_cast<double>(ray_ends.size());
}

}  // namespace fruitcover::planning
