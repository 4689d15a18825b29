#include "fruitcover/session/run_config.hpp"

#include "fruitcover/core/error.hpp"

#include <fmt/format.h>

namespace fruitcover::session {

robot::BaseConfig RobotConfig::baseConfig(const std::string& what, int aisle) const {
  if (aisles && *aisles == 2 && base != "rail") {
    throw InputError(fmt::format("{}: robot.aisles: two aisles need a rail in each; expected robot.base: rail, got '{}'",
                                 what, base));
  }
  if (base != "rail") {
    return robot::BaseConfig::byName(base, what + ": robot.base");
  }
  if (aisle == 1 && !far_rail_start) {
    throw InputError(fmt::format("{}: robot.far_rail_start: a second aisle needs where its rail starts, [x, y, z]", what));
  }
  if (!rail_start || !rail_length) {
    throw InputError(fmt::format("{}: robot.rail_start and robot.rail_length: a rail base needs both (where the rail "
                                 "starts, [x, y, z], and its travel in m)",
                                 what));
  }
  try {
    const Vec3 start = aisle == 0 ? *rail_start : *far_rail_start;
    return robot::BaseConfig::rail(start + Vec3(0, 0, rail_height), *rail_length, aisle);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: robot.{}, robot.rail_length, robot.rail_height: {}", what,
                                 aisle == 0 ? "rail_start" : "far_rail_start", e.what()));
  }
}

void RunConfig::validate(const std::string& source) const {
  camera.validate(fmt::format("{}: camera", source));
  planner.map.validate(fmt::format("{}: map", source));
  planner.detector.validate(fmt::format("{}: detector", source));
  planner.move_to_see.detector.validate(fmt::format("{}: move_to_see.detector", source));
  planner.global.validate(fmt::format("{}: global_planner", source));
  planner.row.validate(fmt::format("{}: row", source));
  planner.vmp.validate(fmt::format("{}: vmp", source));
}

}  // namespace fruitcover::session
