// combined: the paper's Algorithm 1. Ask 3D Move to See while fewer than max_moves steps were made
// in a row; when its delta exceeds the threshold, step and continue; else reset the count and plan
// globally.

#include "fruitcover/planning/planner_registry.hpp"

namespace fruitcover::planning {
namespace {

class CombinedPlanner : public PlannerPolicy {
 public:
  explicit CombinedPlanner(bool paper) : steps_(paper) {}
  PlannerStep step(PlannerCore& core, RobotInterface& robot, ObservationSource& cameras) override {
    return steps_.step(core, robot, cameras);
  }

 private:
  CombinedSteps steps_;
};

}  // namespace

PlannerInfo combinedPlanner() {
  return {"combined", "Algorithm 1: 3D Move to See while it improves the view (at most max_moves steps), else the global planner",
          {"global_planner", "move_to_see"}, true, [] { return std::make_unique<CombinedPlanner>(false); }};
}

PlannerInfo combinedPaperPlanner() {
  return {"combined-paper",
          "Algorithm 1 with the paper's 3D Move to See steps (a straight move turned fully onto the target, whatever "
          "move_to_see.step_motion and max_turn say): the reference the combined planner is measured against",
          {"global_planner", "move_to_see"}, true, [] { return std::make_unique<CombinedPlanner>(true); }};
}

}  // namespace fruitcover::planning
