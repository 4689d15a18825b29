#include "common.hpp"

#include "fruitcover/scene/ground_truth.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <iostream>

namespace fruitcover::cli {
namespace {

nlohmann::json vecJson(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json sceneJson(const scene::Scene& s, const scene::GroundTruth& truth) {
  nlohmann::json plants = nlohmann::json::array();
  for (const scene::Model& model : s.models) {
    if (!model.is_plant) {
      continue;
    }
    const auto pose = xyzRpyFromPose(model.world_from_model);
    plants.push_back({{"name", model.name},
                      {"pose", {pose[0], pose[1], pose[2], pose[3], pose[4], pose[5]}},
                      {"fruits", truth.fruitsOf(model.name).size()}});
  }
  nlohmann::json fruits = nlohmann::json::array();
  for (const scene::Fruit& fruit : truth.fruits) {
    fruits.push_back({{"id", fruit.id},
                      {"plant", fruit.plant},
                      {"center", vecJson(fruit.center)},
                      {"min", vecJson(fruit.box.min)},
                      {"max", vecJson(fruit.box.max)}});
  }
  return {{"name", s.name},     {"source", s.source},   {"base", toString(s.base)},
          {"plants", plants},   {"fruits", fruits},     {"triangles", s.triangleCount()}};
}

void printText(const scene::Scene& s, const scene::GroundTruth& truth) {
  fmt::print("scene {} ({}), base: {}\n", s.name, s.source, toString(s.base));
  fmt::print("{} models, {} plants, {} fruits, {} triangles\n", s.models.size(), s.plantCount(), truth.fruits.size(),
             s.triangleCount());
  fmt::print("\n{:<36} {:>28} {:>7}\n", "plant", "position (m)", "fruits");
  for (const scene::Model& model : s.models) {
    if (model.is_plant) {
      fmt::print("{:<36} {:>28} {:>7}\n", model.name, formatVec(model.world_from_model.translation(), 3),
                 truth.fruitsOf(model.name).size());
    }
  }
  fmt::print("\n{:>4} {:<30} {:>24} {:>20}\n", "id", "plant", "centre (m)", "size (cm)");
  for (const scene::Fruit& fruit : truth.fruits) {
    fmt::print("{:>4} {:<30} {:>24} {:>20}\n", fruit.id, fruit.plant, formatVec(fruit.center, 3),
               formatVec(100.0 * fruit.box.size(), 1));
  }
}

}  // namespace

CommandRunner addSceneInfoCommand(CLI::App& app) {
  CLI::App* command = app.add_subcommand("scene-info", "List a scene's plants and ground-truth fruits");
  auto options = std::make_shared<SceneOptions>();
  auto json = std::make_shared<bool>(false);
  auto pattern = std::make_shared<std::string>(scene::FruitMaterialPattern::kDefault);
  options->add(*command);
  command->add_flag("--json", *json, "print JSON (keys: plants, fruits, triangles) instead of tables");
  command->add_option("--fruit-pattern", *pattern, "regular expression for fruit material or texture names")
      ->capture_default_str();
  return [options, json, pattern]() {
    scene::MeshLibrary meshes;
    const scene::FruitMaterialPattern fruit_pattern(*pattern);
    const scene::Scene s = scene::loadScene(options->request(), meshes);
    const scene::GroundTruth truth = scene::extractGroundTruth(s, fruit_pattern);
    if (*json) {
      std::cout << sceneJson(s, truth).dump(2) << "\n";
    } else {
      printText(s, truth);
    }
    return 0;
  };
}

}  // namespace fruitcover::cli
