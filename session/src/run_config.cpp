#include "fruitcover/session/run_config.hpp"

#include <fmt/format.h>

namespace fruitcover::session {

void RunConfig::validate(const std::string& source) const {
  camera.validate(fmt::format("{}: camera", source));
  planner.map.validate(fmt::format("{}: map", source));
  planner.detector.validate(fmt::format("{}: detector", source));
  planner.move_to_see.detector.validate(fmt::format("{}: move_to_see.detector", source));
  planner.global.validate(fmt::format("{}: global_planner", source));
}

}  // namespace fruitcover::session
