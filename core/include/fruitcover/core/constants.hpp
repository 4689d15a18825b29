#pragma once
/// @file
/// Mathematical constants and the robot bases' names, spelled once.

#include <numbers>
#include <string>
#include <vector>

namespace fruitcover {

/// π, the one spelling of it in fruitcover.
inline constexpr double kPi = std::numbers::pi;

/// Degrees to radians.
constexpr double degrees(double deg) { return deg * kPi / 180.0; }

/// The robot bases by the names --base, configurations and experiment specs take: the static
/// pole, the ceiling gantry, the rail along a row (robot::BaseConfig builds each).
inline std::vector<std::string> baseNames() { return {"static", "gantry", "rail"}; }

}  // namespace fruitcover
