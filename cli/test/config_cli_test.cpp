// The configuration through the command line: files, flags and --set layered as documented, every
// trial's config.yaml runs it again, data on stdout and logs on stderr.

#include "cli_support.hpp"
#include "fruitcover/testsupport/shared_data.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <fstream>

namespace {

namespace fs = std::filesystem;
using fruitcover::testing::CliTest;
using fruitcover::testing::fileBytes;
using fruitcover::testing::quoted;
using fruitcover::testing::Result;
using fruitcover::testing::run;
using fruitcover::testing::runSplit;

void writeText(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

// The README's own examples pipe into a JSON parser: warnings (the Ogre materials of world14's
// walls) go to stderr, the JSON alone to stdout.
TEST_F(CliTest, JsonOnStdoutLogsOnStderr) {
  FRUITCOVER_REQUIRE_SHARED_DATA();
  const std::string world = "--world " + quoted(fruitcover::testing::worldFile("world14")) + " --model-path " +
                            quoted(fruitcover::testing::modelsDir());
  const Result info = runSplit("scene-info " + world + " --json", dir_ / "info.err");
  ASSERT_EQ(info.status, 0) << info.errors;
  EXPECT_TRUE(nlohmann::json::accept(info.output)) << info.output.substr(0, 200);
  EXPECT_NE(info.errors.find("[warning]"), std::string::npos) << "the material warning goes to stderr";
  const Result plan = runSplit("plan " + world + " --look-at '0.2 0.1 0.8 0.23 0.55 0.45' --json", dir_ / "plan.err");
  ASSERT_TRUE(plan.status == 0 || plan.status == 3) << plan.errors;
  const nlohmann::json parsed = nlohmann::json::parse(plan.output);
  EXPECT_TRUE(parsed.contains("ok"));
  EXPECT_EQ(parsed["base"], "static");
  // Errors go to stderr too, with nothing on stdout.
  const Result bad = runSplit("scene-info --world /no/such.world --json", dir_ / "bad.err");
  EXPECT_EQ(bad.status, 2);
  EXPECT_TRUE(bad.output.empty()) << bad.output;
  EXPECT_NE(bad.errors.find("/no/such.world"), std::string::npos) << bad.errors;
}

TEST_F(CliTest, QuietAndVerboseBeforeOrAfterTheSubcommandButNotTogether) {
  for (const char* args : {"-q scene-info --scenario paper-1", "scene-info --scenario paper-1 -q",
                           "scene-info -v --scenario paper-1", "--verbose scene-info --scenario paper-1"}) {
    const Result r = runSplit(args, dir_ / "err");
    EXPECT_EQ(r.status, 0) << args << "\n" << r.errors;
    EXPECT_NE(r.output.find("paper-1"), std::string::npos) << args;
  }
  const Result quiet = runSplit("scene-info --scenario paper-1 -q", dir_ / "err");
  EXPECT_EQ(quiet.errors.find("[info]"), std::string::npos) << quiet.errors;
  for (const char* args : {"-q -v scene-info --scenario paper-1", "scene-info --scenario paper-1 -q -v",
                           "-q scene-info --scenario paper-1 --verbose"}) {
    const Result r = run(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("excludes"), std::string::npos) << r.output;
  }
}

// The defect this issue was filed for: `gain` in a planner configuration had no effect. Now the
// key, the --ig flag and --set give the same trial, and it differs from the default.
TEST_F(CliTest, GainInAPlannerConfigChangesTheTrialAsIgDoes) {
  writeText(dir_ / "single.yaml", "gain: single-ray\n");
  const std::string common = "run --planner global --budget 6 --seed 2 ";
  ASSERT_EQ(run(common + "--out " + quoted(dir_ / "default")).status, 0);
  ASSERT_EQ(run(common + "--ig single-ray --out " + quoted(dir_ / "flag")).status, 0);
  ASSERT_EQ(run(common + "--planner-config " + quoted(dir_ / "single.yaml") + " --out " + quoted(dir_ / "file")).status, 0);
  ASSERT_EQ(run(common + "--set global_planner.gain=single-ray --out " + quoted(dir_ / "set")).status, 0);
  const std::string flag = fileBytes(dir_ / "flag" / "metrics.csv");
  EXPECT_EQ(fileBytes(dir_ / "file" / "metrics.csv"), flag);
  EXPECT_EQ(fileBytes(dir_ / "set" / "metrics.csv"), flag);
  EXPECT_NE(fileBytes(dir_ / "default" / "metrics.csv"), flag);
  EXPECT_NE(fileBytes(dir_ / "file" / "config.yaml").find("gain: single-ray"), std::string::npos);
  // A flag given on the command line wins over the file; one not given leaves the file's value.
  ASSERT_EQ(run(common + "--planner-config " + quoted(dir_ / "single.yaml") + " --ig bundle --out " +
                quoted(dir_ / "override")).status,
            0);
  EXPECT_EQ(fileBytes(dir_ / "override" / "metrics.csv"), fileBytes(dir_ / "default" / "metrics.csv"));
}

// sampling_region from a configuration is used (the trial no longer overwrites it).
TEST_F(CliTest, SamplingRegionInAConfigurationIsUsed) {
  const Result check = run("run --check --set 'global_planner.sampling_region=[-0.5, 0.3, 0.1, 0.9, 0.9, 0.8]'");
  ASSERT_EQ(check.status, 0) << check.output;
  EXPECT_NE(check.output.find("sampling_region: [-0.5, 0.3, 0.1, 0.9, 0.9, 0.8]"), std::string::npos) << check.output;
  const Result scene_default = run("run --check");
  ASSERT_EQ(scene_default.status, 0) << scene_default.output;
  EXPECT_EQ(scene_default.output.find("sampling_region: ~"), std::string::npos) << "resolved from the plants";
}

// Every trial keeps its whole configuration; running it again from that file alone (from another
// folder) gives the same metrics.csv byte for byte.
TEST_F(CliTest, RunConfigOfATrialsOwnConfigReproducesIt) {
  writeText(dir_ / "trial.yaml",
            "trial: {planner: combined, seed: 4, budget: 8}\nmap: {roi_threshold: 0.5}\n"
            "move_to_see: {step_length: 0.04, detector: {saturation_min: 110}}\ndetector: {value_min: 35}\n");
  const Result first = run("run --config " + quoted(dir_ / "trial.yaml") + " --out " + quoted(dir_ / "a"));
  ASSERT_EQ(first.status, 0) << first.output;
  const std::string config = fileBytes(dir_ / "a" / "config.yaml");
  for (const char* line : {"roi_threshold: 0.5", "step_length: 0.04", "saturation_min: 110", "value_min: 35", "seed: 4",
                           "base: static", "scenario: \"paper-1\""}) {
    EXPECT_NE(config.find(line), std::string::npos) << line << "\n" << config;
  }
  const nlohmann::json summary = nlohmann::json::parse(fileBytes(dir_ / "a" / "summary.json"));
  EXPECT_EQ(summary["config"]["map"]["roi_threshold"], 0.5);
  EXPECT_EQ(summary["config"]["trial"]["seed"], 4);
  fs::create_directories(dir_ / "elsewhere");
  const std::string again = "cd " + quoted(dir_ / "elsewhere") + " && " + std::string(FRUITCOVER_EXE) + " run --config " +
                            quoted(dir_ / "a" / "config.yaml") + " --out " + quoted(dir_ / "b") + " 2>&1";
  ASSERT_EQ(std::system(again.c_str()), 0);
  EXPECT_EQ(fileBytes(dir_ / "b" / "metrics.csv"), fileBytes(dir_ / "a" / "metrics.csv"));
  EXPECT_EQ(fileBytes(dir_ / "b" / "config.yaml"), config);
}

TEST_F(CliTest, ConfigurationErrorsNameTheFileAndTheField) {
  const auto message = [&](const std::string& yaml) {
    writeText(dir_ / "bad.yaml", yaml);
    const Result r = run("run --check --config " + quoted(dir_ / "bad.yaml"));
    EXPECT_EQ(r.status, 2) << yaml << "\n" << r.output;
    return r.output;
  };
  const std::string file = (dir_ / "bad.yaml").string();
  EXPECT_NE(message("map: {resolutoin: 0.02}\n").find(file + ": map.resolutoin: unknown field"), std::string::npos);
  EXPECT_NE(message("global_planner: {alpha: -1}\n").find("global_planner.alpha: expected a number in [0, 1000]"),
            std::string::npos);
  EXPECT_NE(message("trial: {planner: greedy}\n").find("trial.planner: expected one of combined, combined-paper, global, random, m2s, sweep"),
            std::string::npos);
  EXPECT_NE(message("global_planner: {min_distance: 0.6}\n").find(file + ": global_planner: min_distance"),
            std::string::npos);
  EXPECT_NE(message("sceen: {}\n").find("sceen: unknown field"), std::string::npos);
  const Result set = run("run --check --set move_to_see.threshold=abc");
  EXPECT_EQ(set.status, 2);
  EXPECT_NE(set.output.find("--set move_to_see.threshold=abc: move_to_see.threshold: expected a finite number"),
            std::string::npos)
      << set.output;
  EXPECT_EQ(run("run --check --set nokey").status, 2);
}

// Every flag that aliases a configuration key shows that key's default and allowed values in
// `run --help` exactly as `fruitcover config --markdown` documents them (one declaration).
TEST_F(CliTest, RunHelpShowsTheDeclaredDefaultsAndRanges) {
  const Result help = runSplit("run --help", dir_ / "err");
  ASSERT_EQ(help.status, 0);
  const Result md = runSplit("config --markdown", dir_ / "err");
  ASSERT_EQ(md.status, 0);
  // "| `trial.budget` | `120` | number [0.1, 1000000] | ..." → key → (default, allowed)
  std::map<std::string, std::pair<std::string, std::string>> declared;
  std::istringstream rows(md.output);
  for (std::string line; std::getline(rows, line);) {
    static const std::regex row(R"(^\| `([a-z_.0-9]+)` \| `([^`]*)` \| ([^|]*) \|)");
    std::smatch m;
    if (std::regex_search(line, m, row)) declared[m[1]] = {m[2], m[3]};
  }
  // "(trial.budget; default 120; range [0.1, 1000000])" or "(robot.arm; default ur5; one of ur5, ur5e)"
  static const std::regex alias(R"(\(([a-z_.0-9]+); default ([^;)]*)(; (range|one of) ([^)]*))?\))");
  int aliases = 0;
  for (auto it = std::sregex_iterator(help.output.begin(), help.output.end(), alias); it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    ++aliases;
    const std::string key = m[1];
    ASSERT_TRUE(declared.contains(key)) << key;
    EXPECT_EQ(m[2].str(), declared[key].first) << key;
    if (m[4] == "range") {
      EXPECT_TRUE(declared[key].second.ends_with("[" + m[5].str().substr(1))) << key << ": " << declared[key].second;
    } else if (m[4] == "one of") {
      std::string choices = declared[key].second;
      choices.erase(std::remove(choices.begin(), choices.end(), '`'), choices.end());
      EXPECT_EQ(m[5].str(), choices) << key;
    }
  }
  EXPECT_GE(aliases, 15) << help.output;
  // Switches say the value they set.
  EXPECT_NE(help.output.find("(sets trial.viewer to false; default true)"), std::string::npos);
}

// docs/configuration.md is generated from the declarations; it must be the current output.
TEST_F(CliTest, ConfigurationDocumentationIsUpToDate) {
  const Result md = runSplit("config --markdown", dir_ / "err");
  ASSERT_EQ(md.status, 0);
  EXPECT_EQ(md.output, fileBytes(fs::path(FRUITCOVER_SOURCE_DIR) / "docs" / "configuration.md"))
      << "regenerate it: build/cli/fruitcover config --markdown > docs/configuration.md";
  const Result defaults = runSplit("config", dir_ / "err");
  ASSERT_EQ(defaults.status, 0);
  writeText(dir_ / "defaults.yaml", defaults.output);
  const Result check = runSplit("run --check --config " + quoted(dir_ / "defaults.yaml"), dir_ / "err");
  EXPECT_EQ(check.status, 0) << check.errors;
}

// A doc's part between "<!-- generated: fruitcover ARGS -->" and the end marker must be the
// current output of `fruitcover ARGS`.
void expectGeneratedPartIsUpToDate(const std::string& doc_name, const std::string& args,
                                   const Result& output) {
  ASSERT_EQ(output.status, 0);
  const std::string doc = fileBytes(fs::path(FRUITCOVER_SOURCE_DIR) / "docs" / doc_name);
  const std::string begin = "<!-- generated: fruitcover " + args + " -->\n";
  const std::string end = "<!-- end of generated part -->";
  const std::size_t from = doc.find(begin);
  ASSERT_NE(from, std::string::npos) << "docs/" << doc_name << " lacks the marker " << begin;
  const std::size_t to = doc.find(end, from);
  ASSERT_NE(to, std::string::npos) << "docs/" << doc_name << " lacks the marker " << end;
  EXPECT_EQ(doc.substr(from + begin.size(), to - from - begin.size()), output.output)
      << "regenerate the table in docs/" << doc_name << ": build/cli/fruitcover " << args;
}

// docs/metrics.md's column table is generated from metrics.csv's declaration (outputs::
// metricsCsvColumns).
TEST_F(CliTest, MetricsColumnDocumentationIsUpToDate) {
  expectGeneratedPartIsUpToDate("metrics.md", "config --metrics-columns", runSplit("config --metrics-columns", dir_ / "err"));
}

// docs/experiments.md's field table is generated from the experiment's declaration
// (experiment::ExperimentSpec::serialize).
TEST_F(CliTest, ExperimentFieldDocumentationIsUpToDate) {
  const Result table = runSplit("config --experiment-fields", dir_ / "err");
  expectGeneratedPartIsUpToDate("experiments.md", "config --experiment-fields", table);
  EXPECT_NE(table.output.find("| `planners[].options` |"), std::string::npos);
}

}  // namespace
