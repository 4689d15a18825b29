#include "common.hpp"

#include "fruitcover/core/error.hpp"
#include "fruitcover/core/text.hpp"

#include <fmt/format.h>

#include <cmath>
#include <sstream>

namespace fruitcover::cli {

void SceneOptions::add(CLI::App& command) {
  command.add_option("--world", world, "Gazebo SDF world (.world, .sdf) or fruitcover YAML scene (.yaml)");
  command.add_option("--scenario", scenario, "built-in scene of generated plants: paper-1, paper-2, paper-3");
  command.add_option("--model-path", model_paths,
                     "folder holding Gazebo models for model:// URIs (repeatable; GAZEBO_MODEL_PATH is searched after)");
  command.add_option("--scene-seed", scene_seed, "seed of the generated plants of a built-in scenario")
      ->capture_default_str();
}

scene::SceneRequest SceneOptions::request() const {
  if (world.empty() == scenario.empty()) {
    throw InputError("give exactly one of --world FILE and --scenario NAME");
  }
  scene::SceneRequest request;
  if (!world.empty()) {
    request.file = world;
  } else {
    request.scenario = scenario;
  }
  for (const std::string& folder : model_paths) {
    std::error_code ec;
    if (!std::filesystem::is_directory(folder, ec)) {
      throw InputError(fmt::format("--model-path {}: not a folder", folder));
    }
    request.model_path.emplace_back(folder);
  }
  request.scenario_seed = scene_seed;
  return request;
}

Pose parseLookAt(const std::string& text, const std::string& option) {
  const ParsedNumbers parsed = parseFiniteNumbers(text);
  if (parsed.bad_token) {
    throw InputError(fmt::format("{} '{}': '{}' is not a finite number", option, text, *parsed.bad_token));
  }
  const std::vector<double>& values = parsed.values;
  if (values.size() != 6) {
    throw InputError(fmt::format("{} '{}': expected 6 numbers \"ex ey ez tx ty tz\" (eye, then target), got {}", option,
                                 text, values.size()));
  }
  const Vec3 eye(values[0], values[1], values[2]);
  const Vec3 target(values[3], values[4], values[5]);
  if ((target - eye).norm() < 1e-6) {
    throw InputError(fmt::format("{} '{}': eye and target must differ", option, text));
  }
  return lookAtPose(eye, target);
}

}  // namespace fruitcover::cli
