#pragma once
/// @file
/// Fresh temporary folders for tests. The name carries the process id, so tests that ctest runs
/// in parallel (each in its own process), or two builds testing at once, never share a folder.

#include <unistd.h>

#include <filesystem>
#include <string>

namespace fruitcover::testing {

/// An empty folder "<tmp>/fruitcover-<pid>-<name>", created anew (anything there is removed).
inline std::filesystem::path scratchDir(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("fruitcover-" + std::to_string(::getpid()) + "-" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace fruitcover::testing
