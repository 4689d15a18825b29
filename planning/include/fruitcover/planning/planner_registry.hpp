#pragma once
/// @file
/// The planners by name: one registration per planner (planning/src/planners/planners.inc) gives
/// its name, a one-line description, the parameter sets it reads and its factory. `run`,
/// `experiment`, `report` and `--help` all take their planner names from here.

#include "fruitcover/planning/planner.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace fruitcover::planning {

/// One registered planner.
struct PlannerInfo {
  std::string name;                          ///< what --planner takes
  std::string description;                   ///< one line, for --help and the docs
  std::vector<std::string> parameter_sets;   ///< sections of the trial configuration it reads
  bool uses_camera_array = false;            ///< needs the 3×3 array's images (3D Move to See)
  std::function<std::unique_ptr<PlannerPolicy>()> make;
  bool needs_rail = false;  ///< plans along a rail (the row planner): refused on another base
};

/// Every registered planner, in registration order (the order of reports).
const std::vector<PlannerInfo>& plannerRegistry();
/// The registered names, in order.
std::vector<std::string> plannerNames();
/// The planner called `name`; throws InputError naming `what` and listing the names otherwise.
const PlannerInfo& findPlanner(const std::string& name, const std::string& what);
/// "name: description" lines, for --help.
std::string plannerHelp();

}  // namespace fruitcover::planning
