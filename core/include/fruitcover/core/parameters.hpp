#pragma once
/// @file
/// What a parameter set's declaration needs (see config.hpp for the archives that read, write and
/// document it): limits of numbers, choices of strings, and names of enum values. Light on purpose:
/// every header with a parameter set includes it, none of them pulls in YAML.

#include "fruitcover/core/error.hpp"

#include <fmt/format.h>

#include <limits>
#include <span>
#include <string>
#include <vector>

namespace fruitcover {

/// A YAML node with where it came from (yaml_fields.hpp); declared here so that parameter sets can
/// offer `fromYaml` without their headers pulling in YAML.
class YamlField;

/// Inclusive limits of a numeric parameter.
struct Range {
  double lo = -std::numeric_limits<double>::max();
  double hi = std::numeric_limits<double>::max();
};

/// The allowed values of a string parameter (empty: any string).
struct Choices {
  std::vector<std::string> values;
};

/// One named value of an enum. An enum is a parameter type when a function
/// `std::span<const EnumName<E>> enumNames(E)` is found for it by argument-dependent lookup.
template <class E>
struct EnumName {
  E value;
  const char* name;
};

/// The name of an enum value (from its enumNames table).
template <class E>
std::string enumToString(E value) {
  for (const EnumName<E>& entry : enumNames(E{})) {
    if (entry.value == value) return entry.name;
  }
  return "unknown";
}

/// The enum value called `text`; throws InputError naming `what` and listing the names otherwise.
template <class E>
E enumFromString(const std::string& text, const std::string& what) {
  std::string names;
  for (const EnumName<E>& entry : enumNames(E{})) {
    if (text == entry.name) return entry.value;
    names += (names.empty() ? "" : ", ") + std::string(entry.name);
  }
  throw InputError(fmt::format("{}: expected one of {}, got '{}'", what, names, text));
}

}  // namespace fruitcover
