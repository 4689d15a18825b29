#include "fruitcover/planning/samplers.hpp"
#include "fruitcover/core/constants.hpp"

#include "fruitcover/map/ray_walk_impl.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace fruitcover::planning {
namespace {

// The tests every candidate passes, cheapest first; counts the first one that fails.
bool keepCandidate(const map::RoiMap& map, const RobotInterface& robot, const Vec3& eye, const Vec3& target,
                   const Pose& pose, SamplingStats& stats) {
  map::Key eye_key;
  if (!map.keyOf(eye, eye_key)) {
    ++stats.outside_map;
    return false;
  }
  if (map.knownSpace().get(eye_key) == static_cast<std::uint8_t>(map::VoxelState::Occupied)) {
    ++stats.in_occupied;
    return false;
  }
  if (!robot.inWorkspace(eye)) {
    ++stats.outside_workspace;
    return false;
  }
  if (!lineOfSightFree(map, eye, target)) {
    ++stats.occluded;
    return false;
  }
  if (!robot.reachable(pose)) {
    ++stats.unreachable;
    return false;
  }
  ++stats.kept;
  return true;
}

}  // namespace

Vec3 randomDirection(Rng& rng) {
  // Uniform on the sphere: z uniform in [−1, 1] and the azimuth uniform (Archimedes).
  const double z = rng.uniform(-1.0, 1.0);
  const double a = rng.uniform(0.0, 2.0 * kPi);
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {r * std::cos(a), r * std::sin(a), z};
}

std::string toString(ViewpointKind kind) {
  switch (kind) {
    case ViewpointKind::Roi:
      return "roi";
    case ViewpointKind::Exploration:
      return "exploration";
    case ViewpointKind::MoveToSee:
      return "m2s";
    case ViewpointKind::Random:
      return "random";
    case ViewpointKind::Retreat:
      return "retreat";
    case ViewpointKind::Sweep:
      return "sweep";
  }
  return "unknown";
}

Pose uprightView(const Vec3& eye, const Vec3& target) { return lookAtPose(eye, target); }

bool lineOfSightFree(const map::RoiMap& map, const Vec3& from, const Vec3& to) {
  map::KnownSpace::Reader reader(map.knownSpace());
  constexpr auto kOccupied = static_cast<std::uint8_t>(map::VoxelState::Occupied);
  map::Key end_key;
  if (!map.keyOf(to, end_key) || reader.get(end_key) == kOccupied) {
    return false;
  }
  bool free = true;
  const bool inside = map::walkRayKeys(map.tree(), map::toPoint3d(from), map::toPoint3d(to), [&](const map::Key& key) {
    free = free && reader.get(key) != kOccupied;
  });
  return inside && free;
}

Vec3 surfaceNormal(const map::RoiMap& map, const map::Key& key) {
  Vec3 away = Vec3::Zero();
  for (int dz = -1; dz <= 1; ++dz) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const map::Key n(static_cast<octomap::key_type>(key[0] + dx), static_cast<octomap::key_type>(key[1] + dy),
                         static_cast<octomap::key_type>(key[2] + dz));
        if ((dx != 0 || dy != 0 || dz != 0) &&
            map.knownSpace().get(n) == static_cast<std::uint8_t>(map::VoxelState::Occupied)) {
          away -= Vec3(dx, dy, dz).normalized();
        }
      }
    }
  }
  return away.norm() > 1e-9 ? Vec3(away.normalized()) : Vec3::Zero();
}

std::vector<Viewpoint> sampleRoiTargeted(const map::RoiMap& map, const std::vector<map::Key>& roi_frontiers,
                                         const RobotInterface& robot, const SamplingParams& params, Rng& rng,
                                         SamplingStats* stats) {
  SamplingStats local;
  std::vector<Viewpoint> result;
  if (!roi_frontiers.empty()) {
    for (int attempt = 0; attempt < params.roi_attempts; ++attempt) {
      const Vec3 target = map.centerOf(roi_frontiers[rng.uniformIndex(roi_frontiers.size())]);
      const Vec3 direction = randomDirection(rng);
      const Vec3 eye = target + rng.uniform(params.min_distance, params.max_distance) * direction;
      ++local.drawn;
      const Pose pose = uprightView(eye, target);
      if (keepCandidate(map, robot, eye, target, pose, local)) {
        result.push_back({pose, target, ViewpointKind::Roi});
      }
    }
  }
  if (stats != nullptr) {
    *stats = local;
  }
  return result;
}

std::vector<Viewpoint> sampleShapeAware(const map::RoiMap& map, const std::vector<fruits::FruitInstance>& fruits,
                                        const RobotInterface& robot, const SamplingParams& params, Rng& rng,
                                        SamplingStats* stats) {
  SamplingStats local;
  std::vector<Viewpoint> result;
  // A lean under 0.1 is a fruit seen all round but for a ring or scattered spots: no side to face.
  constexpr double kMinLean = 0.1;
  constexpr double kConeCos = 0.7071;  // 45°
  std::vector<const fruits::FruitInstance*> open;
  for (const fruits::FruitInstance& f : fruits) {
    if (f.surface_seen <= params.shape_max_seen && f.unseen_direction.norm() >= kMinLean) open.push_back(&f);
  }
  if (!open.empty()) {
    for (int attempt = 0; attempt < params.shape_attempts; ++attempt) {
      const fruits::FruitInstance& fruit = *open[rng.uniformIndex(open.size())];
      const Vec3 lean = fruit.unseen_direction.normalized();
      Vec3 direction = randomDirection(rng);
      if (direction.dot(lean) < 0.0) direction = -direction;
      // Into the cone around the lean: mix until within 45° (a few steps at most).
      while (direction.dot(lean) < kConeCos) direction = (direction + lean).normalized();
      const Vec3 surface = fruit.shape.radialSurfacePoint(direction);
      const Vec3 eye = surface + rng.uniform(params.min_distance, params.max_distance) * direction;
      ++local.drawn;
      const Pose pose = uprightView(eye, fruit.center());
      if (keepCandidate(map, robot, eye, surface, pose, local)) {
        result.push_back({pose, fruit.center(), ViewpointKind::Roi});
      }
    }
  }
  if (stats != nullptr) {
    *stats = local;
  }
  return result;
}

std::vector<Viewpoint> sampleExploration(const map::RoiMap& map, const std::vector<map::Key>& frontiers,
                                         const RobotInterface& robot, const SamplingParams& params, Rng& rng,
                                         SamplingStats* stats) {
  SamplingStats local;
  std::vector<Viewpoint> result;
  // Distinct targets: the first `exploration_targets` of a seeded partial shuffle.
  std::vector<std::size_t> order(frontiers.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  const std::size_t count = std::min(order.size(), static_cast<std::size_t>(std::max(0, params.exploration_targets)));
  for (std::size_t i = 0; i < count; ++i) {
    std::swap(order[i], order[i + rng.uniformIndex(order.size() - i)]);
    const map::Key& key = frontiers[order[i]];
    const Vec3 target = map.centerOf(key);
    Vec3 normal = surfaceNormal(map, key);
    if (normal.isZero()) {
      normal = randomDirection(rng);  // balanced neighbourhood: no preferred side
    }
    const Vec3 eye = target + rng.uniform(params.min_distance, params.max_distance) * normal;
    ++local.drawn;
    const Pose pose = uprightView(eye, target);
    if (keepCandidate(map, robot, eye, target, pose, local)) {
      result.push_back({pose, target, ViewpointKind::Exploration});
    }
  }
  if (stats != nullptr) {
    *stats = local;
  }
  return result;
}

}  // namespace fruitcover::planning
