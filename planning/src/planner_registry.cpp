#include "fruitcover/planning/planner_registry.hpp"

#include "fruitcover/core/error.hpp"

#include <fmt/format.h>

namespace fruitcover::planning {

// Each line of planners.inc declares the function of one planner file and adds it to the list.
#define FRUITCOVER_PLANNER(describe) PlannerInfo describe();
#include "planners/planners.inc"
#undef FRUITCOVER_PLANNER

const std::vector<PlannerInfo>& plannerRegistry() {
  static const std::vector<PlannerInfo> planners{
#define FRUITCOVER_PLANNER(describe) describe(),
#include "planners/planners.inc"
#undef FRUITCOVER_PLANNER
  };
  return planners;
}

std::vector<std::string> plannerNames() {
  std::vector<std::string> names;
  for (const PlannerInfo& info : plannerRegistry()) names.push_back(info.name);
  return names;
}

const PlannerInfo& findPlanner(const std::string& name, const std::string& what) {
  for (const PlannerInfo& info : plannerRegistry()) {
    if (info.name == name) return info;
  }
  throw InputError(fmt::format("{}: expected one of {}, got '{}'", what, fmt::join(plannerNames(), ", "), name));
}

std::string plannerHelp() {
  std::string text;
  for (const PlannerInfo& info : plannerRegistry()) text += fmt::format("  {:<9} {}\n", info.name, info.description);
  return text;
}

}  // namespace fruitcover::planning
