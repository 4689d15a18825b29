#pragma once
/// @file
/// Fixed views at stations along a row: what a camera rig on a trolley would take without any
/// planning. The sweep baseline visits them all; the row planner takes those of its stretch that
/// still see something before it plans views there (issue 36).

#include "fruitcover/core/geometry.hpp"
#include "fruitcover/core/parameters.hpp"

#include <vector>

namespace fruitcover::planning {

/// Where the stations stand and how their views look: the `sweep` section (the sweep baseline's
/// and the row planner's stretch views alike).
struct SweepPlannerParams {
  double station_spacing = 0.5;  ///< m between stations along the row (a high-wire row's plant spacing)
  int levels = 3;                ///< views per station, evenly over the sampling region's height
  double view_distance = 0.35;   ///< m from the sampling region's face to the camera

  template <class Archive>
  void serialize(Archive& a) {
    a.visit("station_spacing", station_spacing, "metres between the sweep's stations along the row", Range{0.01, 100.0});
    a.visit("levels", levels, "views per station, evenly over the sampling region's height", Range{1, 100});
    a.visit("view_distance", view_distance, "metres from the sampling region's face on the aisle's side to the camera",
            Range{0.0, 10.0});
  }
};

/// The station views over [x_min, x_max] of `region` from `aisle` (0: the −y side, looking +y;
/// 1: the +y side, looking −y), in visiting order: stations every about `station_spacing` (equal
/// steps, at least one, each in the middle of its step) along +x, `levels` heights each, bottom to
/// top and top to bottom in turn so that the arm never swings back across the row's height. Each
/// camera looks straight across the row, level.
std::vector<Pose> stationViews(const Aabb& region, const SweepPlannerParams& params, double x_min, double x_max,
                               int aisle = 0);

}  // namespace fruitcover::planning
