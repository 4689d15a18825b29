#pragma once
/// @file
/// What an experiment runs: scenarios × planners × seeds, each trial a separate `fruitcover run`
/// process in its own folder. Read from the command line or a YAML file with the same fields
/// (docs/experiments.md); every field is checked and errors name the file and the field.

#include "fruitcover/core/config.hpp"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace fruitcover::experiment {

/// The names of the registries this layer does not link (it runs trials as processes and never
/// needs the simulator): the built-in scenarios of `scene` and the planners of `planning`, each in
/// its registry's order, and the declaration of a trial's configuration. The program fills it
/// from the registries and declarations themselves.
struct KnownNames {
  std::vector<std::string> scenarios;  ///< built-in scenario names
  std::vector<std::string> planners;   ///< registered planner names, in report order
  /// The `fruitcover run` flags that alias a configuration key and take a value (sim's
  /// trialConfigAliases): a planner entry's options take the same names.
  std::vector<std::string> run_aliases;
  /// The trial configuration's declaration (ConfigWriter::tree of sim::TrialConfig): an
  /// experiment's seed, budget, budget_per_metre and arm take their defaults, ranges, choices and
  /// descriptions from trial.seed, trial.budget, trial.budget_per_metre and robot.arm.
  ConfigNode run_config;

  /// The declaration at `path` ("trial.budget"); std::logic_error when the program left it out.
  const ConfigNode& declaration(std::string_view path) const;
  /// Its range (numbers) and choices (strings) as the limits a visit takes.
  Range range(std::string_view path) const;
  Choices choices(std::string_view path) const;
};

/// One scene of an experiment, under the name the report groups it by.
struct ScenarioSpec {
  std::string name;                 ///< folder and report name: world14, paper-1, ...
  std::filesystem::path world;      ///< world or scene file (absolute once resolved), or empty: built in
  std::string base;                 ///< "" (the scene's), or a base: static, gantry, rail

  /// A built-in generated scenario (paper-1..3), named `name`.
  bool builtIn() const { return world.empty(); }

  /// The scalar form of an entry, split but not looked up: "paper-1" or "NAME" (a name),
  /// "PATH.world" (a path), "NAME=PATH", each optionally followed by ":static", ":gantry" or ":rail".
  static ScenarioSpec fromShorthand(const YamlField& field);

  template <class Archive>
  void serialize(Archive& a) {
    a.visit("name", name,
            "folder and report name; alone, a built-in scenario or NAME.world (.sdf, .yaml) in world_dirs");
    a.visit("world", world, "world or scene file, relative to the experiment file's folder (\"\" = by name)");
    a.visit("base", base, "robot base: \"\" (the scene's), static, gantry or rail");
  }
};

/// One planner of an experiment: a planner kind plus `fruitcover run` options (for ablations such
/// as the 3D Move to See threshold × step length study).
struct PlannerSpec {
  std::string name;                 ///< folder and report name ("" in a file: the planner's)
  std::string planner;              ///< a registered planner: combined | global | random | m2s
  KeyValueList options;             ///< `fruitcover run` flags, e.g. {"m2s-step", "0.03"}

  /// The scalar form of an entry: a registered planner's name.
  static PlannerSpec fromShorthand(const YamlField& field);

  template <class Archive>
  void serialize(Archive& a) {
    a.visit("name", name, "folder and report name (\"\" = the planner's)");
    a.visit("planner", planner, "a registered planner (fruitcover run --help lists them)");
    a.visit("options", options,
            "fruitcover run options of this variant: the flags that alias a configuration key (m2s-step, ig, ...), "
            "planner-config, map-config, config (files relative to the experiment file) and set (a list of "
            "SECTION.KEY=VALUE)");
  }
};

/// A whole experiment, declared once: the experiment file's fields, the command line's flags,
/// the experiment.yaml a run writes and compares on resume, and the table in docs/experiments.md
/// all come from `serialize`. Runtime choices (jobs, shard, output folder) are not part of it.
struct ExperimentSpec {
  std::vector<ScenarioSpec> scenarios;
  std::vector<PlannerSpec> planners;
  int trials = 20;
  std::uint64_t first_seed = 0;     ///< trial i (0-based) runs seed first_seed + i
  /// Plan duration per trial (s); unset in a file: trial.budget's default, or budget_per_metre.
  std::optional<double> budget;
  /// When set, every trial's budget is this plan duration per metre of row (its scene's plants'
  /// length along x) instead of budget: rows of different lengths in one experiment.
  std::optional<double> budget_per_metre;
  std::string arm;
  std::vector<std::filesystem::path> model_paths;  ///< absolute once resolved
  KnownNames known;                 ///< the limits of seed, budget and arm (not a field)

