#pragma once
/// @file
/// Locating ../shared test data from tests. Tests that need it fail (never skip) when it is
/// missing, so CI cannot pass without running them.

#include <gtest/gtest.h>

#include <filesystem>

namespace fruitcover::testing {

/// The shared folder beside the source tree (set by CMake as FRUITCOVER_SHARED_DIR).
inline std::filesystem::path sharedDir() { return std::filesystem::path(FRUITCOVER_SHARED_DIR); }
inline std::filesystem::path gazeboDir() { return sharedDir() / "gazebo"; }
inline std::filesystem::path worldFile(const std::string& name) { return gazeboDir() / "worlds" / (name + ".world"); }
inline std::filesystem::path modelsDir() { return gazeboDir() / "models"; }

}  // namespace fruitcover::testing

/// Fails the current test loudly when ../shared/gazebo is not there.
#define FRUITCOVER_REQUIRE_SHARED_DATA()                                                            \
  ASSERT_TRUE(std::filesystem::is_directory(::fruitcover::testing::gazeboDir()))                   \
      << "shared test data missing: expected " << ::fruitcover::testing::gazeboDir()               \
      << " (the paper authors' Gazebo assets beside the checkout)"
