// global: the global viewpoint planner alone (ROI-targeted and exploration sampling).

#include "fruitcover/planning/planner_registry.hpp"

namespace fruitcover::planning {
namespace {

class GlobalOnlyPlanner : public PlannerPolicy {
 public:
  PlannerStep step(PlannerCore& core, RobotInterface& robot, ObservationSource& cameras) override {
    return core.globalStep(robot, cameras, false);
  }
};

}  // namespace

PlannerInfo globalPlanner() {
  return {"global", "the global viewpoint planner alone (ROI-targeted, else exploration viewpoints)", {"global_planner"},
          false, [] { return std::make_unique<GlobalOnlyPlanner>(); }};
}

}  // namespace fruitcover::planning
