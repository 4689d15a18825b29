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

namespace detail {

// The part of a walk's state that changes, and the part that does not.
struct DdaState {
  double tx, ty, tz;
  unsigned kx, ky, kz;
};
struct DdaAxes {
  double dx, dy, dz;
  unsigned sx, sy, sz;
  unsigned ex, ey, ez;
  float length;
};

// One step of computeRayKeys's loop (the arithmetic and the order of comparisons are
// OctoMap's, so the keys are the same); false at the end. The step goes along the axis whose
// t is least, ties going to z before y before x.
inline bool ddaAdvance(DdaState& d, const DdaAxes& a) {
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

}  // namespace detail

/// A walk's state as a value, for loops that keep it in registers and cross boxes of alike
/// voxels in one go (the information gain walks through unknown and free space this way).
/// Made by RayKeyWalker::begin, at the walk's first key.
class RayCursor {
 public:
  RayCursor() = default;
  RayCursor(const detail::DdaState& state, const detail::DdaAxes& axes, bool end_count_exact)
      : d_(state), a_(axes), end_count_exact_(end_count_exact) {}

  /// The current key.
  unsigned x() const { return d_.kx; }
  unsigned y() const { return d_.ky; }
  unsigned z() const { return d_.kz; }

  /// Moves to the next key; false when the walk is over.
  bool advance() { return detail::ddaAdvance(d_, a_); }

  /// True when the key box lo..hi (per axis, inclusive) holds the walk's end key.
  bool endInside(const unsigned lo[3], const unsigned hi[3]) const {
    return a_.ex >= lo[0] && a_.ex <= hi[0] && a_.ey >= lo[1] && a_.ey <= hi[1] && a_.ez >= lo[2] && a_.ez <= hi[2];
  }

  /// True when remaining() is a count, not a walk: the walk moves monotonically along each axis
  /// and ends on arrival at the end key, so Σ|key_end − current| − 1 keys remain — unless the end
  /// point lies so close to a voxel face that rounding of the float direction (≤ ~1e-7 of the
  /// length) could end it elsewhere.
  bool endCountExact() const { return end_count_exact_; }

  /// The number of keys the walk gives after the current one. The cursor does not move.
  long long remaining() const {
    if (end_count_exact_) {
      const auto distance = [](unsigned a, unsigned b) { return a > b ? a - b : b - a; };
      return static_cast<long long>(distance(d_.kx, a_.ex) + distance(d_.ky, a_.ey) + distance(d_.kz, a_.ez)) - 1;
    }
    detail::DdaState d = d_;
    long long n = 0;
    while (detail::ddaAdvance(d, a_)) {
      ++n;
    }
    return n;
  }

