#include "fruitcover/session/run_config.hpp"

#include "fruitcover/core/error.hpp"

#include <fmt/format.h>

namespace fruitcover::session {

robot::BaseConfig RobotConfig::baseConfig(const std::string& what) const {
  if (base != "rail") {
    return robot::BaseConfig::byName(base, what + ": robot.base");
  }
  if (!rail_start || !rail_length) {
    throw InputError(fmt::format("{}: robot.rail_start and robot.rail_length: a rail base needs both (where the rail "
                                 "starts, [x, y, z], and its travel in m)",
                                 what));
  }
  try {
    return robot::BaseConfig::rail(*rail_start + Vec3(0, 0, rail_height), *rail_length);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: robot.rail_start, robot.rail_length, robot.rail_height: {}", what, e.what()));
  }
}

void RunConfig::validate(const std::string& source) const {
  camera.validate(fmt::format("{}: camera", source));
  planner.map.validate(fmt::format("{}: map", source));
  planner.detector.validate(fmt::format("{}: detector", source));
  planner.move_to_see.detector.validate(fmt::format("{}: move_to_see.detector", source));
  planner.global.validate(fmt::format("{}: global_planner", source));
  planner.row.validate(fmt::format("{}: row", source));
}

}  // namespace fruitcover::session
