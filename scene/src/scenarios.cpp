#include "fruitcover/scene/scenarios.hpp"
#include "fruitcover/core/constants.hpp"

#include "fruitcover/core/error.hpp"
#include "fruitcover/core/text.hpp"
#include "fruitcover/core/rng.hpp"
#include "fruitcover/core/yaml_fields.hpp"
#include "fruitcover/scene/sdf_loader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string_view>
#include <numbers>

namespace fruitcover::scene {
namespace fs = std::filesystem;
namespace {

void addBoxModel(Scene& scene, const std::string& name, const Pose& pose, const Vec3& size, const Material& material) {
  Model model;
  model.name = name;
  model.world_from_model = pose;
  model.is_static = true;
  Element element;
  element.name = "box";
  element.shape.kind = ShapeKind::Box;
  element.shape.size = size;
  element.shape.mesh = tessellate(element.shape, material);
  Element collision = element;
  collision.shape.mesh = nullptr;
  model.visuals.push_back(std::move(element));
  model.collisions.push_back(std::move(collision));
  scene.models.push_back(std::move(model));
}

PlantParams scenarioPlantParams(bool with_fruits, bool distractors) {
  PlantParams params;
  // The paper's plants carry 7 fruits each (14 / 28 / 42 per scenario).
  params.fruit_count = with_fruits ? Range{7, 7} : Range{0, 0};
  // The -distractors variants: every plant, fruitless ones too, also carries one yellow and one
  // green fruit that no red-fruit planner should map; the red fruits stay those of the base scenario.
  if (distractors) params.distractor_count = Range{2, 2};
  return params;
}

constexpr std::string_view kDistractorSuffix = "-distractors";
constexpr std::string_view kOcclusionPrefix = "occlusion-";

/// The level of an "occlusion-K" layout (1–4), or 0 for any other name.
int occlusionLevel(const std::string& layout) {
  if (!layout.starts_with(kOcclusionPrefix) || layout.size() != kOcclusionPrefix.size() + 1) return 0;
  const char c = layout.back();
  return c >= '1' && c <= '4' ? c - '0' : 0;
}
constexpr std::string_view kRowPrefix = "row-";
constexpr std::string_view kBothAislesSuffix = "-both";

/// The plant count of a "row-N" layout (1 ≤ N ≤ kMaxRowPlants), or 0 for any other name.
int rowPlantCount(const std::string& layout) {
  if (!layout.starts_with(kRowPrefix) || layout.size() == kRowPrefix.size() || layout.size() > kRowPrefix.size() + 4) {
    return 0;
  }
  int count = 0;
  for (const char c : layout.substr(kRowPrefix.size())) {
    if (c < '0' || c > '9') return 0;
    count = count * 10 + (c - '0');
  }
  return count >= 1 && count <= kMaxRowPlants ? count : 0;
}

/// A glasshouse row: plants along world x, kRowSpacing apart from x = 0, every one bearing 7
/// fruits, each turned about z by its own seeded angle; a floor under the row and 2 m past its ends,
/// no walls (a row is far longer than the paper's room).
void addRow(Scene& scene, int count, const Rng& rng, bool distractors) {
  scene.base = BaseKind::Rail;
  const double length = kRowSpacing * (count - 1);
  Material floor = neutralGrey();
  floor.name = "floor";
  floor.diffuse = Eigen::Vector3f(0.53f, 0.52f, 0.50f);  // as the room's floor (addRoom says why)
  addBoxModel(scene, "floor", poseFromXyzRpy(0.5 * length, 0, 0.005, 0, 0, 0), Vec3(length + 4.0, 4.0, 0.01), floor);
  for (int i = 0; i < count; ++i) {
    Rng plant_rng = rng.fork(static_cast<std::uint64_t>(i));
    // About one plant seed in 250 grows a plant that cannot hold 7 fruits (row-243 had the first):
    // that plant takes the next seed of its own generator, so every row of the documented range
    // builds, and every plant that fitted at its first seed is the plant it always was.
    for (int attempt = 1;; ++attempt) {
      const std::uint64_t plant_seed = plant_rng.nextU64();
      const double yaw = plant_rng.uniform(0.0, 2.0 * kPi);
      try {
        addGeneratedPlant(scene, fmt::format("plant_{}", i), poseFromXyzRpy(kRowSpacing * i, 0, 0.03, 0, 0, yaw),
                          scenarioPlantParams(true, distractors), plant_seed);
        break;
      } catch (const InputError&) {
        if (attempt == 16) throw;
      }
    }
  }
}

}  // namespace

std::vector<std::string> scenarioNames() {
  return {"paper-1", "paper-2", "paper-3", "paper-1-distractors", "paper-2-distractors", "paper-3-distractors",
          "occlusion-1", "occlusion-2", "occlusion-3", "occlusion-4", "row-12", "row-48", "row-120", "row-12-both", "row-48-both", "row-120-both"};
}

void addRoom(Scene& scene, double ceiling_height) {
  Material floor = neutralGrey();
  floor.name = "floor";
  // A warm grey whose saturation (≈ 6 %) stays well below the ROI detector's 30/255: a browner
  // floor (0.55, 0.52, 0.48) had 12.7 % and its lit patches were mapped as fruit.
  floor.diffuse = Eigen::Vector3f(0.53f, 0.52f, 0.50f);
  addBoxModel(scene, "floor", poseFromXyzRpy(0, 0, 0.005, 0, 0, 0), Vec3(7.7, 7.7, 0.01), floor);
  const Material wall = neutralGrey();
  const double half_pi = kPi / 2.0;
  addBoxModel(scene, "wall_south", poseFromXyzRpy(0, -3.85, 1.4, 0, 0, 0), Vec3(7.5, 0.2, 2.8), wall);
  addBoxModel(scene, "wall_north", poseFromXyzRpy(0, 3.85, 1.4, 0, 0, 0), Vec3(7.5, 0.2, 2.8), wall);
  addBoxModel(scene, "wall_east", poseFromXyzRpy(3.85, 0, 1.4, 0, 0, half_pi), Vec3(7.5, 0.2, 2.8), wall);
  addBoxModel(scene, "wall_west", poseFromXyzRpy(-3.85, 0, 1.4, 0, 0, half_pi), Vec3(7.5, 0.2, 2.8), wall);
  addBoxModel(scene, "ceiling", poseFromXyzRpy(0, 0, ceiling_height + 0.1, 0, 0, 0), Vec3(7.7, 7.7, 0.2), wall);
}

PlantParams occlusionPlantParams(int level) {
  if (level < 1 || level > 4) throw InputError(fmt::format("occlusion level {}: expected 1 to 4", level));
  PlantParams params = scenarioPlantParams(true, false);
  const auto index = static_cast<std::size_t>(level - 1);
  // Leaf area per node: (1 − leaf_skip) × (1 + 0.64 × mean side-shoot leaves), a side-shoot
  // leaf being 0.8 times as long: 0.7 × 1, 0.85 × 1.64, 0.85 × 3.24 and 0.85 × 4.84 — about half,
  // once, twice and three times paper-3's 0.85 × 1.64.
  constexpr Range kExtraLeaves[] = {{0, 0}, {0, 2}, {3, 4}, {6, 6}};
  constexpr double kLeafSkip[] = {0.3, 0.15, 0.15, 0.15};
  constexpr double kOccluded[] = {0.2, 0.4, 0.7, 0.9};
  params.extra_leaves = kExtraLeaves[index];
  params.leaf_skip = kLeafSkip[index];
  params.occluded_fraction = kOccluded[index];
  if (level >= 3) params.peduncle_length = Range{0.008, 0.018};  // the fruit hangs close in, among the leaves
  return params;
}

void addGeneratedPlant(Scene& scene, const std::string& name, const Pose& pose, const PlantParams& params,
                       std::uint64_t seed) {
  Model model;
  model.name = name;
  model.world_from_model = pose;
  model.is_static = true;
  model.is_plant = true;
  Element visual;
  visual.name = "plant";
  visual.shape.kind = ShapeKind::Mesh;
  visual.shape.uri = fmt::format("generated://plant?seed={}", seed);
  visual.shape.mesh = std::make_shared<const TriangleMesh>(generatePlant(params, seed));
  model.visuals.push_back(std::move(visual));
  scene.models.push_back(std::move(model));
}

Scene builtInScenario(const std::string& name, std::uint64_t seed) {
  Scene scene;
  scene.name = name;
  scene.source = "built-in scenario " + name;
  const bool distractors = name.size() > kDistractorSuffix.size() && name.ends_with(kDistractorSuffix);
  const std::string layout = distractors ? name.substr(0, name.size() - kDistractorSuffix.size()) : name;
  const Rng rng(seed);
  std::uint64_t plant_index = 0;
  const int occlusion = occlusionLevel(layout);
  const auto plant = [&](const std::string& plant_name, const Vec3& position, bool fruits) {
    Rng plant_rng = rng.fork(plant_index++);
    PlantParams params = scenarioPlantParams(fruits, distractors);
    if (occlusion > 0) {
      params = occlusionPlantParams(occlusion);
      if (!fruits) params.fruit_count = Range{0, 0};
      if (distractors) params.distractor_count = Range{2, 2};
    }
    addGeneratedPlant(scene, plant_name, poseFromXyzRpy(position.x(), position.y(), position.z(), 0, 0, 0), params,
                      plant_rng.nextU64());
  };
  if (layout == "paper-1") {
    scene.base = BaseKind::StaticPole;
    addRoom(scene, 2.9);
    // world14's positions, sunk plants included (REFERENCE §1).
    plant("plant_0", Vec3(0.232895, 0.551438, 0.080811), true);
    plant("plant_1", Vec3(-0.295838, 0.568187, -0.047382), true);
    plant("plant_2", Vec3(0.605944, 0.625759, -0.072361), false);
    plant("plant_3", Vec3(0.798067, 0.256554, -0.180212), false);
  } else if (layout == "paper-2") {
    scene.base = BaseKind::CeilingGantry;
    addRoom(scene, 4.0);
    int k = 0;
    for (const double x : {0.75, -0.75}) {
      for (const double y : {0.75, -0.75}) {
        plant(fmt::format("plant_{}", k++), Vec3(x, y, 0.030814), true);
      }
    }
  } else if (layout == "paper-3" || occlusion > 0) {
    scene.base = BaseKind::CeilingGantry;
    addRoom(scene, 4.0);
    const double xs[] = {-0.75, 0.75};
    const double ys[] = {-1.25, -0.75, -0.25, 0.25, 0.75, 1.25};
    int k = 0;
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 6; ++j) {
        plant(fmt::format("plant_{}", k++), Vec3(xs[i], ys[j], 0.05), (i + j) % 2 == 0);
      }
    }
  } else if (const int count = rowPlantCount(layout); count > 0) {
    addRow(scene, count, rng, distractors);
  } else if (const int both = layout.ends_with(kBothAislesSuffix)
                                  ? rowPlantCount(layout.substr(0, layout.size() - kBothAislesSuffix.size()))
                                  : 0;
             both > 0) {
    // The same plants as row-N for the same seed: only the rails differ.
    addRow(scene, both, rng, distractors);
    scene.aisles = 2;
  } else {
    throw InputError(fmt::format("unknown scenario '{}' (expected one of: {}, or row-N and row-N-both for 1 ≤ N ≤ {} plants)", name,
                                 fmt::join(scenarioNames(), ", "), kMaxRowPlants));
  }
  return scene;
}

