#pragma once
// Implementation of the ray walks: OcTreeBaseImpl::computeRayKeys (OctoMap 1.9, Amanatides & Woo
// 3D DDA) with the same types and arithmetic, emitting keys one at a time instead of filling a
// KeyRay. Hand-written because OctoMap only offers the filled KeyRay, whose memory traffic and
// array-indexed loop make it several times slower than walking in registers.

#include "fruitcover/map/roi_octree.hpp"

#include <octomap/OcTreeKey.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace fruitcover::map {

/// One walk along the keys computeRayKeys(origin, end) returns, in order. Several walkers can be
/// stepped in lockstep so that their memory accesses overlap.
class RayKeyWalker {
 public:
  /// Prepares the walk; false when a point is outside the tree's range (computeRayKeys returns
  /// false too). A walk whose ends share a voxel has no keys.
  bool start(const RoiOcTree& tree, const octomap::point3d& origin, const octomap::point3d& end) {
    emitted_ = 0;
    if (!tree.coordToKeyChecked(origin, key_origin_) || !tree.coordToKeyChecked(end, key_end_)) {
      done_ = true;
      return false;
    }
    done_ = key_origin_ == key_end_;
    resolution_ = tree.getResolution();
    end_ = end;
    end_key_coord_[0] = tree.keyToCoord(key_end_[0]);
    end_key_coord_[1] = tree.keyToCoord(key_end_[1]);
    end_key_coord_[2] = tree.keyToCoord(key_end_[2]);
    octomap::point3d direction = end - origin;
    length_ = static_cast<float>(direction.norm());
    direction /= length_;
    double t_max[3];
    double t_delta[3];
    for (unsigned i = 0; i < 3; ++i) {
      if (direction(i) > 0.0) {
        step_[i] = 1;
      } else if (direction(i) < 0.0) {
        step_[i] = -1;
      } else {
        step_[i] = 0;
      }
      if (step_[i] != 0) {
        double voxel_border = tree.keyToCoord(key_origin_[i]);
        voxel_border += static_cast<float>(step_[i] * resolution_ * 0.5);
        t_max[i] = (voxel_border - origin(i)) / direction(i);
        t_delta[i] = resolution_ / std::fabs(direction(i));
      } else {
        t_max[i] = std::numeric_limits<double>::max();
        t_delta[i] = std::numeric_limits<double>::max();
      }
    }
    tx_ = t_max[0];
    ty_ = t_max[1];
    tz_ = t_max[2];
    dx_ = t_delta[0];
    dy_ = t_delta[1];
    dz_ = t_delta[2];
    kx_ = key_origin_[0];
    ky_ = key_origin_[1];
    kz_ = key_origin_[2];
    return true;
  }

  /// The next key (the first is the origin's); false when the walk is over.
  bool next(octomap::OcTreeKey& key) {
    if (done_) {
      return false;
    }
    if (emitted_ > 0 && !advance()) {
      done_ = true;
      return false;
    }
    ++emitted_;
    key = octomap::OcTreeKey(static_cast<octomap::key_type>(kx_), static_cast<octomap::key_type>(ky_),
                             static_cast<octomap::key_type>(kz_));
    return true;
  }

  /// Keys emitted so far.
  long long emitted() const { return emitted_; }

  /// Ends the walk and returns how many keys it would have emitted in all. The walk moves
  /// monotonically along each axis and ends on arrival at the end key, so Σ|key_end − current| − 1
  /// keys remain — unless the end point lies so close to a voxel face that rounding of the float
  /// direction (≤ ~1e-7 of the length) could end it elsewhere: then it steps to be sure.
  long long finish() {
    if (done_ || emitted_ == 0) {
      octomap::OcTreeKey k;
      while (next(k)) {
      }
      return emitted_;
    }
    done_ = true;
    const double margin = 1e-3 * resolution_;
    bool near_face = false;
    for (unsigned i = 0; i < 3; ++i) {
      const double offset = end_(i) - (end_key_coord_[i] - 0.5 * resolution_);
      near_face = near_face || offset < margin || offset > resolution_ - margin;
    }
    if (!near_face) {
      const auto distance = [](unsigned a, unsigned b) { return a > b ? a - b : b - a; };
      return emitted_ +
             static_cast<long long>(distance(kx_, key_end_[0]) + distance(ky_, key_end_[1]) + distance(kz_, key_end_[2])) - 1;
    }
    while (advance()) {
      ++emitted_;
    }
    return emitted_;
  }

 private:
  // One step of computeRayKeys's loop with the three axes in registers (the arithmetic and the
  // order of comparisons are OctoMap's, so the keys are the same); false at the end.
  bool advance() {
    if (tx_ < ty_) {
      if (tx_ < tz_) {
        kx_ = (kx_ + static_cast<unsigned>(step_[0])) & 0xFFFFU;
        tx_ += dx_;
      } else {
        kz_ = (kz_ + static_cast<unsigned>(step_[2])) & 0xFFFFU;
        tz_ += dz_;
      }
    } else if (ty_ < tz_) {
      ky_ = (ky_ + static_cast<unsigned>(step_[1])) & 0xFFFFU;
      ty_ += dy_;
    } else {
      kz_ = (kz_ + static_cast<unsigned>(step_[2])) & 0xFFFFU;
      tz_ += dz_;
    }
    if (kx_ == key_end_[0] && ky_ == key_end_[1] && kz_ == key_end_[2]) {
      return false;
    }
    return !(std::min(std::min(tx_, ty_), tz_) > length_);
  }

  octomap::OcTreeKey key_origin_;
  octomap::OcTreeKey key_end_;
  octomap::point3d end_;
  double end_key_coord_[3] = {0, 0, 0};
  double resolution_ = 0.0;
  float length_ = 0.0f;
  int step_[3] = {0, 0, 0};
  double tx_ = 0, ty_ = 0, tz_ = 0, dx_ = 0, dy_ = 0, dz_ = 0;
  unsigned kx_ = 0, ky_ = 0, kz_ = 0;
  long long emitted_ = 0;
  bool done_ = true;
};

/// Walks the keys computeRayKeys(origin, end) would return, calling `visit(key)` for each while it
/// returns true; after it returns false the walk only counts. Returns the number of keys, or -1
/// when a point is outside the tree's range (computeRayKeys returns false).
template <class Visit>
long long walkRayKeysUntil(const RoiOcTree& tree, const octomap::point3d& origin, const octomap::point3d& end,
                           Visit&& visit) {
  RayKeyWalker walker;
  if (!walker.start(tree, origin, end)) {
    return -1;
  }
  octomap::OcTreeKey key;
  while (walker.next(key)) {
    if (!visit(key)) {
      return walker.finish();
    }
  }
  return walker.emitted();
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
