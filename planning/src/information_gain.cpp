#include "fruitcover/planning/information_gain.hpp"

#include "fruitcover/core/error.hpp"
#include "fruitcover/map/ray_walk_impl.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

namespace fruitcover::planning {
namespace {

octomap::point3d toPoint(const Vec3& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}

}  // namespace

GainModel parseGainModel(const std::string& text, const std::string& what) {
  if (text == "bundle") {
    return GainModel::RayBundle;
  }
  if (text == "single-ray") {
    return GainModel::SingleRay;
  }
  throw InputError(fmt::format("{}: expected 'bundle' or 'single-ray', got '{}'", what, text));
}

std::string toString(GainModel model) { return model == GainModel::RayBundle ? "bundle" : "single-ray"; }

GainEvaluator::GainEvaluator(const map::RoiMap& map, const sensor::CameraIntrinsics& camera, GainParams params)
    : map_(map), params_(params), proximity_(map.proximityGrid()) {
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

double GainEvaluator::rayGain(const Vec3& origin, const Vec3& end) const {
  map::KnownSpace::Reader reader(map_.knownSpace());
  const map::RoiOcTree& tree = map_.tree();
  double weight = 0.0;
  std::size_t voxels = 0;
  bool blocked = false;
  map::walkRayKeys(tree, toPoint(origin), toPoint(end), [&](const map::Key& key) {
    ++voxels;  // N_r counts the whole ray, as computeRayKeys returns it
    if (blocked) {
      return;
    }
    const std::uint8_t state = reader.get(key);
    if (state == static_cast<std::uint8_t>(map::VoxelState::Occupied)) {
      blocked = true;
    } else if (state == static_cast<std::uint8_t>(map::VoxelState::Unknown)) {
      weight += proximity_.weightAt(map_.centerOf(key));
    }
  });
  return voxels > 0 ? weight / static_cast<double>(voxels) : 0.0;
}

double GainEvaluator::gain(const Pose& camera, const Vec3& target) const {
  const std::vector<Vec3> ends = rayEnds(camera, target);
  double sum = 0.0;
  for (const Vec3& end : ends) {
    sum += rayGain(camera.translation(), end);
  }
  return ends.empty() ? 0.0 : sum / static_cast<double>(ends.size());
}

std::vector<double> GainEvaluator::gains(std::span<const Pose> cameras, std::span<const Vec3> targets) const {
  std::vector<double> result(cameras.size(), 0.0);
  tbb::parallel_for(std::size_t{0}, cameras.size(), [&](std::size_t i) {
    result[i] = gain(cameras[i], i < targets.size() ? targets[i] : Vec3(cameras[i].translation()));
  });
  return result;
}

double referenceGain(const map::RoiMap& map, const Vec3& origin, std::span<const Vec3> ray_ends) {
  const map::RoiOcTree& tree = map.tree();
  octomap::KeyRay ray;
  double sum = 0.0;
  for (const Vec3& end : ray_ends) {
    if (!tree.computeRayKeys(toPoint(origin), toPoint(end), ray) || ray.size() == 0) {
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
