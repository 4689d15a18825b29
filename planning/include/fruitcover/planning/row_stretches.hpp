#pragma once
/// @file
/// The global level of a row planner (issue 36): the row cut into stretches along the rail, on
/// each aisle it is seen from, each with a state and an estimate of what is left to see there,
/// read from the map; and the sweep order in which the stretches are visited. As in FUEL and TARE,
/// the global level only orders regions and keeps its bookkeeping bound by what changed; the
/// views inside a stretch are a local planner's.

#include "fruitcover/core/geometry.hpp"
#include "fruitcover/core/parameters.hpp"
#include "fruitcover/map/roi_map.hpp"

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace fruitcover::planning {

/// Where a stretch is in its work.
enum class StretchState {
  Unseen,  ///< not worked on yet
  InWork,  ///< the stretch the local planner works on now
  Done,    ///< left: its rate fell below the next stretch's, its share of the budget was spent, or nothing was left to reach
  GivenUp,  ///< never to be worked on: reaching it (a change of aisle) would not pay
};

std::string toString(StretchState state);

/// What is left to see in a stretch's window, from the map.
struct StretchEstimate {
  double unknown_volume = 0.0;    ///< m³ of unknown space in the window
  double window_volume = 0.0;     ///< m³ of the window (the share above is unknown_volume / window_volume)
  std::size_t roi_frontiers = 0;  ///< free voxels beside a fruit's voxels with unknown beside them
  /// What the stretch still promises, in m³: its unknown space, with each ROI frontier voxel
  /// counted as `roi_frontier_weight` unknown voxels (a half-seen fruit is what the planner is for).
  double worth = 0.0;
};

/// One stretch: an x range of the rail on one aisle, and the part of the plants that aisle sees.
struct Stretch {
  int aisle = 0;      ///< 0: the aisle on the plants' −y side; 1: the +y side
  double x_min = 0.0;
  double x_max = 0.0;
  Aabb window;        ///< the plants' box within [x_min, x_max], the half nearer the aisle when two see it
  StretchState state = StretchState::Unseen;
  StretchEstimate estimate;
};

/// The stretch bookkeeping's numbers.
struct RowStretchParams {
  double stretch_length = 1.0;  ///< m of rail per stretch (VMP plans 1 m segments)
  /// An ROI frontier voxel counts as this many unknown voxels in a stretch's worth.
  double roi_frontier_weight = 50.0;
  /// A stretch behind the sweep (done, or skipped) is taken before the next one ahead only when it
  /// promises this many times as much: driving back costs rail time twice.
  double revisit_ratio = 3.0;

  template <class Archive>
  void serialize(Archive& a) {
    a.visit("stretch_length", stretch_length, "metres of rail per stretch", Range{0.05, 1000.0});
    a.visit("roi_frontier_weight", roi_frontier_weight,
            "an ROI frontier voxel counts as this many unknown voxels in a stretch's worth", Range{0.0, 1e6});
    a.visit("revisit_ratio", revisit_ratio,
            "a stretch behind the sweep is taken before the next ahead only when it promises this many times as much",
            Range{1.0, 1e6});
  }
  /// Throws InputError naming `what` and the field for values out of range (stretch_length ≤ 0).
  void validate(const std::string& what) const;
};

/// The stretches of one row and their sweep: down the first aisle in +x, then (with two aisles)
/// back up the second in −x, so that the trolley never drives back past done work unless a
/// stretch's estimate says it pays. A value type; its cost per update is bound by the stretches
/// the map changed in.
class RowStretches {
 public:
  /// Cuts `plants` (the row's box) into stretches of about `params.stretch_length` along x, on
  /// `aisles` (1 or 2) aisles. Throws InputError for an empty box or a bad aisle count.
  RowStretches(const Aabb& plants, int aisles, RowStretchParams params = {});

  /// Re-estimates the stretches whose windows the map changed in since the last update (all of
  /// them the first time, for another map, or after a change everywhere).
  void update(const map::RoiMap& map);

  /// The stretches in sweep order (index = position in the sweep).
  const std::vector<Stretch>& stretches() const { return stretches_; }
  /// The stretch of the sweep nearest to `x` on `aisle` (x clamped to the row).
  std::size_t stretchAt(int aisle, double x) const;

  /// Marks `index` as the one in work (the one in work before, if another, becomes done).
  void start(std::size_t index);
  /// Marks `index` as done.
  void finish(std::size_t index);
  /// Marks `index` as given up: `next` never returns it again.
  void giveUp(std::size_t index);
  /// The stretch in work, if any.
  std::optional<std::size_t> inWork() const;

  /// Where to go after `from`: the first stretch ahead in the sweep that is not done and promises
  /// anything; one behind (or done) in `from`'s aisle only when it promises revisit_ratio times as
  /// much as that one.
  /// When nothing ahead promises anything, the nearest behind (or done) that promises at least
  /// 1 / revisit_ratio of the best one, in `from`'s aisle first: a pass back, not a zigzag. None
  /// when no stretch promises anything.
  std::optional<std::size_t> next(std::size_t from) const;

  const RowStretchParams& params() const { return params_; }

 private:
  void estimate(const map::RoiMap& map, Stretch& stretch) const;

  RowStretchParams params_;
  std::vector<Stretch> stretches_;
  std::size_t per_aisle_ = 0;
  map::MapChangeCursor changes_;
};

}  // namespace fruitcover::planning
