// combined: the paper's Algorithm 1. Ask 3D Move to See while fewer than max_moves steps were made
// in a row; when its delta exceeds the threshold, step and continue; else reset the count and plan
// globally.

#include "fruitcover/planning/planner_registry.hpp"

#include <fmt/format.h>

namespace fruitcover::planning {
namespace {

class CombinedPlanner : public PlannerPolicy {
 public:
  PlannerStep step(PlannerCore& core, RobotInterface& robot, ObservationSource& cameras) override {
    PlannerStep out;
    const int max_moves = core.params().move_to_see.max_moves;
    if (moves_ < max_moves && core.tryMoveToSee(robot, cameras, out)) {
      ++moves_;
      out.message += fmt::format(", move {} of {}", moves_, max_moves);
      return out;
    }
    moves_ = 0;
    PlannerStep global = core.globalStep(robot, cameras, false);
    global.m2s_delta = out.m2s_delta;
    return global;
  }

 private:
  int moves_ = 0;  ///< 3DMTS steps since the last global viewpoint
};

}  // namespace

PlannerInfo combinedPlanner() {
  return {"combined", "Algorithm 1: 3D Move to See while it improves the view (at most max_moves steps), else the global planner",
          {"global_planner", "move_to_see"}, true, [] { return std::make_unique<CombinedPlanner>(); }};
}

}  // namespace fruitcover::planning
