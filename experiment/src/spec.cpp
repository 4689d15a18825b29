#include "fruitcover/experiment/spec.hpp"

#include "fruitcover/core/error.hpp"
#include "fruitcover/core/constants.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <set>

namespace fruitcover::experiment {
namespace {

namespace fs = std::filesystem;

bool contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// The `fruitcover run` options an experiment's planner entry may set: the configuration files,
// --set, and every configuration alias except those the experiment sets itself for each trial
// (runArguments: scene, planner, seed, budget, arm).
std::vector<std::string> plannerOptions(const KnownNames& known) {
  static const std::vector<std::string> experiment_flags{"name", "planner", "planner-name", "seed",
                                                         "budget", "budget-per-metre", "base", "arm"};
  std::vector<std::string> options{"planner-config", "map-config", "config", "set"};
  for (const std::string& alias : known.run_aliases) {
    if (!contains(experiment_flags, alias)) options.push_back(alias);
  }
  return options;
}

// Names become folder names: keep them to a safe alphabet.
void checkName(const std::string& name, const std::string& what) {
  if (name.empty() || name.size() > 100) {
    throw InputError(fmt::format("{}: a name of 1 to 100 characters is expected, got '{}'", what, name));
  }
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_' ||
                    c == '.';
    if (!ok || name == "." || name == "..") {
      throw InputError(fmt::format("{}: '{}': names may hold letters, digits, '-', '_' and '.' only", what, name));
    }
  }
}

void checkBase(const std::string& base, const std::string& what) {
  const std::vector<std::string> names = baseNames();
  if (!base.empty() && std::find(names.begin(), names.end(), base) == names.end()) {
    throw InputError(fmt::format("{}: base: expected one of {}, got '{}'", what, fmt::join(names, ", "), base));
  }
}

fs::path existingFile(const fs::path& path, const std::string& what) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw InputError(fmt::format("{}: {}: no such file", what, path.string()));
  }
  return fs::absolute(path).lexically_normal();
}

fs::path existingFolder(const fs::path& path, const std::string& what) {
  std::error_code ec;
  if (!fs::is_directory(path, ec)) {
    throw InputError(fmt::format("{}: {}: not a folder", what, path.string()));
  }
  return fs::absolute(path).lexically_normal();
}

bool looksLikePath(const std::string& text) {
  return text.find('/') != std::string::npos || text.ends_with(".world") || text.ends_with(".sdf") ||
         text.ends_with(".yaml") || text.ends_with(".yml");
}

// The scalar form of a scenario entry, split: "[NAME=]LOCATION" or "NAME", then ":BASE".
ScenarioSpec scenarioShorthand(const std::string& entry, const std::string& what) {
  std::string text = entry;
  ScenarioSpec spec;
  if (const auto colon = text.rfind(':'); colon != std::string::npos) {
    spec.base = text.substr(colon + 1);
    text = text.substr(0, colon);
    const std::vector<std::string> names = baseNames();
    if (std::find(names.begin(), names.end(), spec.base) == names.end()) {
      throw InputError(
          fmt::format("{}: the suffix after ':' must be one of {}, got '{}'", what, fmt::join(names, ", "), spec.base));
    }
  }
  if (const auto equals = text.find('='); equals != std::string::npos) {
    spec.name = text.substr(0, equals);
    spec.world = text.substr(equals + 1);
    if (spec.world.empty()) throw InputError(fmt::format("{}: expected NAME=PATH, got no path after '='", what));
  } else if (looksLikePath(text)) {
    spec.world = text;
  } else {
    spec.name = text;
  }
  return spec;
}

// Looks an entry's name up (or checks its file) and makes its path absolute from `base_dir`.
ScenarioSpec resolveScenario(ScenarioSpec spec, const ScenarioLookup& lookup, const fs::path& base_dir,
                             const std::string& what) {
  checkBase(spec.base, what);
  if (!spec.world.empty()) {
    spec.world = existingFile(spec.world.is_relative() ? base_dir / spec.world : spec.world, what);
    if (spec.name.empty()) spec.name = spec.world.stem().string();
  } else if (spec.name.empty()) {
    throw InputError(fmt::format("{}: expected a name (a built-in scenario or one in world_dirs), a world or both", what));
  } else if (!contains(lookup.built_in, spec.name)) {
    for (const fs::path& dir : lookup.world_dirs) {
      for (const char* extension : {".world", ".sdf", ".yaml"}) {
        std::error_code ec;
        const fs::path candidate = dir / (spec.name + extension);
        if (fs::is_regular_file(candidate, ec)) {
          spec.world = fs::absolute(candidate).lexically_normal();
          break;
        }
      }
      if (!spec.world.empty()) break;
    }
    if (spec.world.empty()) {
      throw InputError(fmt::format("{}: '{}' is neither a built-in scenario ({}) nor a world file in the --world-dir "
                                   "folders ({} given)",
                                   what, spec.name, fmt::join(lookup.built_in, ", "), lookup.world_dirs.size()));
    }
  }
  checkName(spec.name, what);
  return spec;
}