  ExperimentSpec() = default;
  /// An experiment with the declared defaults: trial.seed's and robot.arm's.
  explicit ExperimentSpec(KnownNames names);

  template <class Archive>
  void serialize(Archive& a) {
    a.visit("scenarios", scenarios,
            "the scenes: a built-in scenario (paper-1), NAME (NAME.world in world_dirs), PATH.world or NAME=PATH, "
            "each optionally with :static, :gantry or :rail; or an entry with the fields below");
    a.visit("planners", planners, "the planners: a registered name, or a variant with the fields below");
    a.visit("trials", trials, "trials (seeds) per scenario and planner", Range{1, 100000});
    a.visit("seed", first_seed, "seed of the first trial (trial i runs seed + i)", known.range("trial.seed"));
    a.visit("budget", budget, "plan duration per trial (s); unset: trial.budget's default, unless budget_per_metre",
            known.range("trial.budget"));
    a.visit("budget_per_metre", budget_per_metre,
            "instead of budget: plan duration (s) per metre of row (the plants' extent along x)",
            known.range("trial.budget_per_metre"));
    a.visit("arm", arm, "UR model", known.choices("robot.arm"));
    a.visit("model_paths", model_paths, "folders of Gazebo models (relative to the experiment file's folder)");
  }

  /// The budget as a log line says it: "120 s" or "10 s/m".
  std::string budgetText() const;
  /// The YAML a run writes as experiment.yaml (a rerun resumes when its values match).
  std::string toYaml() const;
};

/// Where a scenario name is looked up: the built-in scenarios, then DIR/NAME.world, .sdf, .yaml.
struct ScenarioLookup {
  std::vector<std::string> built_in;
  std::vector<std::filesystem::path> world_dirs;
};

/// Parses one scenario entry of the command line (ScenarioSpec::fromShorthand's forms), looks its
/// name up and makes its path absolute. Throws InputError naming `what`.
ScenarioSpec parseScenarioEntry(const std::string& entry, const ScenarioLookup& lookup, const std::string& what);

/// Parses one planner entry of the command line: a registered planner name.
PlannerSpec parsePlannerEntry(const std::string& entry, const std::vector<std::string>& planners, const std::string& what);

/// What a YAML experiment file holds: the experiment and, optionally, the runtime choices.
struct ExperimentFile {
  ExperimentSpec spec;
  std::vector<std::filesystem::path> world_dirs;  ///< where bare scenario names are looked up
  std::optional<int> jobs;          ///< trials at once (the command line's --jobs wins)
  std::filesystem::path out;        ///< "" : not given (relative paths resolve against the file)

  ExperimentFile() = default;
  explicit ExperimentFile(KnownNames names) : spec(std::move(names)) {}

  template <class Archive>
  void serialize(Archive& a) {
    spec.serialize(a);
    a.visit("world_dirs", world_dirs, "folders where bare scenario names are looked up (relative to the file)");
    a.visit("jobs", jobs, "trials running at once (--jobs wins)", Range{1, 1024});
    a.visit("out", out, "experiment folder, relative to the file (--out wins)");
  }
};

/// Reads an experiment YAML file (the fields of ExperimentFile::serialize; docs/experiments.md);
/// names are looked up and relative paths taken from the file's folder.
ExperimentFile loadExperimentFile(const std::filesystem::path& path, const KnownNames& known);

/// The markdown table of the experiment file's fields (docs/experiments.md's generated part).
std::string experimentFileMarkdown(const KnownNames& known);

/// Completes and checks the spec as a whole, however it was set (file, flags, code): budget
/// given at most one way (neither: trial.budget's default), every field within its declaration,
/// at least one scenario and planner, unique names, seeds within range; throws InputError naming
/// `source`.
void validate(ExperimentSpec& spec, const std::string& source);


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
