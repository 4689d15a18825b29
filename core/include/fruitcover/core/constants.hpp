#pragma once
/// @file
/// Mathematical constants, spelled once.

#include <numbers>

namespace fruitcover {

/// π, the one spelling of it in fruitcover.
inline constexpr double kPi = std::numbers::pi;

/// Degrees to radians.
constexpr double degrees(double deg) { return deg * kPi / 180.0; }

}  // namespace fruitcover
