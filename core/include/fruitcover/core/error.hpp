#pragma once
/// @file
/// Error types shared by every layer.

#include <stdexcept>
#include <string>

namespace fruitcover {

/// A problem with something the user gave us (a file, an option, a config value).
/// The message names the file or option, the field, and what was expected; the CLI turns it
/// into exit status 2. Never thrown from the planner's hot loops.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace fruitcover
