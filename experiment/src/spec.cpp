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

ScenarioSpec resolveScenario(std::string name, const std::string& location, std::string base, const ScenarioLookup& lookup,
                             const std::string& what) {
  checkBase(base, what);
  ScenarioSpec spec;
  spec.base = std::move(base);
  if (!location.empty()) {
    spec.world = existingFile(location, what);
    spec.name = name.empty() ? fs::path(location).stem().string() : name;
  } else if (contains(lookup.built_in, name)) {
    spec.generated = name;
    spec.name = name;
  } else {
    for (const fs::path& dir : lookup.world_dirs) {
      for (const char* extension : {".world", ".sdf", ".yaml"}) {
        std::error_code ec;
        const fs::path candidate = dir / (name + extension);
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
                                   what, name, fmt::join(lookup.built_in, ", "), lookup.world_dirs.size()));
    }
    spec.name = name;
  }
  checkName(spec.name, what);
  return spec;
}

std::string quoted(const std::string& text) {
  YAML::Emitter out;
  out << YAML::DoubleQuoted << text;
  return out.c_str();
}

}  // namespace

ScenarioSpec parseScenarioEntry(const std::string& entry, const ScenarioLookup& lookup, const std::string& what) {
  const std::string context = fmt::format("{} '{}'", what, entry);
  std::string text = entry;
  std::string base;
  if (const auto colon = text.rfind(':'); colon != std::string::npos) {
    base = text.substr(colon + 1);
    text = text.substr(0, colon);
    const std::vector<std::string> names = baseNames();
    if (std::find(names.begin(), names.end(), base) == names.end()) {
      throw InputError(
          fmt::format("{}: the suffix after ':' must be one of {}, got '{}'", context, fmt::join(names, ", "), base));
    }
  }
  if (const auto equals = text.find('='); equals != std::string::npos) {
    return resolveScenario(text.substr(0, equals), text.substr(equals + 1), base, lookup, context);
  }
  if (looksLikePath(text)) {
    return resolveScenario("", text, base, lookup, context);
  }
  return resolveScenario(text, "", base, lookup, context);
}

PlannerSpec parsePlannerEntry(const std::string& entry, const std::vector<std::string>& planners, const std::string& what) {
  if (!contains(planners, entry)) {
    throw InputError(fmt::format("{}: '{}': expected one of {}", what, entry, fmt::join(planners, ", ")));
  }
  return PlannerSpec{entry, entry, {}};
}

namespace {

ScenarioSpec scenarioFromYaml(const YamlField& field, const ScenarioLookup& lookup, const fs::path& base_dir) {
  const std::string what = fmt::format("{}: {}", field.source(), field.field());
  if (field.node().IsScalar()) {
    return parseScenarioEntry(field.asString(), lookup, what);
  }
  field.expectOnlyKeys({"name", "world", "base"});
  const std::string name = field.getString("name", "");
  std::string world = field.getString("world", "");
  if (!world.empty() && fs::path(world).is_relative()) {
    world = (base_dir / world).string();
  }
  if (name.empty() && world.empty()) {
    field.fail("expected 'name' (a built-in scenario or one in world_dirs), 'world' or both");
  }
  return resolveScenario(name, world, field.getString("base", ""), lookup, what);
}

PlannerSpec plannerFromYaml(const YamlField& field, const KnownNames& known) {
  const std::vector<std::string>& planners = known.planners;
  const std::string what = fmt::format("{}: {}", field.source(), field.field());
  if (field.node().IsScalar()) {
    return parsePlannerEntry(field.asString(), planners, what);
  }
  field.expectOnlyKeys({"name", "planner", "options"});
  PlannerSpec spec = parsePlannerEntry(field["planner"].asString(), planners, what + ".planner");
  spec.name = field.getString("name", spec.planner);
  checkName(spec.name, what + ".name");
  if (const auto options = field.optional("options")) {
    options->expectOnlyKeys(plannerOptions(known));
    for (const std::string& key : options->keys()) {
      const YamlField value = (*options)[key];
      // `set` may hold several SECTION.KEY=VALUE overrides; every other option one value.
      const std::vector<YamlField> values = key == "set" && value.node().IsSequence() ? value.list() : std::vector{value};
      for (const YamlField& item : values) {
        if (!item.node().IsScalar()) {
          item.fail("expected a single value");
        }
        std::string text = item.asString();
        if (key.ends_with("config")) {
          if (fs::path(text).is_relative()) text = (fs::path(field.source()).parent_path() / text).string();
          text = existingFile(text, fmt::format("{}.options.{}", what, key)).string();
        }
        spec.options.emplace_back(key, text);
      }
    }
  }
  return spec;
}

}  // namespace

