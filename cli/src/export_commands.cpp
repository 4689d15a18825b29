#include "common.hpp"

#include "fruitcover/core/error.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/scene/mesh_io.hpp"
#include "fruitcover/scene/plant_generator.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

namespace fruitcover::cli {

CommandRunner addExportSceneCommand(CLI::App& app) {
  CLI::App* command = app.add_subcommand(
      "export-scene", "Write a scene's visual geometry as one mesh (glTF, GLB, OBJ, PLY or STL) for Blender or Gazebo");
  auto options = std::make_shared<SceneOptions>();
  auto out = std::make_shared<std::string>();
  auto plants_only = std::make_shared<bool>(false);
  options->add(*command);
  command->add_option("--out", *out, "output mesh file; its extension picks the format")->required();
  command->add_flag("--plants-only", *plants_only, "leave out the floor, walls and other structure");
  return [options, out, plants_only]() {
    scene::requireWritableMesh(*out);
    scene::MeshLibrary meshes;
    const scene::Scene s = scene::loadScene(options->request(), meshes);
    scene::TriangleMesh merged;
    for (const scene::VisualInstance& instance : s.visualInstances()) {
      if (*plants_only && !s.models[instance.model_index].is_plant) {
        continue;
      }
      merged.append(*instance.mesh, instance.world_from_mesh.cast<float>());
    }
    if (merged.triangles.empty()) {
      throw InputError(fmt::format("{}: nothing to export", s.source));
    }
    scene::exportMesh(merged, *out);
    spdlog::info("wrote {} ({} triangles)", *out, merged.triangleCount());
    return 0;
  };
}

CommandRunner addGeneratePlantCommand(CLI::App& app) {
  CLI::App* command = app.add_subcommand("generate-plant", "Generate one sweet-pepper plant and write it as a mesh");
  auto params_file = std::make_shared<std::string>();
  auto seed = std::make_shared<std::uint64_t>(1);
  auto no_fruits = std::make_shared<bool>(false);
  auto out = std::make_shared<std::string>();
  command->add_option("--params", *params_file, "YAML file of generator parameters (docs/plant_generator.md)")
      ->check(CLI::ExistingFile);
  command->add_option("--seed", *seed, "random seed; the same seed gives the same plant")->capture_default_str()->check(seedRange());
  command->add_flag("--no-fruits", *no_fruits, "a plant without fruits");
  command->add_option("--out", *out, "output mesh file (.gltf, .glb, .obj, .ply, .stl)")->required();
  return [params_file, seed, no_fruits, out]() {
    scene::requireWritableMesh(*out);
    scene::PlantParams params = params_file->empty() ? scene::PlantParams() : scene::PlantParams::fromFile(*params_file);
    if (*no_fruits) {
      params.fruit_count = scene::Range{0, 0};
    }
    const scene::TriangleMesh plant = [&] {
      try {
        return scene::generatePlant(params, *seed);
      } catch (const InputError& e) {
        throw InputError(fmt::format("{}: {}", params_file->empty() ? "the default plant parameters" : *params_file, e.what()));
      }
    }();
    scene::exportMesh(plant, *out);
    scene::Scene s;
    scene::addGeneratedPlant(s, "plant", Pose::Identity(), params, *seed);
    const scene::GroundTruth truth = scene::extractGroundTruth(s);
    spdlog::info("wrote {}: {} triangles, {} fruits, height {:.2f} m", *out, plant.triangleCount(), truth.fruits.size(),
                 plant.bounds().max.z());
    return 0;
  };
}

}  // namespace fruitcover::cli
