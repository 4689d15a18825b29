#include "common.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/map/roi_map.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/sim/trial.hpp"
#include "fruitcover/sim/viewer.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>

namespace fruitcover::cli {

CommandRunner addViewCommand(CLI::App& app) {
  CLI::App* command = app.add_subcommand(
      "view", "Write a trial (or a map) as one self-contained interactive 3D page (three.js inlined; opens from file://)");
  auto trial_dir = std::make_shared<std::string>();
  auto map_file = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto options = std::make_shared<SceneOptions>();
  CLI::Option* trial_option = command->add_option("trial", *trial_dir, "a trial folder written by `fruitcover run`");
  CLI::Option* map_option = command->add_option("--map", *map_file, "a map (.ot) instead of a trial");
  trial_option->excludes(map_option);
  command->add_option("--out", *out, "the page (default: viewer.html in the trial folder, or beside the map)");
  options->add(*command);
  return [=]() {
    namespace fs = std::filesystem;
    sim::ViewerInput input;
    std::optional<fruits::FruitMap> roi_map;
    std::optional<scene::GroundTruth> truth;
    scene::MeshLibrary meshes;
    fs::path target;
    if (!trial_dir->empty()) {
      const fs::path dir = *trial_dir;
      for (const char* name : {"config.yaml", "map.ot", "metrics.csv", "trajectory.csv"}) {
        requireReadableFile(dir / name, fmt::format("trial file (is {} a trial folder?)", dir.string()));
      }
      sim::TrialConfig config;
      sim::readTrialConfig(dir / "config.yaml", config);
      roi_map = fruits::FruitMap::load(dir / "map.ot", config.planner.map);
      const bool scene_given = !options->world.empty() || !options->scenario.empty();
      const scene::Scene s = scene::loadScene(scene_given ? options->request() : config.scene.request((dir / "config.yaml").string()), meshes);
      truth = scene::extractGroundTruth(s);
      input.title = config.scene.displayName();
      input.metrics_csv = readFile(dir / "metrics.csv");
      input.trajectory_csv = readFile(dir / "trajectory.csv");
      input.metrics_source = (dir / "metrics.csv").string();
      input.trajectory_source = (dir / "trajectory.csv").string();
      input.robots = sim::trialRobots(config);
      target = out->empty() ? dir / "viewer.html" : fs::path(*out);
    } else if (!map_file->empty()) {
      requireReadableFile(*map_file, "map file");
      roi_map = fruits::FruitMap::load(*map_file);
      if (!options->world.empty() || !options->scenario.empty()) {
        truth = scene::extractGroundTruth(scene::loadScene(options->request(), meshes));
      }
      input.title = fs::path(*map_file).stem().string();
      target = out->empty() ? fs::path(*map_file).replace_extension(".html") : fs::path(*out);
    } else {
      throw InputError("give a trial folder (fruitcover view out/paper-1) or --map FILE.ot");
    }
    requireWritableFile(target);
    input.map = &*roi_map;
    if (truth) input.truth = &*truth;
    const std::string html = sim::viewerHtml(input);
    writeFileAtomic(target, html);
    spdlog::info("wrote {} ({:.1f} MB)", target.string(), static_cast<double>(html.size()) / 1e6);
    fmt::print("{}\n", target.string());
    return 0;
  };
}

}  // namespace fruitcover::cli
