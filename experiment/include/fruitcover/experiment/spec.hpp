#pragma once
/// @file
/// What an experiment runs: scenarios × planners × seeds, each trial a separate `fruitcover run`
/// process in its own folder. Read from the command line or a YAML file with the same fields
/// (docs/experiments.md); every field is checked and errors name the file and the field.

#include "fruitcover/core/yaml_fields.hpp"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace fruitcover::experiment {

/// One scene of an experiment, under the name the report groups it by.
struct ScenarioSpec {
  std::string name;                 ///< folder and report name: world14, paper-1, ...
  std::string generated;            ///< built-in generated scenario (paper-1..3), or empty
  std::filesystem::path world;      ///< world or scene file (absolute), or empty
  std::string base;                 ///< "" (the scene's), "static" or "gantry"
};

/// One planner of an experiment: a planner kind plus `fruitcover run` options (for ablations such
/// as the 3D Move to See threshold × step length study).
struct PlannerSpec {
  std::string name;                 ///< folder and report name
  std::string planner;              ///< combined | global | random | m2s
  std::vector<std::pair<std::string, std::string>> options;  ///< e.g. {"m2s-step", "0.03"}
};

/// A whole experiment. Runtime choices (jobs, shard, output folder) are not part of it.
struct ExperimentSpec {
  std::vector<ScenarioSpec> scenarios;
  std::vector<PlannerSpec> planners;
  int trials = 20;
  std::uint64_t first_seed = 1;     ///< trial i (0-based) runs seed first_seed + i
  double budget = 120.0;
  /// When set, every trial's budget is this plan duration per metre of row (its scene's plants'
  /// length along x) instead of budget: rows of different lengths in one experiment.
  std::optional<double> budget_per_metre;
  std::string arm = "ur5";
  std::vector<std::filesystem::path> model_paths;  ///< absolute

  /// Canonical YAML text (written to the experiment folder; a rerun must match it to resume).
  std::string toYaml() const;
};

/// The names of the registries this layer does not link (it runs trials as processes and never
/// needs the simulator): the built-in scenarios of `scene` and the planners of `planning`, each in
/// its registry's order. The program fills it from the registries themselves.
struct KnownNames {
  std::vector<std::string> scenarios;  ///< built-in scenario names
  std::vector<std::string> planners;   ///< registered planner names, in report order
  /// The `fruitcover run` flags that alias a configuration key and take a value (sim's
  /// trialConfigAliases): a planner entry's options take the same names.
  std::vector<std::string> run_aliases;
  std::vector<std::string> arms;       ///< the arms by name (robot::UrParams::names)
};

/// Where a scenario name is looked up: the built-in scenarios, then DIR/NAME.world, .sdf, .yaml.
struct ScenarioLookup {
  std::vector<std::string> built_in;
  std::vector<std::filesystem::path> world_dirs;
};

/// Parses one scenario entry of the command line: "paper-1" (built in), "NAME" (a world file in
/// the lookup folders), "PATH.world" (named after the file) or "NAME=PATH", each optionally
/// followed by ":static" or ":gantry". Throws InputError naming `what`.
ScenarioSpec parseScenarioEntry(const std::string& entry, const ScenarioLookup& lookup, const std::string& what);

/// Parses one planner entry of the command line: a registered planner name.
PlannerSpec parsePlannerEntry(const std::string& entry, const std::vector<std::string>& planners, const std::string& what);

/// What a YAML experiment file holds: the experiment and, optionally, the runtime choices.
struct ExperimentFile {
  ExperimentSpec spec;
  int jobs = 0;                     ///< 0: not given
  std::string out;                  ///< "" : not given (relative paths resolve against the file)
};

/// Reads an experiment YAML file (fields: scenarios, planners, trials, seed, budget, arm,
/// model_paths, world_dirs, jobs, out); relative paths are taken from the file's folder.
ExperimentFile loadExperimentFile(const std::filesystem::path& path, const KnownNames& known);

/// Checks the spec as a whole (at least one scenario and planner, unique names, trials ≥ 1);
/// throws InputError naming `source`.
void validate(const ExperimentSpec& spec, const std::string& source);

/// One trial of an experiment.
struct TrialSpec {
  std::size_t scenario = 0;         ///< index into spec.scenarios
  std::size_t planner = 0;          ///< index into spec.planners
  std::uint64_t seed = 1;
  std::size_t index = 0;            ///< position in the full trial list (shards select by it)
};

/// Every trial, scenario-major, then planner, then seed: the same order for the same spec.
std::vector<TrialSpec> trialList(const ExperimentSpec& spec);

/// The trial's folder relative to the experiment folder: trials/SCENARIO/PLANNER/seed-NNNN.
std::filesystem::path trialFolder(const ExperimentSpec& spec, const TrialSpec& trial);

/// A deterministic slice of the trial list: shard K of N holds trials with index % N == K − 1
/// (round robin, so every shard gets a similar mix of scenarios).
struct Shard {
  int index = 1;  ///< K, 1-based
  int count = 1;  ///< N
  /// Parses "K/N" with 1 ≤ K ≤ N; throws InputError naming `what`.
  static Shard parse(const std::string& text, const std::string& what);
  bool contains(const TrialSpec& trial) const {
    return trial.index % static_cast<std::size_t>(count) == static_cast<std::size_t>(index - 1);
  }
};

/// The arguments of the `fruitcover run` process of `trial` (without the program), writing into
/// `out_dir`.
std::vector<std::string> runArguments(const ExperimentSpec& spec, const TrialSpec& trial,
                                      const std::filesystem::path& out_dir);

}  // namespace fruitcover::experiment