namespace {

Pose readPose(const YamlField& entry) {
  if (!entry.has("pose")) {
    return Pose::Identity();
  }
  const std::vector<double> v = entry["pose"].asDoubles(6);
  for (int i = 0; i < 6; ++i) {
    const double limit = i < 3 ? kMaxWorldCoordinate : 1e3;
    if (std::abs(v[static_cast<std::size_t>(i)]) > limit) {
      entry["pose"].fail(fmt::format("{} is not plausible ({} within ±{})", v[static_cast<std::size_t>(i)],
                                     i < 3 ? "positions" : "angles", limit));
    }
  }
  return poseFromXyzRpy(v[0], v[1], v[2], v[3], v[4], v[5]);
}

std::string entryName(const YamlField& entry, const std::string& fallback) {
  return entry.getString("name", fallback);
}

fs::path resolveScenePath(const YamlField& field, const fs::path& scene_file, const ModelPath& model_path) {
  const std::string text = field.asString();
  if (text.rfind("model://", 0) == 0) {
    const std::string rest = text.substr(8);
    const std::size_t slash = rest.find('/');
    const fs::path folder = model_path.findModel(rest.substr(0, slash));
    if (folder.empty()) {
      field.fail(fmt::format("cannot resolve '{}': model '{}' not found in the model path (searched: {})", text,
                             rest.substr(0, slash), model_path.describe()));
    }
    return slash == std::string::npos ? folder : folder / rest.substr(slash + 1);
  }
  const fs::path path(text);
  return path.is_absolute() ? path : scene_file.parent_path() / path;
}

void addYamlPlant(Scene& scene, const YamlField& entry, const fs::path& file, const ModelPath& model_path,
                  MeshLibrary& meshes) {
  entry.expectOnlyKeys({"name", "pose", "mesh", "scale", "generate"});
  const std::string name = entryName(entry, fmt::format("plant_{}", scene.plantCount()));
  if (entry.has("mesh") == entry.has("generate")) {
    entry.fail("a plant needs exactly one of 'mesh' and 'generate'");
  }
  const Pose pose = readPose(entry);
  if (entry.has("generate")) {
    const YamlField gen = entry["generate"];
    gen.expectOnlyKeys({"seed", "params", "fruits"});
    PlantParams params = gen.has("params") ? PlantParams::fromFile(resolveScenePath(gen["params"], file, model_path))
                                           : PlantParams();
    if (!gen.getBool("fruits", true)) {
      params.fruit_count = Range{0, 0};
    }
    const auto seed = static_cast<std::uint64_t>(gen.getInt("seed", 1, 0, std::numeric_limits<long long>::max()));
    try {
      addGeneratedPlant(scene, name, pose, params, seed);
    } catch (const InputError& e) {
      gen.fail(e.what());
    }
    return;
  }
  Model model;
  model.name = name;
  model.world_from_model = pose;
  model.is_plant = true;
  Element visual;
  visual.name = "plant";
  visual.shape.kind = ShapeKind::Mesh;
  visual.shape.uri = entry["mesh"].asString();
  if (entry.has("scale")) {
    visual.shape.scale = entry["scale"].asVec3();
    if ((visual.shape.scale.array() <= 0).any() || (visual.shape.scale.array() > 1e3).any()) {
      entry["scale"].fail("scale factors must be in (0, 1000]");
    }
  }
  const fs::path mesh_path = resolveScenePath(entry["mesh"], file, model_path);
  try {
    visual.shape.mesh = meshes.load(mesh_path);
  } catch (const InputError& e) {
    entry["mesh"].fail(e.what());
  }
  model.visuals.push_back(std::move(visual));
  scene.models.push_back(std::move(model));
}

}  // namespace

