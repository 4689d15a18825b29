#pragma once
// Implementation of walkRayKeys: OcTreeBaseImpl::computeRayKeys (OctoMap 1.9, Amanatides & Woo
// 3D DDA) with the same types and arithmetic, emitting keys instead of filling a KeyRay.

#include <cmath>
#include <limits>

namespace fruitcover::map {

/// Walks the keys computeRayKeys(origin, end) would return, calling `visit(key)` for each while it
/// returns true; after it returns false the walk only counts. Returns the number of keys, or -1
/// when a point is outside the tree's range (computeRayKeys returns false).
template <class Visit>
long long walkRayKeysUntil(const RoiOcTree& tree, const octomap::point3d& origin, const octomap::point3d& end,
                           Visit&& visit) {
  octomap::OcTreeKey key_origin;
  octomap::OcTreeKey key_end;
  if (!tree.coordToKeyChecked(origin, key_origin) || !tree.coordToKeyChecked(end, key_end)) {
    return -1;
  }
  if (key_origin == key_end) {
    return 0;
  }
  long long count = 1;
  bool visiting = visit(key_origin);
  octomap::point3d direction = end - origin;
  const float length = static_cast<float>(direction.norm());
  direction /= length;
  int step[3];
  double t_max[3];
  double t_delta[3];
  octomap::OcTreeKey current = key_origin;
  const double resolution = tree.getResolution();
  for (unsigned i = 0; i < 3; ++i) {
    if (direction(i) > 0.0) {
      step[i] = 1;
    } else if (direction(i) < 0.0) {
      step[i] = -1;
    } else {
      step[i] = 0;
    }
    if (step[i] != 0) {
      double voxel_border = tree.keyToCoord(current[i]);
      voxel_border += static_cast<float>(step[i] * resolution * 0.5);
      t_max[i] = (voxel_border - origin(i)) / direction(i);
      t_delta[i] = resolution / std::fabs(direction(i));
    } else {
      t_max[i] = std::numeric_limits<double>::max();
      t_delta[i] = std::numeric_limits<double>::max();
    }
  }
  // The loop of computeRayKeys with the three axes in registers (the arithmetic and the order of
  // comparisons are OctoMap's, so the keys are the same); 3–4× faster than indexing arrays by
  // the chosen axis, which a compiler keeps in memory.
  double tx = t_max[0];
  double ty = t_max[1];
  double tz = t_max[2];
  const double dx = t_delta[0];
  const double dy = t_delta[1];
  const double dz = t_delta[2];
  unsigned kx = current[0];
  unsigned ky = current[1];
  unsigned kz = current[2];
  const auto advance = [&]() {
    if (tx < ty) {
      if (tx < tz) {
        kx = (kx + static_cast<unsigned>(step[0])) & 0xFFFFU;
        tx += dx;
      } else {
        kz = (kz + static_cast<unsigned>(step[2])) & 0xFFFFU;
        tz += dz;
      }
    } else if (ty < tz) {
      ky = (ky + static_cast<unsigned>(step[1])) & 0xFFFFU;
      ty += dy;
    } else {
      kz = (kz + static_cast<unsigned>(step[2])) & 0xFFFFU;
      tz += dz;
    }
    if (kx == key_end[0] && ky == key_end[1] && kz == key_end[2]) {
      return false;
    }
    return !(std::min(std::min(tx, ty), tz) > length);
  };
  while (visiting && advance()) {
    ++count;
    visiting = visit(octomap::OcTreeKey(static_cast<octomap::key_type>(kx), static_cast<octomap::key_type>(ky),
                                        static_cast<octomap::key_type>(kz)));
  }
  if (!visiting) {
    // The rest of the walk only counts. The walk moves monotonically along each axis and ends on
    // arrival at key_end, so Σ|key_end − current| − 1 keys remain — unless the end point lies
    // so close to a voxel face that rounding of the float direction (≤ ~1e-7 of the length)
    // could end it elsewhere: then step to be sure.
    const double margin = 1e-3 * resolution;
    bool near_face = false;
    for (unsigned i = 0; i < 3; ++i) {
      const double offset = end(i) - (tree.keyToCoord(key_end[i]) - 0.5 * resolution);
      near_face = near_face || offset < margin || offset > resolution - margin;
    }
    if (!near_face && !(kx == key_end[0] && ky == key_end[1] && kz == key_end[2])) {
      const auto distance = [](unsigned a, unsigned b) { return a > b ? a - b : b - a; };
      return count + static_cast<long long>(distance(kx, key_end[0]) + distance(ky, key_end[1]) + distance(kz, key_end[2])) - 1;
    }
    while (advance()) {
      ++count;
    }
  }
  return count;
}

/// Calls `visit(key)` for every key computeRayKeys(origin, end) would return, in order; false
/// when a point is outside the tree's range.
template <class Visit>
bool walkRayKeys(const RoiOcTree& tree, const octomap::point3d& origin, const octomap::point3d& end, Visit&& visit) {
  return walkRayKeysUntil(tree, origin, end, [&](const octomap::OcTreeKey& key) {
           visit(key);
           return true;
         }) >= 0;
}

}  // namespace fruitcover::map
