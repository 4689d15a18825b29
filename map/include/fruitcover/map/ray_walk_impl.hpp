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

  /// Calls `visit(x, y, z)` for each remaining key (the keys next() would give) while it returns
  /// true, and returns the number of keys of the whole walk, as finish() does when `visit` stops
  /// it. One loop with the walk's state in locals, so that the compiler keeps it in registers
  /// (next() stores the state back to the walker after every step).
  template <class Visit>
  long long walk(Visit&& visit) {
    if (done_) {
      return emitted_;
    }
    Dda dda{tx_, ty_, tz_, kx_, ky_, kz_};
    const Axes axes = fixedAxes();
    long long n = emitted_;
    if (n > 0 && !advance(dda, axes)) {
      done_ = true;
      return n;
    }
    for (;;) {
      ++n;
      if (!visit(dda.kx, dda.ky, dda.kz)) {
        store(dda, n);
        return finish();
      }
      if (!advance(dda, axes)) {
        break;
      }
    }
    store(dda, n);
    done_ = true;
    return n;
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
  // The part of the walk's state that changes, and the part that does not.
  struct Dda {
    double tx, ty, tz;
    unsigned kx, ky, kz;
  };
  struct Axes {
    double dx, dy, dz;
    unsigned sx, sy, sz;
    unsigned ex, ey, ez;
    float length;
  };

  // One step of computeRayKeys's loop (the arithmetic and the order of comparisons are
  // OctoMap's, so the keys are the same); false at the end.
  static bool advance(Dda& d, const Axes& a) {
    if (d.tx < d.ty) {
      if (d.tx < d.tz) {
        d.kx = (d.kx + a.sx) & 0xFFFFU;
        d.tx += a.dx;
      } else {
        d.kz = (d.kz + a.sz) & 0xFFFFU;
        d.tz += a.dz;
      }
    } else if (d.ty < d.tz) {
      d.ky = (d.ky + a.sy) & 0xFFFFU;
      d.ty += a.dy;
    } else {
      d.kz = (d.kz + a.sz) & 0xFFFFU;
      d.tz += a.dz;
    }
    if (d.kx == a.ex && d.ky == a.ey && d.kz == a.ez) {
      return false;
    }
    return !(std::min(std::min(d.tx, d.ty), d.tz) > a.length);
  }

  Axes fixedAxes() const {
    return Axes{dx_, dy_, dz_, static_cast<unsigned>(step_[0]), static_cast<unsigned>(step_[1]),
                static_cast<unsigned>(step_[2]), key_end_[0], key_end_[1], key_end_[2], length_};
  }

  bool advance() {
    Dda d{tx_, ty_, tz_, kx_, ky_, kz_};
    const bool more = advance(d, fixedAxes());
    store(d, emitted_);
    return more;
  }

  void store(const Dda& d, long long emitted) {
    tx_ = d.tx;
    ty_ = d.ty;
    tz_ = d.tz;
    kx_ = d.kx;
    ky_ = d.ky;
    kz_ = d.kz;
    emitted_ = emitted;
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
  return walker.walk([&](unsigned x, unsigned y, unsigned z) {
    return visit(octomap::OcTreeKey(static_cast<octomap::key_type>(x), static_cast<octomap::key_type>(y),
                                    static_cast<octomap::key_type>(z)));
  });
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