// Checks a planner entry's planner, name and options; configuration files become absolute paths
// from `base_dir`.
void resolvePlanner(PlannerSpec& spec, const KnownNames& known, const fs::path& base_dir, const std::string& what) {
  if (!contains(known.planners, spec.planner)) {
    throw InputError(
        fmt::format("{}.planner: '{}': expected one of {}", what, spec.planner, fmt::join(known.planners, ", ")));
  }
  if (spec.name.empty()) spec.name = spec.planner;
  checkName(spec.name, what + ".name");
  const std::vector<std::string> allowed = plannerOptions(known);
  std::set<std::string> seen;
  for (auto& [key, value] : spec.options) {
    const std::string field = fmt::format("{}.options.{}", what, key);
    if (!contains(allowed, key)) {
      throw InputError(fmt::format("{}: not an option of a planner entry; expected one of {}", field, fmt::join(allowed, ", ")));
    }
    // `set` may hold several SECTION.KEY=VALUE overrides; every other option one value.
    if (!seen.insert(key).second && key != "set") {
      throw InputError(fmt::format("{}: expected a single value (only set takes a list)", field));
    }
    if (key.ends_with("config")) value = existingFile(fs::path(value).is_relative() ? base_dir / value : fs::path(value), field).string();
  }
}

}  // namespace

const ConfigNode& KnownNames::declaration(std::string_view path) const {
  const ConfigNode* node = run_config.findPath(path);
  if (node == nullptr) throw std::logic_error(fmt::format("experiment::KnownNames: run_config declares no {}", path));
  return *node;
}

Range KnownNames::range(std::string_view path) const { return declaration(path).range.value_or(Range{}); }

Choices KnownNames::choices(std::string_view path) const { return Choices{declaration(path).choices}; }

ExperimentSpec::ExperimentSpec(KnownNames names) : known(std::move(names)) {
  first_seed = std::get<unsigned long long>(known.declaration("trial.seed").scalar);
  arm = std::get<std::string>(known.declaration("robot.arm").scalar);
}

ScenarioSpec ScenarioSpec::fromShorthand(const YamlField& field) {
  return scenarioShorthand(field.asString(), fmt::format("{}: {}", field.source(), field.field()));
}

PlannerSpec PlannerSpec::fromShorthand(const YamlField& field) { return PlannerSpec{"", field.asString(), {}}; }

ScenarioSpec parseScenarioEntry(const std::string& entry, const ScenarioLookup& lookup, const std::string& what) {
  const std::string context = fmt::format("{} '{}'", what, entry);
  return resolveScenario(scenarioShorthand(entry, context), lookup, fs::current_path(), context);
}

PlannerSpec parsePlannerEntry(const std::string& entry, const std::vector<std::string>& planners, const std::string& what) {
  if (!contains(planners, entry)) {
    throw InputError(fmt::format("{}: '{}': expected one of {}", what, entry, fmt::join(planners, ", ")));
  }
  return PlannerSpec{entry, entry, {}};
}

ExperimentFile loadExperimentFile(const fs::path& path, const KnownNames& known) {
  ExperimentFile file(known);
  ConfigReader::read(YamlField::loadFile(path), file);
  const std::string source = path.string();
  const fs::path base_dir = fs::absolute(path).parent_path();
  const auto relative = [&](const fs::path& p) { return p.is_relative() ? base_dir / p : p; };
  ScenarioLookup lookup;
  lookup.built_in = known.scenarios;
  for (std::size_t i = 0; i < file.world_dirs.size(); ++i) {
    file.world_dirs[i] = existingFolder(relative(file.world_dirs[i]), fmt::format("{}: world_dirs[{}]", source, i));
  }
  lookup.world_dirs = file.world_dirs;
  ExperimentSpec& spec = file.spec;
  for (std::size_t i = 0; i < spec.model_paths.size(); ++i) {
    spec.model_paths[i] = existingFolder(relative(spec.model_paths[i]), fmt::format("{}: model_paths[{}]", source, i));
  }
  for (std::size_t i = 0; i < spec.scenarios.size(); ++i) {
    spec.scenarios[i] = resolveScenario(spec.scenarios[i], lookup, base_dir, fmt::format("{}: scenarios[{}]", source, i));
  }
  for (std::size_t i = 0; i < spec.planners.size(); ++i) {
    resolvePlanner(spec.planners[i], known, base_dir, fmt::format("{}: planners[{}]", source, i));
  }
  if (!file.out.empty()) file.out = relative(file.out).lexically_normal();
  validate(spec, source);
  return file;
}

std::string experimentFileMarkdown(const KnownNames& known) {
  return "| Field | Default | Allowed | Description |\n|---|---|---|---|\n" +
         toMarkdownRows(ConfigWriter::tree(ExperimentFile(known)), "");
}

