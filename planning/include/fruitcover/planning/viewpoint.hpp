#pragma once
/// @file
/// A candidate camera pose with the scores the planner ranks it by.

#include "fruitcover/core/geometry.hpp"

#include <string>

namespace fruitcover::planning {

/// How a viewpoint was found (also the step kinds of a trial's log).
enum class ViewpointKind {
  Roi,          ///< ROI-targeted sampling around an ROI frontier
  Exploration,  ///< exploration sampling at a general frontier
  MoveToSee,    ///< a 3D Move to See step
  Random,       ///< the random baseline planner
  Retreat,      ///< back to a posture clear of the plants after no view could be reached
  Sweep,        ///< a fixed station of the sweep baseline
};

/// "roi", "exploration", "m2s", "random", "retreat", "sweep".
std::string toString(ViewpointKind kind);

/// A candidate camera pose looking at `target`, with its gain, cost and utility.
struct Viewpoint {
  Pose pose = Pose::Identity();
  Vec3 target = Vec3::Zero();
  ViewpointKind kind = ViewpointKind::Roi;
  double gain = 0.0;     ///< information gain IG
  double cost = 0.0;     ///< C: Euclidean distance from the current camera (m)
  double utility = 0.0;  ///< U = IG − α·C
};

/// The camera pose at `eye` looking at `target` with the image upright: the view axis points at
/// the target and the image's horizontal axis stays level (no roll about the view axis). Looking
/// straight down or up, where "level" is undefined, the image's up points along world +x (−x).
Pose uprightView(const Vec3& eye, const Vec3& target);

}  // namespace fruitcover::planning
