#include "fruitcover/experiment/spec.hpp"
#include "fruitcover/experiment/runner.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/session/run_config.hpp"
#include "fruitcover/testsupport/scratch_dir.hpp"
#include "fruitcover/testsupport/shared_data.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

namespace fruitcover::experiment {
namespace {

namespace fs = std::filesystem;

// The names the program passes in from the scene and planner registries.
// The run aliases as the program fills them (sim::trialConfigAliases, the value-taking ones).
// The declaration is the session's run configuration (sim::TrialConfig adds sections an
// experiment does not read).
const KnownNames kKnown{{"paper-1", "paper-2", "paper-3"},
                        {"combined", "global", "random", "m2s"},
                        {"name", "planner", "planner-name", "seed", "budget", "budget-per-metre", "base", "arm", "ig",
                         "m2s-threshold", "m2s-step", "m2s-moves", "m2s-matching", "m2s-step-mode", "m2s-normalisation"},
                        ConfigWriter::tree(session::RunConfig{})};

ExperimentSpec twoByTwo(int trials) {
  ExperimentSpec spec(kKnown);
  ScenarioLookup none;
  none.built_in = kKnown.scenarios;
  spec.scenarios = {parseScenarioEntry("paper-1", none, "test"), parseScenarioEntry("paper-2", none, "test")};
  spec.planners = {parsePlannerEntry("combined", kKnown.planners, "test"), parsePlannerEntry("global", kKnown.planners, "test")};
  spec.trials = trials;
  return spec;
}

TEST(ExperimentSpec, TrialListIsScenarioMajorWithConsecutiveSeeds) {
  ExperimentSpec spec = twoByTwo(3);
  spec.first_seed = 7;
  const std::vector<TrialSpec> trials = trialList(spec);
  ASSERT_EQ(trials.size(), 12u);
  EXPECT_EQ(trials[0].scenario, 0u);
  EXPECT_EQ(trials[0].planner, 0u);
  EXPECT_EQ(trials[0].seed, 7u);
  EXPECT_EQ(trials[2].seed, 9u);
  EXPECT_EQ(trials[3].planner, 1u);
  EXPECT_EQ(trials[6].scenario, 1u);
  for (std::size_t i = 0; i < trials.size(); ++i) EXPECT_EQ(trials[i].index, i);
  EXPECT_EQ(trialFolder(spec, trials[4]), fs::path("trials/paper-1/global/seed-0008"));
}

TEST(ExperimentSpec, ShardsPartitionTheTrialList) {
  const std::vector<TrialSpec> trials = trialList(twoByTwo(5));  // 20 trials
  for (const int count : {1, 3, 7, 20, 25}) {
    std::vector<int> owners(trials.size(), 0);
    for (int k = 1; k <= count; ++k) {
      const Shard shard{k, count};
      for (const TrialSpec& t : trials) owners[t.index] += shard.contains(t) ? 1 : 0;
    }
    EXPECT_TRUE(std::all_of(owners.begin(), owners.end(), [](int n) { return n == 1; })) << count << " shards";
  }
  // Round robin: shard 1 of 4 gets every scenario and planner.
  std::set<std::pair<std::size_t, std::size_t>> cells;
  for (const TrialSpec& t : trials) {
    if (Shard{1, 4}.contains(t)) cells.insert({t.scenario, t.planner});
  }
  EXPECT_EQ(cells.size(), 4u);
}

TEST(ExperimentSpec, ShardParsing) {
  const Shard s = Shard::parse("3/10", "--shard");
  EXPECT_EQ(s.index, 3);
  EXPECT_EQ(s.count, 10);
  for (const char* bad : {"0/3", "4/3", "3", "a/b", "1/0", "1/3x", ""}) {
    EXPECT_THROW(Shard::parse(bad, "--shard"), InputError) << bad;
  }
}

TEST(ExperimentSpec, ScenarioEntries) {
  FRUITCOVER_REQUIRE_SHARED_DATA();
  ScenarioLookup lookup;
  lookup.built_in = kKnown.scenarios;
  lookup.world_dirs = {testing::worldFile("world14").parent_path()};
  const ScenarioSpec by_name = parseScenarioEntry("world19:gantry", lookup, "--scenarios");
  EXPECT_EQ(by_name.name, "world19");
  EXPECT_EQ(by_name.base, "gantry");
  EXPECT_EQ(by_name.world.filename(), "world19.world");
  EXPECT_TRUE(by_name.world.is_absolute());
  const ScenarioSpec by_path = parseScenarioEntry(testing::worldFile("world14").string(), {}, "--scenarios");
  EXPECT_EQ(by_path.name, "world14");
  const ScenarioSpec renamed = parseScenarioEntry("mine=" + testing::worldFile("world14").string() + ":static", {}, "x");
  EXPECT_EQ(renamed.name, "mine");
  EXPECT_EQ(renamed.base, "static");
  const ScenarioSpec generated = parseScenarioEntry("paper-3", lookup, "x");
  EXPECT_EQ(generated.name, "paper-3");
  EXPECT_TRUE(generated.builtIn());
}

TEST(ExperimentSpec, BadEntriesNameTheProblem) {
  const auto message = [](const std::string& entry) {
    try {
      parseScenarioEntry(entry, {}, "--scenarios");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("world99").find("neither a built-in scenario"), std::string::npos);
  EXPECT_NE(message("paper-1:tripod").find("static, gantry, rail"), std::string::npos);
  EXPECT_NE(message("/no/such.world").find("no such file"), std::string::npos);
  EXPECT_THROW(parsePlannerEntry("greedy", kKnown.planners, "--planners"), InputError);
  ExperimentSpec twice = twoByTwo(1);
  twice.planners.push_back(parsePlannerEntry("global", kKnown.planners, "x"));
  EXPECT_THROW(validate(twice, "cmd"), InputError);
}

TEST(ExperimentSpec, RunArgumentsCarryEverySetting) {
  ExperimentSpec spec = twoByTwo(2);
  spec.planners[1].name = "global-single";
  spec.planners[1].options = {{"ig", "single-ray"}};
  spec.budget = 20;
  spec.scenarios[1].base = "gantry";
  const std::vector<TrialSpec> trials = trialList(spec);
  const std::vector<std::string> args = runArguments(spec, trials[7], "/tmp/x");
  const auto after = [&](const std::string& option) {
    const auto it = std::find(args.begin(), args.end(), option);
    return it == args.end() || it + 1 == args.end() ? std::string("missing") : *(it + 1);
  };
  EXPECT_EQ(args[1], "run");
  EXPECT_EQ(after("--scenario"), "paper-2");
  EXPECT_EQ(after("--base"), "gantry");
  EXPECT_EQ(after("--planner"), "global");
  EXPECT_EQ(after("--planner-name"), "global-single");
  EXPECT_EQ(after("--ig"), "single-ray");
  EXPECT_EQ(after("--seed"), "2");
  EXPECT_EQ(after("--budget"), "20");
  EXPECT_EQ(after("--name"), "paper-2");
  EXPECT_EQ(after("--out"), "/tmp/x");
}

TEST(ExperimentSpec, YamlFileWithVariantsAndRelativePaths) {
  const fs::path dir = testing::scratchDir("experiment-yaml");
  fs::create_directories(dir / "worlds");
  writeFileAtomic(dir / "worlds" / "tiny.yaml", "# not read here\n");
  writeFileAtomic(dir / "study.yaml",
                  "scenarios:\n  - paper-1\n  - {name: tiny, base: gantry}\n"
                  "planners:\n  - global\n  - {name: m2s-short, planner: combined, options: {m2s-step: 0.03}}\n"
                  "trials: 4\nseed: 11\nbudget: 30\nworld_dirs: [worlds]\njobs: 2\nout: results\n");
  const ExperimentFile file = loadExperimentFile(dir / "study.yaml", kKnown);
  EXPECT_EQ(file.spec.scenarios.size(), 2u);
  EXPECT_EQ(file.spec.scenarios[1].world, fs::absolute(dir / "worlds" / "tiny.yaml").lexically_normal());
  EXPECT_EQ(file.spec.scenarios[1].base, "gantry");
  EXPECT_EQ(file.spec.planners[1].name, "m2s-short");
  ASSERT_EQ(file.spec.planners[1].options.size(), 1u);
  EXPECT_EQ(file.spec.planners[1].options[0].second, "0.03");
  EXPECT_EQ(file.spec.trials, 4);
  EXPECT_EQ(file.spec.first_seed, 11u);
  EXPECT_EQ(file.jobs, 2);
  EXPECT_EQ(file.out, fs::absolute(dir / "results"));
  // The canonical text is stable: the same spec gives the same text (resume compares it).
  EXPECT_EQ(file.spec.toYaml(), loadExperimentFile(dir / "study.yaml", kKnown).spec.toYaml());
  // Nothing given: trial.budget's default, written out so that a resume compares the value.
  EXPECT_EQ(file.spec.budget, 30.0);
  writeFileAtomic(dir / "defaults.yaml", "scenarios: [paper-1]\nplanners: [global]\n");
  const ExperimentFile defaults = loadExperimentFile(dir / "defaults.yaml", kKnown);
  EXPECT_EQ(defaults.spec.budget, session::TrialSettings{}.budget);
  EXPECT_EQ(defaults.spec.first_seed, session::TrialSettings{}.seed);
  EXPECT_EQ(defaults.spec.arm, session::RobotConfig{}.arm);
  writeFileAtomic(dir / "both.yaml", "scenarios: [paper-1]\nplanners: [global]\nbudget: 5\nbudget_per_metre: 3\n");
  EXPECT_THROW(loadExperimentFile(dir / "both.yaml", kKnown), InputError);

  writeFileAtomic(dir / "typo.yaml", "scenarios: [paper-1]\nplanners: [global]\ntrails: 3\n");
  try {
    loadExperimentFile(dir / "typo.yaml", kKnown);
    ADD_FAILURE() << "a misspelt field must be an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("typo.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("trails"), std::string::npos) << e.what();
  }
  writeFileAtomic(dir / "option.yaml", "scenarios: [paper-1]\nplanners: [{planner: combined, options: {seed: 3}}]\n");
  EXPECT_THROW(loadExperimentFile(dir / "option.yaml", kKnown), InputError);
  fs::remove_all(dir);
}

// experiment.yaml is the declaration's YAML: it reads back as the same experiment, every kind of
// entry included (a repeated `set`, a rail base, a budget per metre).
TEST(ExperimentSpec, WrittenExperimentReadsBackAsTheSameValues) {
  ExperimentSpec spec = twoByTwo(3);
  spec.scenarios[1].base = "rail";
  spec.planners[1].options = {{"set", "map.roi_threshold=0.5"}, {"m2s-step", "0.03"}, {"set", "global_planner.alpha=0.3"}};
  spec.budget.reset();
  spec.budget_per_metre = 12.5;
  spec.model_paths = {"/models with space", "/b"};
  validate(spec, "test");
  const std::string yaml = spec.toYaml();
  ExperimentSpec read(kKnown);
  ConfigReader::read(YamlField::fromString(yaml, "experiment.yaml"), read);
  EXPECT_EQ(read.toYaml(), yaml);
  // A key's values keep their order (the run applies each --set in turn); keys are grouped.
  EXPECT_EQ(read.planners[1].options, (KeyValueList{{"set", "map.roi_threshold=0.5"},
                                                    {"set", "global_planner.alpha=0.3"},
                                                    {"m2s-step", "0.03"}}));
  EXPECT_EQ(read.budget_per_metre, 12.5);
  EXPECT_FALSE(read.budget.has_value());
  EXPECT_EQ(read.scenarios[1].base, "rail");
}

// A rerun resumes a folder whose experiment.yaml has the same values in another layout (an
// earlier version wrote flow-style maps and no empty fields) and refuses one with other values.
TEST(ExperimentSpec, ResumeComparesExperimentYamlByValue) {
  const fs::path dir = testing::scratchDir("experiment-resume");
  ExperimentSpec spec = twoByTwo(2);
  spec.planners[1].options = {{"ig", "single-ray"}};
  spec.budget = 20;
  writeFileAtomic(dir / "experiment.yaml",
                  "# written by an earlier version\n"
                  "scenarios:\n  - name: \"paper-1\"\n  - name: \"paper-2\"\n"
                  "planners:\n  - name: \"combined\"\n    planner: combined\n"
                  "  - {name: global, planner: global, options: {ig: \"single-ray\"}}\n"
                  "trials: 2\nseed: 1\nbudget: 20\narm: ur5\n");
  EXPECT_NO_THROW(prepareExperimentFolder(spec, dir));
  spec.budget = 30;
  EXPECT_THROW(prepareExperimentFolder(spec, dir), InputError);
  writeFileAtomic(dir / "experiment.yaml", "scenarios: [\n");
  try {
    prepareExperimentFolder(spec, dir);
    ADD_FAILURE() << "an unreadable experiment.yaml must stop the run";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("experiment.yaml"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fruitcover::experiment
