// sweep: a row's no-planning baseline (issue 36). Fixed views at stations along the row, from the
// plants' −y side (the rail's aisle): `levels` heights per station, a station every
// `station_spacing` metres, visited in order along +x, bottom to top and top to bottom in turn so
// that the arm never swings back across the row's height. A view the arm cannot reach is skipped;
// when every view has been visited the sweep is complete and the planner makes no more motions.

#include "fruitcover/planning/planner_registry.hpp"

#include <fmt/format.h>

#include <cmath>

namespace fruitcover::planning {
namespace {

/// The sweep's camera poses in visiting order, for a sampling region and the sweep's parameters.
std::vector<Pose> sweepViews(const Aabb& region, const SweepPlannerParams& p) {
  const double length = region.max.x() - region.min.x();
  const auto stations = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(length / p.station_spacing - 1e-9)));
  const double step = length / static_cast<double>(stations);
  const double height = region.max.z() - region.min.z();
  const double eye_y = region.min.y() - p.view_distance;
  std::vector<Pose> views;
  for (std::size_t s = 0; s < stations; ++s) {
    const double x = region.min.x() + step * (static_cast<double>(s) + 0.5);
    for (int k = 0; k < p.levels; ++k) {
      const int level = s % 2 == 0 ? k : p.levels - 1 - k;  // serpentine over the height
      const double z = region.min.z() + height * (static_cast<double>(level) + 0.5) / static_cast<double>(p.levels);
      // Straight across the row, level: what a fixed camera rig on the trolley would see.
      views.push_back(uprightView(Vec3(x, eye_y, z), Vec3(x, eye_y + 1.0, z)));
    }
  }
  return views;
}

class SweepPlanner : public PlannerPolicy {
 public:
  PlannerStep step(PlannerCore& core, RobotInterface& robot, ObservationSource& cameras) override {
    if (views_.empty()) views_ = sweepViews(*core.params().global.sampling_region, core.params().sweep);
    PlannerStep out;
    out.kind = ViewpointKind::Sweep;
    for (; next_ < views_.size(); ++next_) {
      const Pose& view = views_[next_];
      if (!robot.inWorkspace(view.translation()) || !robot.reachable(view)) {
        ++skipped_;
        continue;
      }
      const MotionResult motion = withoutThrowing([&] { return robot.moveTo(view); });
      out.motion = motion;
      if (!motion.ok) {
        ++skipped_;
        continue;
      }
      ++next_;
      out.moved = true;
      out.message = fmt::format("sweep view {} of {}", next_, views_.size());
      core.integrate(robot, cameras);
      out.camera = robot.cameraPose();
      return out;
    }
    out.message = fmt::format("sweep complete: {} views, {} of them out of reach or without a motion", views_.size(), skipped_);
    out.camera = robot.cameraPose();
    return out;
  }

 private:
  std::vector<Pose> views_;  ///< made on the first step, from the trial's sampling region
  std::size_t next_ = 0;     ///< the next view to visit
  std::size_t skipped_ = 0;
};

}  // namespace

PlannerInfo sweepPlanner() {
  return {"sweep", "a row's no-planning baseline: fixed views at stations along the row, from the −y aisle",
          {"global_planner", "sweep"}, false, [] { return std::make_unique<SweepPlanner>(); }};
}

}  // namespace fruitcover::planning
