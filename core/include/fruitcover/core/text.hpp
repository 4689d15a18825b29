#pragma once
/// @file
/// Parsing numbers out of user text (SDF element bodies, command-line vectors, views files), and
/// text into HTML and base64.

#include "fruitcover/core/geometry.hpp"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace fruitcover {

/// Result of parsing whitespace-separated numbers: the values, or the first token that is not a
/// finite number (strtod syntax; "nan", "inf" and trailing garbage are rejected).
struct ParsedNumbers {
  std::vector<double> values;
  std::optional<std::string> bad_token;
};

ParsedNumbers parseFiniteNumbers(std::string_view text);

/// How far from the world origin a position may be (m): 10 km, far beyond any glasshouse, so that
/// a typo such as 1e308 is refused instead of overflowing voxel keys downstream.
inline constexpr double kMaxWorldCoordinate = 1e4;

/// Parses "ex ey ez tx ty tz" (eye, then target) into an upright camera pose; throws InputError
/// naming `what` for anything but six finite numbers within ±kMaxWorldCoordinate with eye ≠ target.
Pose parseLookAt(std::string_view text, const std::string& what);

/// Parses a views file: one "ex ey ez tx ty tz" per line, blank lines and '#' comments skipped;
/// errors name `source` and the line. At least one view is required.
std::vector<Pose> parseViews(std::string_view text, const std::string& source);

/// Text with &, <, >, " escaped for HTML (element text and double-quoted attributes).
std::string htmlEscape(std::string_view text);

/// True when `text` is valid UTF-8 (no overlong forms, surrogates or code points past U+10FFFF).
bool isValidUtf8(std::string_view text);

/// Standard base64 (RFC 4648, with padding): figures inlined as data URIs, binary arrays in pages.
std::string base64(std::string_view bytes);

}  // namespace fruitcover
