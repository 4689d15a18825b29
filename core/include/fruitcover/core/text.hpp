#pragma once
/// @file
/// Parsing numbers out of user text (SDF element bodies, command-line vectors, views files).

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

}  // namespace fruitcover
