#include "common.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/planning/planner_registry.hpp"
#include "fruitcover/sim/config_aliases.hpp"
#include "fruitcover/sim/trial.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>

namespace fruitcover::cli {
namespace {

// The plan-duration budget as a progress bar (a plain line every 10 % when not a terminal).
class BudgetProgress {
 public:
  void update(double done, double budget) {
    const double fraction = std::clamp(done / budget, 0.0, 1.0);
    const double elapsed = display_.elapsedSeconds();
    const double eta = fraction > 0.0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
    display_.update(fraction, fmt::format("{:5.1f} / {:.0f} s plan time, {:4.0f} s wall, ETA {:4.0f} s", done, budget, elapsed, eta));
  }
  void finish() { display_.finish(); }

 private:
  ProgressDisplay display_;
};

// A configuration alias as given on the command line (sim::trialConfigAliases).
struct AliasFlag {
  const sim::ConfigAlias* alias = nullptr;
  std::string value;
  bool switched = false;
  CLI::Option* option = nullptr;
  bool given() const { return option != nullptr && option->count() > 0; }
};

// Everything `run` takes from the command line.
struct RunFlags {
  SceneOptions scene;
  std::vector<std::string> config_files;
  std::string planner_config;
  std::string map_config;
  std::vector<std::string> sets;
  std::vector<AliasFlag> aliases;
  bool check = false;
  std::string out = "out/run";
};

// Applies "section.key=value" as a one-key YAML document, so it is checked like a file's value.
void applySet(const std::string& text, sim::TrialConfig& config) {
  sim::readTrialConfigText(assignmentAsYaml(text, "--set"), fmt::format("--set {}", text), config);
}

// Defaults, then --config files in order, then the per-set files, then the flags given (each the
// value of its configuration key), then --set.
sim::TrialConfig composeConfig(const RunFlags& f) {
  sim::TrialConfig config;
  for (const std::string& file : f.config_files) sim::readTrialConfig(file, config);
  if (!f.planner_config.empty()) {
    const YamlField node = YamlField::loadFile(f.planner_config);
    ConfigReader::read(node, config.planner.global);
    config.planner.global.validate(f.planner_config);
  }
  if (!f.map_config.empty()) {
    const YamlField node = YamlField::loadFile(f.map_config);
    ConfigReader::read(node, config.planner.map);
    config.planner.map.validate(f.map_config);
  }
  f.scene.applyTo(config.scene);
  for (const AliasFlag& flag : f.aliases) {
    if (!flag.given()) continue;
    const std::string value = flag.alias->switch_value.value_or(flag.value);
    sim::applyAlias(flag.alias->flag, value, fmt::format("--{} {}", flag.alias->flag, value), config);
  }
  for (const std::string& set : f.sets) applySet(set, config);
  config.validate("the command line");
  return config;
}

// The flag of every configuration alias, its help, default and check from the key's declaration.
void addAliases(CLI::App& command, RunFlags& f) {
  f.aliases.reserve(sim::trialConfigAliases().size());
  for (const sim::ConfigAlias& alias : sim::trialConfigAliases()) {
    AliasFlag& flag = f.aliases.emplace_back();
    flag.alias = &alias;
    std::string help = sim::aliasHelp(alias);
    if (alias.key == "trial.planner") help += ":\n" + planning::plannerHelp();
    if (alias.switch_value) {
      flag.option = command.add_flag("--" + alias.flag, flag.switched, help);
    } else {
      flag.option = command.add_option("--" + alias.flag, flag.value, help);
      const ConfigNode& declaration = sim::aliasDeclaration(alias);
      if (declaration.type.ends_with("string")) continue;  // any text
      flag.option->check(declaredValues(declaration));
    }
  }
  const auto option = [&](const std::string& name) {
    return std::find_if(f.aliases.begin(), f.aliases.end(), [&](const AliasFlag& a) { return a.alias->flag == name; })->option;
  };
  option("budget-per-metre")->excludes(option("budget"));
}

void addOptions(CLI::App& command, RunFlags& f) {
  f.scene.add(command);
  // The sections as the configuration declares them, never retyped here.
  std::string sections;
  for (const ConfigNode& section : ConfigWriter::tree(sim::TrialConfig{}).children) {
    sections += (sections.empty() ? "" : ", ") + section.name;
  }
  command.add_option("--config", f.config_files,
                     "trial configuration YAML (sections " + sections + "; docs/configuration.md); repeatable, later files win")
      ->check(CLI::ExistingFile);
  command.add_option("--planner-config", f.planner_config, "YAML with global planner parameters (docs/global_planner.md)")
      ->check(CLI::ExistingFile);
  command.add_option("--map-config", f.map_config, "YAML with map parameters (docs/configuration.md, section map)")
      ->check(CLI::ExistingFile);
  command.add_option("--set", f.sets, "override one value, SECTION.KEY=VALUE (e.g. global_planner.alpha=0.3); repeatable");
  addAliases(command, f);
  command.add_flag("--check", f.check,
                   "load the scene, resolve and check the configuration, print it as YAML on stdout, and stop");
  command.add_option("--out", f.out, "output folder")->capture_default_str();
}

}  // namespace

CommandRunner addRunCommand(CLI::App& app) {
  CLI::App* command = app.add_subcommand(
      "run", "Run one trial: a planner moves the arm until the plan-duration budget is spent; writes metrics, "
             "summary, configuration, trajectory and map (default: scenario paper-1, combined planner)");
  auto flags = std::make_shared<RunFlags>();
  addOptions(*command, *flags);
  return [flags]() {
    const sim::TrialConfig requested = composeConfig(*flags);
    // The output folder is checked (and staged) before the work, and replaced whole after it.
    std::optional<StagedFolder> staged;
    if (!flags->check) staged.emplace(flags->out);
    scene::MeshLibrary meshes;
    const scene::Scene scene = scene::loadScene(requested.scene.request("the configuration"), meshes);
    const sim::TrialConfig config = sim::resolveTrialConfig(scene, requested);
    sim::checkTrial(scene, config);
    if (flags->check) {
      fmt::print("{}", sim::trialConfigYaml(config));
      return 0;
    }
    spdlog::info("trial: {} on {}, seed {}, budget {} s", config.trial.planner, config.scene.name, config.trial.seed,
                 config.trial.budget);
    BudgetProgress progress;
    fruits::FruitMap final_map;
    const sim::TrialResult result =
        sim::runTrial(scene, config, [&](double done, double total) { progress.update(done, total); }, &final_map);
    progress.finish();
    sim::writeTrialOutputs(staged->path(), result, config, &final_map, &scene);
    staged->commit();
    const sim::TrialRow& last = result.rows.back();
    fmt::print("{} motions, {:.1f} s plan time, {:.1f} s wall ({}): detected ROIs {} / {}, covered ROI volume {:.3f}, "
               "surface coverage {:.3f}\n",
               result.rows.size() - 1, last.plan_duration_s, result.wall_time_s, result.end_reason,
               last.metrics.detected_rois, last.metrics.gt_fruits, last.metrics.covered_roi_volume,
               last.metrics.mean_surface_coverage);
    spdlog::info("wrote {}/metrics.csv, summary.json, config.yaml, trajectory.csv, timing.csv, map.ot, map.ply, overview.png{}{}",
                 flags->out, config.trial.viewer ? ", viewer.html" : "", config.trial.views ? ", views/" : "");
    return 0;
  };
}

}  // namespace fruitcover::cli