Scene loadYamlScene(const fs::path& path, const std::vector<fs::path>& model_path, MeshLibrary& meshes) {
  const YamlField doc = YamlField::loadFile(path);
  doc.expectOnlyKeys({"name", "base", "room", "background", "plants", "boxes"});
  const ModelPath search = ModelPath::withEnvironment(model_path);
  Scene scene;
  scene.source = path.string();
  scene.name = doc.getString("name", path.stem().string());
  if (doc.has("base")) {
    const YamlField base = doc["base"];
    scene.base = parseBaseKind(base.asString(), fmt::format("{}: base", path.string()));
  }
  if (doc.has("background")) {
    const Vec3 color = doc["background"].asVec3();
    if ((color.array() < 0.0).any() || (color.array() > 1.0).any()) {
      doc["background"].fail(fmt::format("expected an RGB colour with components in [0, 1], got {}", formatVec(color)));
    }
    scene.background = color.cast<float>();
  }
  if (const auto room = doc.optional("room")) {
    if (room->node().IsMap()) {
      room->expectOnlyKeys({"ceiling"});
      addRoom(scene, room->get("ceiling", 4.0, 1.0, 20.0));
    } else if (room->asBool()) {
      addRoom(scene, 4.0);
    }
  }
  if (const auto plants = doc.optional("plants")) {
    for (const YamlField& entry : plants->list()) {
      addYamlPlant(scene, entry, path, search, meshes);
    }
  }
  if (const auto boxes = doc.optional("boxes")) {
    for (const YamlField& entry : boxes->list()) {
      entry.expectOnlyKeys({"name", "pose", "size", "color"});
      Material material = neutralGrey();
      if (entry.has("color")) {
        const Vec3 color = entry["color"].asVec3();
        if ((color.array() < 0.0).any() || (color.array() > 1.0).any()) {
          entry["color"].fail(fmt::format("expected an RGB colour with components in [0, 1], got {}", formatVec(color)));
        }
        material.diffuse = color.cast<float>();
      }
      const Vec3 size = entry["size"].asVec3();
      if ((size.array() <= 0).any() || (size.array() > 1e4).any()) {
        entry["size"].fail("box sizes must be in (0, 10000] m");
      }
      addBoxModel(scene, entryName(entry, fmt::format("box_{}", scene.models.size())), readPose(entry), size, material);
    }
  }
  if (scene.models.empty()) {
    doc.fail("the scene has no plants and no boxes");
  }
  return scene;
}

Scene loadScene(const SceneRequest& request, MeshLibrary& meshes) {
  if (request.file.has_value() == request.scenario.has_value()) {
    throw InputError("give exactly one of --world FILE and --scenario NAME");
  }
  if (request.scenario) {
    return builtInScenario(*request.scenario, request.scenario_seed);
  }
  const fs::path& file = *request.file;
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  Scene scene = ext == ".yaml" || ext == ".yml" ? loadYamlScene(file, request.model_path, meshes)
                                                : loadSdfWorld(file, ModelPath::withEnvironment(request.model_path), meshes);
  validateScene(scene);
  return scene;
}

}  // namespace fruitcover::scene
