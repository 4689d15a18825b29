#pragma once
/// @file
/// Options and helpers shared by the fruitcover subcommands.

#include "fruitcover/core/text.hpp"
#include "fruitcover/experiment/spec.hpp"
#include "fruitcover/scene/scenarios.hpp"
#include "fruitcover/sim/trial.hpp"

#include <CLI/CLI.hpp>

#include <chrono>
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
  /// Puts the options the user gave into a trial's scene section (paths made absolute); the rest
  /// of the section stays as it is.
  void applyTo(sim::SceneConfig& scene) const;

 private:
  // The options the user gave (CLI11 counts them), in the shared resolver's terms.
  sim::SceneArguments arguments() const;

  CLI::Option* world_option_ = nullptr;
  CLI::Option* scenario_option_ = nullptr;
  CLI::Option* model_path_option_ = nullptr;
  CLI::Option* seed_option_ = nullptr;
};


/// The largest seed anywhere (command line, YAML, experiments): 2^62, exact in a double and
/// in every JSON reader.
inline constexpr unsigned long long kMaxSeed = 1ULL << 62;

/// CLI11 check: a finite number within [lo, hi] (CLI::Range lets NaN and infinity through).
CLI::Validator finiteRange(double lo, double hi);
/// CLI11 check: a seed, a whole number in [0, kMaxSeed] (no sign, no wrap-around).
CLI::Validator seedRange();
/// The check of a value for a declared configuration key of a number or choice: one of its choices,
/// a finite number in its range, or a whole number in its range (the flags that alias
/// configuration keys use it).
CLI::Validator declaredValues(const ConfigNode& node);

/// What the experiment layer, which runs trials as processes and links no simulator, takes from
/// the registries and declarations: scenario and planner names, the run flags that alias
/// configuration keys, and the trial configuration's declaration.
experiment::KnownNames experimentKnownNames();
/// What --base takes on `run` and `experiment`: a base name, or "scene" for what the scene asks for.
std::vector<std::string> baseChoices();

/// A progress bar on stderr when it is a terminal; otherwise plain lines, each time the fraction
/// passes another tenth or when `force_line` is set, so that logs stay readable. Nothing with
/// --quiet (progress is shown when info messages are).
class ProgressDisplay {
 public:
  ProgressDisplay();
  void update(double fraction, const std::string& detail, bool force_line = false);
  void finish();
  double elapsedSeconds() const;

 private:
  bool tty_;
  std::chrono::steady_clock::time_point start_;
  int reported_tenths_ = 0;
};

/// Each subcommand registers itself and returns the function that runs it.
using CommandRunner = std::function<int()>;
CommandRunner addSceneInfoCommand(CLI::App& app);
CommandRunner addRenderCommand(CLI::App& app);
CommandRunner addExportSceneCommand(CLI::App& app);
CommandRunner addGeneratePlantCommand(CLI::App& app);
CommandRunner addMapCommand(CLI::App& app);
CommandRunner addPlanCommand(CLI::App& app);
CommandRunner addRunCommand(CLI::App& app);
CommandRunner addExperimentCommand(CLI::App& app);
CommandRunner addReportCommand(CLI::App& app);
CommandRunner addViewCommand(CLI::App& app);
CommandRunner addConfigCommand(CLI::App& app);

}  // namespace fruitcover::cli
