#include "fruitcover/planning/row_stretches.hpp"

#include "fruitcover/core/error.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <tuple>
#include <cmath>

namespace fruitcover::planning {

std::string toString(StretchState state) {
  switch (state) {
    case StretchState::Unseen:
      return "unseen";
    case StretchState::InWork:
      return "in work";
    case StretchState::Done:
      return "done";
    case StretchState::GivenUp:
      return "given up";
  }
  return "unknown";
}

void RowStretchParams::validate(const std::string& what) const {
  const auto check = [&](bool ok, const char* field, const char* expected) {
    if (!ok) throw InputError(fmt::format("{}: {}: expected {}", what, field, expected));
  };
  check(std::isfinite(stretch_length) && stretch_length > 0.0, "stretch_length", "a length > 0 m");
  check(std::isfinite(roi_frontier_weight) && roi_frontier_weight >= 0.0, "roi_frontier_weight", "a weight ≥ 0");
  check(std::isfinite(revisit_ratio) && revisit_ratio >= 1.0, "revisit_ratio", "a ratio ≥ 1");
}

RowStretches::RowStretches(const Aabb& plants, int aisles, RowStretchParams params) : params_(params) {
  params_.validate("row stretches");
  if (plants.empty() || !plants.min.allFinite() || !plants.max.allFinite()) {
    throw InputError("row stretches: the plants' box is empty or not finite");
  }
  if (aisles != 1 && aisles != 2) {
    throw InputError(fmt::format("row stretches: aisles: expected 1 or 2, got {}", aisles));
  }
  // Equal stretches of about the given length: no sliver at the row's end.
  const double length = plants.max.x() - plants.min.x();
  per_aisle_ = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(length / params_.stretch_length - 1e-9)));
  const double step = length / static_cast<double>(per_aisle_);
  const double y_mid = plants.center().y();
  for (int aisle = 0; aisle < aisles; ++aisle) {
    for (std::size_t k = 0; k < per_aisle_; ++k) {
      // The second aisle sweeps back: its first stretch is at the row's far end.
      const std::size_t along = aisle == 0 ? k : per_aisle_ - 1 - k;
      Stretch s;
      s.aisle = aisle;
      s.x_min = plants.min.x() + step * static_cast<double>(along);
      s.x_max = along + 1 == per_aisle_ ? plants.max.x() : s.x_min + step;
      s.window = plants;
      s.window.min.x() = s.x_min;
      s.window.max.x() = s.x_max;
      if (aisles == 2) {
        (aisle == 0 ? s.window.max.y() : s.window.min.y()) = y_mid;
      }
      s.estimate.window_volume = s.window.volume();
      s.estimate.unknown_volume = s.estimate.window_volume;  // an empty map knows nothing
      s.estimate.worth = s.estimate.unknown_volume;
      stretches_.push_back(s);
    }
  }
}

void RowStretches::estimate(const map::RoiMap& map, Stretch& stretch) const {
  const double voxel = std::pow(map.resolution(), 3);
  StretchEstimate& e = stretch.estimate;
  e.roi_frontiers = map.roiFrontiers(&stretch.window).size();
  const map::DenseRegion region = map.snapshot(stretch.window);
  map::Key lo;
  map::Key hi;
  if (region.cells.empty() || !map.keyOf(stretch.window.min, lo) || !map.keyOf(stretch.window.max, hi)) {
    e.unknown_volume = e.window_volume;  // outside the map's key range: nothing known there
  } else {
    // The voxels whose centres lie in the window (the snapshot holds a voxel of margin more).
    for (int a = 0; a < 3; ++a) {
      if (map.centerOf(lo)[a] < stretch.window.min[a]) ++lo[a];
      if (map.centerOf(hi)[a] > stretch.window.max[a]) --hi[a];
    }
    std::size_t unknown = 0;
    for (int z = lo[2] - region.min_key[2]; z <= hi[2] - region.min_key[2]; ++z) {
      for (int y = lo[1] - region.min_key[1]; y <= hi[1] - region.min_key[1]; ++y) {
        for (int x = lo[0] - region.min_key[0]; x <= hi[0] - region.min_key[0]; ++x) {
          if (region.contains(x, y, z) && (region.at(x, y, z) & 0x0F) == static_cast<std::uint8_t>(map::VoxelState::Unknown)) {
            ++unknown;
          }
        }
      }
    }
    e.unknown_volume = static_cast<double>(unknown) * voxel;
  }
  e.worth = e.unknown_volume + params_.roi_frontier_weight * static_cast<double>(e.roi_frontiers) * voxel;
}

