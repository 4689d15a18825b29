// m2s (ablation): 3D Move to See whenever it has a step, else global *exploration* sampling only,
// so that 3DMTS alone finds and refines the fruit.

#include "fruitcover/planning/planner_registry.hpp"

namespace fruitcover::planning {
namespace {

class MoveToSeeFirstPlanner : public PlannerPolicy {
 public:
  PlannerStep step(PlannerCore& core, RobotInterface& robot, ObservationSource& cameras) override {
    PlannerStep out;
    if (core.tryMoveToSee(robot, cameras, out)) {
      return out;
    }
    PlannerStep global = core.globalStep(robot, cameras, true);
    global.m2s_delta = out.m2s_delta;
    return global;
  }
};

}  // namespace

PlannerInfo moveToSeePlanner() {
  return {"m2s", "ablation: 3D Move to See whenever it has a step, else exploration viewpoints only",
          {"global_planner", "move_to_see"}, true, [] { return std::make_unique<MoveToSeeFirstPlanner>(); }};
}

}  // namespace fruitcover::planning
