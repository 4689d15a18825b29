#include "common.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/planning/planner_registry.hpp"
#include "fruitcover/sim/trial.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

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

// A flag's value, kept with whether the user gave it: flags override the configuration files
// only when given.
template <class T>
struct Flag {
  T value{};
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
  Flag<std::string> planner, base, arm, ig, name, planner_name, m2s_matching, m2s_step_mode, m2s_normalisation;
  Flag<std::uint64_t> seed;
  Flag<double> budget, budget_per_metre, m2s_threshold, m2s_step;
  Flag<int> m2s_moves;
  bool views = false;
  bool no_viewer = false;
  bool check = false;
  std::string out = "out/run";
};

// Applies "section.key=value" as a one-key YAML document, so it is checked like a file's value.
void applySet(const std::string& text, sim::TrialConfig& config) {
  sim::readTrialConfigText(assignmentAsYaml(text, "--set"), fmt::format("--set {}", text), config);
}

// Defaults, then --config files in order, then the per-set files, then the flags given, then --set.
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
  if (f.name.given()) config.scene.name = f.name.value;
  if (f.planner.given()) config.trial.planner = f.planner.value;
  if (f.planner_name.given()) config.trial.planner_name = f.planner_name.value;
  if (f.seed.given()) config.trial.seed = f.seed.value;
  if (f.budget.given()) config.trial.budget_s = f.budget.value;
  if (f.budget_per_metre.given()) config.trial.budget_per_metre = f.budget_per_metre.value;
  if (f.views) config.trial.views = true;
  if (f.no_viewer) config.trial.viewer = false;
  if (f.base.given()) config.robot.base = f.base.value;
  if (f.arm.given()) config.robot.arm = f.arm.value;
  planning::MoveToSeeParams& m2s = config.planner.move_to_see;
  if (f.ig.given()) config.planner.global.gain.model = planning::parseGainModel(f.ig.value, "--ig");
  if (f.m2s_threshold.given()) m2s.threshold = f.m2s_threshold.value;
  if (f.m2s_step.given()) m2s.step_length = f.m2s_step.value;
  if (f.m2s_moves.given()) m2s.max_moves = f.m2s_moves.value;
  if (f.m2s_matching.given()) m2s.matching = planning::parseTargetMatching(f.m2s_matching.value, "--m2s-matching");
  if (f.m2s_step_mode.given()) m2s.step_mode = planning::parseStepMode(f.m2s_step_mode.value, "--m2s-step-mode");
  if (f.m2s_normalisation.given()) {
    m2s.normalisation = planning::parseDeltaNormalisation(f.m2s_normalisation.value, "--m2s-normalisation");
  }
  for (const std::string& set : f.sets) applySet(set, config);
  config.validate("the command line");
  return config;
}

template <class T>
void addFlag(CLI::App& command, const std::string& name, Flag<T>& flag, const std::string& help) {
  flag.option = command.add_option(name, flag.value, help);
}

void addOptions(CLI::App& command, RunFlags& f) {
  const sim::TrialConfig defaults;
  f.scene.add(command);
  command.add_option("--config", f.config_files,
                     "trial configuration YAML (sections scene, trial, robot, camera, simulator, motion, map, detector, "
                     "global_planner, move_to_see, random; docs/configuration.md); repeatable, later files win")
      ->check(CLI::ExistingFile);
  command.add_option("--planner-config", f.planner_config, "YAML with global planner parameters (docs/global_planner.md)")
      ->check(CLI::ExistingFile);
  command.add_option("--map-config", f.map_config, "YAML with map parameters (docs/configuration.md, section map)")
      ->check(CLI::ExistingFile);
  command.add_option("--set", f.sets, "override one value, SECTION.KEY=VALUE (e.g. global_planner.alpha=0.3); repeatable");
  addFlag(command, "--planner", f.planner, "planner (default " + defaults.trial.planner + "):\n" + planning::plannerHelp());
  f.planner.option->check(CLI::IsMember(planning::plannerNames()));
  addFlag(command, "--base", f.base, "static | gantry | rail (default: what the scene asks for, else static)");
  f.base.option->check(CLI::IsMember(baseChoices()));
  addFlag(command, "--arm", f.arm, "ur5 | ur5e (default ur5)");
  f.arm.option->check(CLI::IsMember({"ur5", "ur5e"}));
  addFlag(command, "--ig", f.ig, "information gain: bundle (field-of-view rays, default) | single-ray (to the target)");
  f.ig.option->check(CLI::IsMember({"bundle", "single-ray"}));
  addFlag(command, "--seed", f.seed, "seed of every random choice (default 1)");
  f.seed.option->check(seedRange());
  addFlag(command, "--budget", f.budget, "plan duration (s) after which the trial ends (default 120)");
  f.budget.option->check(finiteRange(0.1, 1e6));
  addFlag(command, "--budget-per-metre", f.budget_per_metre,
          "plan duration (s) per metre of row instead: the budget is this times the plants' length along x");
  f.budget_per_metre.option->check(finiteRange(0.01, 1e5));
  f.budget_per_metre.option->excludes(f.budget.option);
  addFlag(command, "--m2s-threshold", f.m2s_threshold, "3D Move to See: step while delta exceeds this (default 0.5)");
  f.m2s_threshold.option->check(finiteRange(0.0, 1e6));
  addFlag(command, "--m2s-step", f.m2s_step, "3D Move to See: camera step length (m, default 0.05)");
  f.m2s_step.option->check(finiteRange(0.001, 1.0));
  addFlag(command, "--m2s-moves", f.m2s_moves, "3D Move to See: steps per global viewpoint (default 3)");
  f.m2s_moves.option->check(CLI::Range(0, 1000));
  addFlag(command, "--m2s-matching", f.m2s_matching,
          "3D Move to See: finding the target in the outer images: parallax (default) | nearest-centre (the paper's)");
  f.m2s_matching.option->check(CLI::IsMember({"parallax", "nearest-centre"}));
  addFlag(command, "--m2s-step-mode", f.m2s_step_mode,
          "3D Move to See: gradient (along ∇f, the paper's, default) | orbit (around the target)");
  f.m2s_step_mode.option->check(CLI::IsMember({"orbit", "gradient"}));
  addFlag(command, "--m2s-normalisation", f.m2s_normalisation, "3D Move to See: Δf as relative (default) | image-fraction");
  f.m2s_normalisation.option->check(CLI::IsMember({"relative", "image-fraction"}));
  addFlag(command, "--name", f.name, "scene name in summary.json and reports (default: the scenario or the world file's stem)");
  addFlag(command, "--planner-name", f.planner_name, "planner name in summary.json and reports (default: --planner)");
  command.add_flag("--views", f.views, "also write the colour image at every viewpoint into views/");
  command.add_flag("--no-viewer", f.no_viewer, "do not write viewer.html (the trial as an interactive 3D page)");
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
    if (flags->check) {
      fmt::print("{}", sim::trialConfigYaml(config));
      return 0;
    }
    spdlog::info("trial: {} on {}, seed {}, budget {} s", config.trial.planner, config.scene.name, config.trial.seed,
                 config.trial.budget_s);
    BudgetProgress progress;
    map::RoiMap final_map;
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
