#pragma once
/// @file
/// Built-in scenes of generated plants laid out like the paper's three scenarios, and the
/// project's own YAML scene format.

#include "fruitcover/scene/mesh_io.hpp"
#include "fruitcover/scene/plant_generator.hpp"
#include "fruitcover/scene/scene.hpp"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace fruitcover::scene {

/// Names of the built-in scenarios: paper-1, paper-2, paper-3 (and their -distractors variants),
/// the occlusion benchmark occlusion-1 … occlusion-4, and the glasshouse rows row-12, row-48,
/// row-120 and their -both forms (any row-N and row-N-both is built too).
std::vector<std::string> scenarioNames();

/// Distance between neighbouring plants of a row-N scenario (m): a high-wire tomato row's.
inline constexpr double kRowSpacing = 0.5;
/// The longest row-N scenario.
inline constexpr int kMaxRowPlants = 1000;

/// A built-in scenario (REFERENCE §1) with generated plants of 7 fruits each:
/// - paper-1: static pole; two fruit plants and two fruitless ones at world14's positions (14 fruits).
/// - paper-2: ceiling gantry; four fruit plants at (±0.75, ±0.75, 0.031) (28 fruits).
/// - paper-3: ceiling gantry; 12 plants in rows x = ±0.75, y ∈ {±0.25, ±0.75, ±1.25}, z = 0.05,
///   fruit-bearing and fruitless alternating like a checkerboard (42 fruits).
/// - occlusion-1 … occlusion-4 (issue 37): paper-3's layout with leafier plants that hide more of
///   their fruit step by step (occlusionPlantParams; docs/plant_generator.md).
/// - row-N: a glasshouse row for the rail base: N plants of 7 fruits each along world x,
///   kRowSpacing apart from x = 0, each turned by its own angle (7·N fruits; row-120 is 59.5 m).
/// - row-N-both: the same row (the same plants for the same seed) with a rail in each aisle.
/// Every plant has its own seed drawn from `seed`, so plants differ from each other.
/// Throws InputError for an unknown name, listing the known ones.
Scene builtInScenario(const std::string& name, std::uint64_t seed = 1);

/// The plants of occlusion-`level` (1–4): leaf area about 0.5, 1, 2 and 3 times paper-3's (no
/// side-shoot leaves and more nodes bare; the default 0–2; 3–4; 6 per node) and the share of
/// fruits that get a leaf in front of them 0.2, 0.4 (paper-3's), 0.7 and 0.9, with shorter
/// peduncles from level 3 on, so that fruit hangs inside the canopy. occlusion-2's plants are
/// paper-3's. Throws InputError for another level.
PlantParams occlusionPlantParams(int level);

/// Adds the paper worlds' room: a floor, four walls at ±3.85 m and a ceiling at `ceiling_height`.
void addRoom(Scene& scene, double ceiling_height);

/// Adds a generated plant model called `name` at `pose`.
void addGeneratedPlant(Scene& scene, const std::string& name, const Pose& pose, const PlantParams& params,
                       std::uint64_t seed);

/// Reads the project's YAML scene format (see docs/scene_format.md). Mesh paths are relative to
/// the YAML file; `model://` URIs resolve through `model_path`. Errors name the file and field.
Scene loadYamlScene(const std::filesystem::path& path, const std::vector<std::filesystem::path>& model_path,
                    MeshLibrary& meshes);

/// What the user asked for on the command line: a world/scene file or a built-in scenario.
struct SceneRequest {
  std::optional<std::filesystem::path> file;  ///< .world/.sdf (SDF) or .yaml/.yml (our format)
  std::optional<std::string> scenario;        ///< a name from scenarioNames()
  std::vector<std::filesystem::path> model_path;  ///< --model-path folders, before GAZEBO_MODEL_PATH
  std::uint64_t scenario_seed = 1;
};

/// Loads the requested scene; exactly one of `file` and `scenario` must be set.
Scene loadScene(const SceneRequest& request, MeshLibrary& meshes);

}  // namespace fruitcover::scene
