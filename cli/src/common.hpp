#pragma once
/// @file
/// Options and helpers shared by the fruitcover subcommands.

#include "fruitcover/scene/scenarios.hpp"

#include <CLI/CLI.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace fruitcover::cli {

/// --world FILE | --scenario NAME, --model-path DIR..., --scene-seed N.
struct SceneOptions {
  std::string world;
  std::string scenario;
  std::vector<std::string> model_paths;
  std::uint64_t scene_seed = 1;

  void add(CLI::App& command);
  /// The request, checked: exactly one of --world and --scenario, existing model-path folders.
  scene::SceneRequest request() const;
};

/// Parses "ex ey ez tx ty tz" (eye and target) into a camera pose; throws InputError naming `option`.
Pose parseLookAt(const std::string& text, const std::string& option);

/// Each subcommand registers itself and returns the function that runs it.
using CommandRunner = std::function<int()>;
CommandRunner addSceneInfoCommand(CLI::App& app);
CommandRunner addRenderCommand(CLI::App& app);
CommandRunner addExportSceneCommand(CLI::App& app);
CommandRunner addGeneratePlantCommand(CLI::App& app);
CommandRunner addMapCommand(CLI::App& app);
CommandRunner addPlanCommand(CLI::App& app);
CommandRunner addRunCommand(CLI::App& app);

}  // namespace fruitcover::cli