void RowStretches::update(const map::RoiMap& map) {
  const std::optional<Aabb> changed = changes_.advance(map);
  for (Stretch& s : stretches_) {
    const bool touched = !changed || (!changed->empty() && (changed->min.array() <= s.window.max.array()).all() &&
                                      (changed->max.array() >= s.window.min.array()).all());
    if (touched) estimate(map, s);
  }
}

std::size_t RowStretches::stretchAt(int aisle, double x) const {
  const int last_aisle = static_cast<int>(stretches_.size() / per_aisle_) - 1;
  const int a = std::clamp(aisle, 0, last_aisle);
  const double row_min = stretches_.front().window.min.x();
  const double row_max = stretches_[per_aisle_ - 1].window.max.x();
  const double step = (row_max - row_min) / static_cast<double>(per_aisle_);
  const auto along = static_cast<std::size_t>(std::clamp(std::floor((x - row_min) / step), 0.0, static_cast<double>(per_aisle_ - 1)));
  return static_cast<std::size_t>(a) * per_aisle_ + (a == 0 ? along : per_aisle_ - 1 - along);
}

void RowStretches::start(std::size_t index) {
  for (std::size_t k = 0; k < stretches_.size(); ++k) {
    if (k != index && stretches_[k].state == StretchState::InWork) stretches_[k].state = StretchState::Done;
  }
  stretches_.at(index).state = StretchState::InWork;
}

void RowStretches::finish(std::size_t index) { stretches_.at(index).state = StretchState::Done; }

void RowStretches::giveUp(std::size_t index) { stretches_.at(index).state = StretchState::GivenUp; }

std::optional<std::size_t> RowStretches::inWork() const {
  for (std::size_t k = 0; k < stretches_.size(); ++k) {
    if (stretches_[k].state == StretchState::InWork) return k;
  }
  return std::nullopt;
}

std::optional<std::size_t> RowStretches::next(std::size_t from) const {
  std::optional<std::size_t> ahead;
  for (std::size_t k = from + 1; k < stretches_.size() && !ahead; ++k) {
    if (stretches_[k].state != StretchState::Done && stretches_[k].state != StretchState::GivenUp &&
        stretches_[k].estimate.worth > 0.0) {
      ahead = k;
    }
  }
  // The best one behind the sweep (or done): worth going back for only when it promises much more,
  // and only in the aisle the sweep is in (in the other, it would cost a change of aisle too).
  std::optional<std::size_t> behind;
  std::optional<std::size_t> behind_here;
  const auto better = [&](std::size_t k, const std::optional<std::size_t>& than) {
    return !than || stretches_[k].estimate.worth > stretches_[*than].estimate.worth;
  };
  for (std::size_t k = 0; k < stretches_.size(); ++k) {
    const bool back = k <= from || stretches_[k].state == StretchState::Done;
    if (!back || k == from || stretches_[k].state == StretchState::GivenUp || stretches_[k].estimate.worth <= 0.0) continue;
    if (better(k, behind)) behind = k;
    if (stretches_[k].aisle == stretches_[from].aisle && better(k, behind_here)) behind_here = k;
  }
  if (!ahead && behind) {
    // Nothing left ahead: back along the sweep, the nearest first of those that promise at least
    // 1 / revisit_ratio of the best one, so that going back is one more pass and not a zigzag
    // between the stretches that promise most; in the aisle the sweep is in first, so that the
    // trolley changes aisle for a pass back only once this aisle has nothing left.
    const double enough = stretches_[*behind].estimate.worth / params_.revisit_ratio;
    const auto rank = [&](std::size_t k) {
      return std::tuple(stretches_[k].aisle != stretches_[from].aisle, k > from ? k - from : from - k, k);
    };
    for (std::size_t k = 0; k < stretches_.size(); ++k) {
      const bool back = k <= from || stretches_[k].state == StretchState::Done;
      if (!back || k == from || stretches_[k].state == StretchState::GivenUp || stretches_[k].estimate.worth < enough) continue;
      if (rank(k) < rank(*behind)) behind = k;
    }
    return behind;
  }
  if (!ahead) return behind;
  if (behind_here && stretches_[*behind_here].estimate.worth > params_.revisit_ratio * stretches_[*ahead].estimate.worth) {
    return behind_here;
  }
  return ahead;
}

}  // namespace fruitcover::planning