ExperimentFile loadExperimentFile(const fs::path& path, const KnownNames& known) {
  const YamlField root = YamlField::loadFile(path);
  root.expectOnlyKeys({"scenarios", "planners", "trials", "seed", "budget", "budget_per_metre", "arm", "model_paths", "world_dirs", "jobs", "out"});
  const fs::path base_dir = fs::absolute(path).parent_path();
  const auto relative = [&](const std::string& text) { return fs::path(text).is_relative() ? base_dir / text : fs::path(text); };
  ExperimentFile file;
  ExperimentSpec& spec = file.spec;
  ScenarioLookup lookup;
  lookup.built_in = known.scenarios;
  if (const auto dirs = root.optional("world_dirs")) {
    for (const YamlField& dir : dirs->list()) {
      lookup.world_dirs.push_back(existingFolder(relative(dir.asString()), fmt::format("{}: {}", dir.source(), dir.field())));
    }
  }
  if (const auto dirs = root.optional("model_paths")) {
    for (const YamlField& dir : dirs->list()) {
      spec.model_paths.push_back(existingFolder(relative(dir.asString()), fmt::format("{}: {}", dir.source(), dir.field())));
    }
  }
  for (const YamlField& entry : root["scenarios"].list()) {
    spec.scenarios.push_back(scenarioFromYaml(entry, lookup, base_dir));
  }
  for (const YamlField& entry : root["planners"].list()) {
    spec.planners.push_back(plannerFromYaml(entry, known));
  }
  spec.trials = static_cast<int>(root.getInt("trials", spec.trials, 1, 100000));
  spec.first_seed = static_cast<std::uint64_t>(root.getInt("seed", 1, 0, 1LL << 62));
  spec.budget = root.get("budget", spec.budget, 0.1, 1e6);
  if (root.has("budget_per_metre")) {
    if (root.has("budget")) root["budget_per_metre"].fail("give either 'budget' or 'budget_per_metre', not both");
    spec.budget_per_metre = root.get("budget_per_metre", 10.0, 0.01, 1e5);
  }
  spec.arm = root.getString("arm", spec.arm);
  if (!contains(known.arms, spec.arm)) {
    root["arm"].fail(fmt::format("expected one of {}, got '{}'", fmt::join(known.arms, ", "), spec.arm));
  }
  file.jobs = static_cast<int>(root.getInt("jobs", 0, 1, 1024));
  if (const auto out = root.optional("out")) {
    file.out = relative(out->asString()).string();
  }
  validate(spec, path.string());
  return file;
}

void validate(const ExperimentSpec& spec, const std::string& source) {
  if (spec.scenarios.empty()) {
    throw InputError(fmt::format("{}: scenarios: at least one scenario is expected", source));
  }
  if (spec.planners.empty()) {
    throw InputError(fmt::format("{}: planners: at least one planner is expected", source));
  }
  if (spec.trials < 1) {
    throw InputError(fmt::format("{}: trials: expected at least 1, got {}", source, spec.trials));
  }
  if (spec.first_seed > (1ULL << 62) - static_cast<std::uint64_t>(spec.trials - 1)) {
    throw InputError(fmt::format("{}: seed: the last trial's seed {} + {} - 1 exceeds the largest seed 2^62", source,
                                 spec.first_seed, spec.trials));
  }
  if (!(spec.budget >= 0.1 && spec.budget <= 1e6)) {
    throw InputError(fmt::format("{}: budget: expected a number in [0.1, 1000000] s, got {}", source, spec.budget));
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

std::string ExperimentSpec::toYaml() const {
  std::string text = "# fruitcover experiment (written by `fruitcover experiment`; a rerun resumes when it matches)\n";
  text += "scenarios:\n";
  for (const ScenarioSpec& s : scenarios) {
    text += fmt::format("  - name: {}\n", quoted(s.name));
    if (!s.world.empty()) text += fmt::format("    world: {}\n", quoted(s.world.string()));
    if (!s.base.empty()) text += fmt::format("    base: {}\n", s.base);
  }
  text += "planners:\n";
  for (const PlannerSpec& p : planners) {
    text += fmt::format("  - name: {}\n    planner: {}\n", quoted(p.name), p.planner);
    if (!p.options.empty()) {
      text += "    options:\n";
      for (const auto& [key, value] : p.options) text += fmt::format("      {}: {}\n", key, quoted(value));
    }
  }
  text += fmt::format("trials: {}\nseed: {}\n", trials, first_seed);
  text += budget_per_metre ? fmt::format("budget_per_metre: {}\n", *budget_per_metre) : fmt::format("budget: {}\n", budget);
  text += fmt::format("arm: {}\n", arm);
  if (!model_paths.empty()) {
    text += "model_paths:\n";
    for (const fs::path& p : model_paths) text += fmt::format("  - {}\n", quoted(p.string()));
  }
  return text;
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
  if (!scenario.generated.empty()) {
    args.insert(args.end(), {"--scenario", scenario.generated});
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
    args.insert(args.end(), {"--budget", fmt::format("{}", spec.budget)});
  }
  for (const auto& [key, value] : planner.options) {
    args.insert(args.end(), {"--" + key, value});
  }
  args.insert(args.end(), {"--out", out_dir.string()});
  return args;
}

}  // namespace fruitcover::experiment
