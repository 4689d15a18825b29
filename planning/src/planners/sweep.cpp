// sweep: a row's no-planning baseline (issue 36). Fixed views at stations along the row, from the
// plants' −y side (the rail's aisle): `levels` heights per station, a station every
// `station_spacing` metres, visited in order along +x, bottom to top and top to bottom in turn so
// that the arm never swings back across the row's height. With a rail in each aisle, then the
// same from the +y side, back along −x: one change of aisle at the row's end. A view the arm cannot reach is skipped;
// when every view has been visited the sweep is complete and the planner makes no more motions.

#include "fruitcover/planning/planner_registry.hpp"

#include <fmt/format.h>

namespace fruitcover::planning {
namespace {

class SweepPlanner : public PlannerPolicy {
 public:
  PlannerStep step(PlannerCore& core, RobotInterface& robot, ObservationSource& cameras) override {
    if (views_.empty()) {
      const Aabb& region = *core.params().global.sampling_region;
      views_ = stationViews(region, core.params().sweep, region.min.x(), region.max.x());
      if (robot.aisles() == 2) {
        std::vector<Pose> back = stationViews(region, core.params().sweep, region.min.x(), region.max.x(), 1);
        views_.insert(views_.end(), back.rbegin(), back.rend());
      }
    }
    PlannerStep out;
    out.kind = ViewpointKind::Sweep;
    for (; next_ < views_.size(); ++next_) {
      const Pose& view = views_[next_];
      if (!robot.inWorkspace(view.translation()) || !robot.reachable(view)) {
        ++skipped_;
        continue;
      }
      const MotionResult motion = core.moveAndObserve(robot, cameras, view);
      out.motion = motion;
      if (!motion.ok) {
        ++skipped_;
        continue;
      }
      ++next_;
      out.moved = true;
      out.message = fmt::format("sweep view {} of {}", next_, views_.size());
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
  return {"sweep", "a row's no-planning baseline: fixed views at stations along the row, from the −y aisle (and back from the +y one)",
          {"global_planner", "sweep"}, false, [] { return std::make_unique<SweepPlanner>(); }};
}

}  // namespace fruitcover::planning