void validate(ExperimentSpec& spec, const std::string& source) {
  if (spec.budget && spec.budget_per_metre) {
    throw InputError(fmt::format("{}: budget_per_metre: give either budget or budget_per_metre, not both", source));
  }
  if (!spec.budget && !spec.budget_per_metre) {
    spec.budget = std::get<double>(spec.known.declaration("trial.budget").scalar);
  }
  ConfigChecker::check(spec, source);
  if (spec.scenarios.empty()) {
    throw InputError(fmt::format("{}: scenarios: at least one scenario is expected", source));
  }
  if (spec.planners.empty()) {
    throw InputError(fmt::format("{}: planners: at least one planner is expected", source));
  }
  const std::uint64_t last_seed = static_cast<std::uint64_t>(spec.known.range("trial.seed").hi);
  if (spec.first_seed > last_seed - static_cast<std::uint64_t>(spec.trials - 1)) {
    throw InputError(fmt::format("{}: seed: the last trial's seed {} + {} - 1 exceeds the largest seed {}", source,
                                 spec.first_seed, spec.trials, last_seed));
  }
  std::set<std::string> names;
  for (const ScenarioSpec& s : spec.scenarios) {
    if (!names.insert(s.name).second) {
      throw InputError(fmt::format("{}: scenarios: '{}' is given twice", source, s.name));
    }
  }
  names.clear();
  for (const PlannerSpec& p : spec.planners) {
    if (!names.insert(p.name).second) {
      throw InputError(fmt::format("{}: planners: '{}' is given twice (give variants their own names)", source, p.name));
    }
  }
}

std::string ExperimentSpec::budgetText() const {
  if (budget_per_metre) return fmt::format("{} s/m", *budget_per_metre);
  return budget ? fmt::format("{} s", *budget) : std::string("the trial's default budget");
}

std::string ExperimentSpec::toYaml() const {
  return "# fruitcover experiment (written by `fruitcover experiment`; a rerun resumes when its values match)\n" +
         fruitcover::toYaml(ConfigWriter::tree(*this), false);
}

std::vector<TrialSpec> trialList(const ExperimentSpec& spec) {
  std::vector<TrialSpec> trials;
  for (std::size_t s = 0; s < spec.scenarios.size(); ++s) {
    for (std::size_t p = 0; p < spec.planners.size(); ++p) {
      for (int i = 0; i < spec.trials; ++i) {
        trials.push_back(TrialSpec{s, p, spec.first_seed + static_cast<std::uint64_t>(i), trials.size()});
      }
    }
  }
  return trials;
}

fs::path trialFolder(const ExperimentSpec& spec, const TrialSpec& trial) {
  return fs::path("trials") / spec.scenarios.at(trial.scenario).name / spec.planners.at(trial.planner).name /
         fmt::format("seed-{:04d}", trial.seed);
}

Shard Shard::parse(const std::string& text, const std::string& what) {
  const auto slash = text.find('/');
  Shard shard;
  const auto number = [&](std::string_view part, int& value) {
    const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), value);
    return ec == std::errc() && end == part.data() + part.size();
  };
  if (slash == std::string::npos || !number(std::string_view(text).substr(0, slash), shard.index) ||
      !number(std::string_view(text).substr(slash + 1), shard.count) || shard.count < 1 || shard.index < 1 ||
      shard.index > shard.count) {
    throw InputError(fmt::format("{} '{}': expected K/N with 1 <= K <= N, e.g. 3/10", what, text));
  }
  return shard;
}

std::vector<std::string> runArguments(const ExperimentSpec& spec, const TrialSpec& trial, const fs::path& out_dir) {
  const ScenarioSpec& scenario = spec.scenarios.at(trial.scenario);
  const PlannerSpec& planner = spec.planners.at(trial.planner);
  std::vector<std::string> args{"-q", "run"};
  if (scenario.builtIn()) {
    args.insert(args.end(), {"--scenario", scenario.name});
  } else {
    args.insert(args.end(), {"--world", scenario.world.string()});
  }
  for (const fs::path& p : spec.model_paths) {
    args.insert(args.end(), {"--model-path", p.string()});
  }
  if (!scenario.base.empty()) {
    args.insert(args.end(), {"--base", scenario.base});
  }
  args.insert(args.end(), {"--name", scenario.name, "--planner", planner.planner, "--planner-name", planner.name, "--seed",
                           std::to_string(trial.seed), "--arm", spec.arm});
  if (spec.budget_per_metre) {
    args.insert(args.end(), {"--budget-per-metre", fmt::format("{}", *spec.budget_per_metre)});
  } else {
    args.insert(args.end(), {"--budget", fmt::format("{}", spec.budget.value_or(
                                             std::get<double>(spec.known.declaration("trial.budget").scalar)))});
  }
  for (const auto& [key, value] : planner.options) {
    args.insert(args.end(), {"--" + key, value});
  }
  args.insert(args.end(), {"--out", out_dir.string()});
  return args;
}

}  // namespace fruitcover::experiment