  /// Moves over the keys of the box lo..hi that follow the current one, which lies in the box
  /// (the end key must not), and stops at the last of them: the walk is then where stepping one
  /// key at a time would have left it, and the next advance() leaves the box. Returns how many
  /// keys it moved over, or -1 when one pass cannot tell exactly (two axes leave the box at
  /// nearly the same t, or the walk ends inside it by length), leaving the cursor as it was.
  ///
  /// Each axis's t is the sum of its steps' deltas added one at a time, so the t values the walk
  /// compares are computed by the same additions; which axis leaves the box first is guessed
  /// from t + m·delta and then checked with the exact sums. Steps take the least t, ties to z,
  /// then y, then x (ddaAdvance), so an axis's step comes before another's when its t is less,
  /// or equal with the higher rank.
  long long skipInside(const unsigned lo[3], const unsigned hi[3]) {
    const double t[3] = {d_.tx, d_.ty, d_.tz};
    const double delta[3] = {a_.dx, a_.dy, a_.dz};
    const unsigned key[3] = {d_.kx, d_.ky, d_.kz};
    const unsigned step[3] = {a_.sx, a_.sy, a_.sz};
    unsigned inside[3] = {0, 0, 0};  // steps an axis can take and stay in the box
    int leaving = -1;
    double guess = 0.0;
    for (int a = 0; a < 3; ++a) {
      if (step[a] == 0) {
        continue;
      }
      inside[a] = step[a] == 1U ? hi[a] - key[a] : key[a] - lo[a];
      const double t_out = t[a] + inside[a] * delta[a];
      if (leaving < 0 || t_out <= guess) {  // `<=`: a later axis wins a tie
        leaving = a;
        guess = t_out;
      }
    }
    if (leaving < 0) {
      return -1;
    }
    double t_leave = t[leaving];
    for (unsigned i = 0; i < inside[leaving]; ++i) {
      t_leave += delta[leaving];
    }
    if (t_leave > a_.length) {
      return -1;
    }
    unsigned steps[3] = {0, 0, 0};
    double t_after[3] = {t[0], t[1], t[2]};
    steps[leaving] = inside[leaving];
    t_after[leaving] = t_leave;
    for (int a = 0; a < 3; ++a) {
      if (a == leaving || step[a] == 0) {
        continue;
      }
      if (!stepsBefore(t_leave, a > leaving, inside[a], delta[a], t_after[a], steps[a])) {
        return -1;  // this axis leaves first: the guess was wrong
      }
    }
    d_.tx = t_after[0];
    d_.ty = t_after[1];
    d_.tz = t_after[2];
    d_.kx = (key[0] + step[0] * steps[0]) & 0xFFFFU;
    d_.ky = (key[1] + step[1] * steps[1]) & 0xFFFFU;
    d_.kz = (key[2] + step[2] * steps[2]) & 0xFFFFU;
    return static_cast<long long>(steps[0]) + steps[1] + steps[2];
  }

 private:
  // The steps an axis takes before the step at t_leave (`wins_tie`: its step at an equal t comes
  // first), adding `delta` to `t` as the walk does; false when that would be more than `limit`.
  static bool stepsBefore(double t_leave, bool wins_tie, unsigned limit, double delta, double& t, unsigned& steps) {
    unsigned n = 0;
    while (t < t_leave || (t == t_leave && wins_tie)) {
      if (n == limit) {
        return false;
      }
      t += delta;
      ++n;
    }
    steps = n;
    return true;
  }

  detail::DdaState d_{};
  detail::DdaAxes a_{};
  bool end_count_exact_ = false;
};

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

  /// The walk as a cursor at its first key (the origin's), for a loop of the caller's own; false
  /// when the walk has no keys. Only before next() or walk().
  bool begin(RayCursor& cursor) const {
    if (done_ || emitted_ != 0) {
      return false;
    }
    cursor = RayCursor(Dda{tx_, ty_, tz_, kx_, ky_, kz_}, fixedAxes(), endCountExact());
    return true;
  }

  /// Ends the walk and returns how many keys it would have emitted in all (counted without
  /// stepping where RayCursor::endCountExact says it can be).
  long long finish() {
    if (done_ || emitted_ == 0) {
      octomap::OcTreeKey k;
      while (next(k)) {
      }
      return emitted_;
    }
    done_ = true;
    const long long total = emitted_ + RayCursor(Dda{tx_, ty_, tz_, kx_, ky_, kz_}, fixedAxes(), endCountExact()).remaining();
    emitted_ = total;
    return total;
  }

 private:
  using Dda = detail::DdaState;
  using Axes = detail::DdaAxes;
  static bool advance(Dda& d, const Axes& a) { return detail::ddaAdvance(d, a); }

  // See RayCursor::endCountExact: the end point is at least a thousandth of a voxel from its
  // voxel's faces.
  bool endCountExact() const {
    const double margin = 1e-3 * resolution_;
    for (unsigned i = 0; i < 3; ++i) {
      const double offset = end_(i) - (end_key_coord_[i] - 0.5 * resolution_);
      if (offset < margin || offset > resolution_ - margin) {
        return false;
      }
    }
    return true;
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
