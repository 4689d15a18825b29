// The trial configuration: every documented key reaches the configuration a trial runs, the YAML
// round trip is exact, and resolving fills in only what was left unset.

#include "fruitcover/core/error.hpp"
#include "fruitcover/core/yaml_fields.hpp"
#include "fruitcover/scene/scenarios.hpp"
#include "fruitcover/sim/trial.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace fruitcover::sim {
namespace {

// Another valid value for a leaf, as YAML text: numbers moved inside their range (integers by 2,
// or from 0 to 1, which keeps kernel sizes odd), bools flipped, the next choice, a different string or box.
std::string alternative(const std::string& path, const ConfigNode& leaf) {
  if (leaf.kind == ConfigNode::Kind::Box) return "[-1, -1, 0, 1, 1, 1.5]";
  if (leaf.kind == ConfigNode::Kind::Vector3) return "[0.5, 0.25, 1]";
  if (leaf.kind == ConfigNode::Kind::StringList) return "[\"/tmp\"]";
  if (!leaf.choices.empty()) {
    const std::string current = leaf.text();
    for (std::size_t i = 0; i < leaf.choices.size(); ++i) {
      if (leaf.choices[i] == current) return leaf.choices[(i + 1) % leaf.choices.size()];
    }
    return leaf.choices.front();
  }
  if (const auto* b = std::get_if<bool>(&leaf.scalar)) return *b ? "false" : "true";
  if (std::holds_alternative<std::string>(leaf.scalar)) return path == "scene.world" ? "\"/tmp/x.world\"" : "\"other\"";
  const Range range = leaf.range.value_or(Range{});
  if (std::holds_alternative<std::monostate>(leaf.scalar)) return formatNumber(std::clamp(2.0, range.lo, range.hi));  // an unset number
  if (const auto* d = std::get_if<double>(&leaf.scalar)) {
    double value = *d != 0.0 ? *d * 1.1 : range.lo + 0.25 * (range.hi - range.lo);
    if (value > range.hi || value < range.lo) value = *d * 0.95;
    return leaf.single_precision ? fmt::format("{}", static_cast<float>(value)) : formatNumber(value);
  }
  const double integer = std::holds_alternative<long long>(leaf.scalar)
                             ? static_cast<double>(std::get<long long>(leaf.scalar))
                             : static_cast<double>(std::get<unsigned long long>(leaf.scalar));
  const double step = integer == 0 ? 1 : 2;  // 0 → 1 and odd → odd: kernel sizes stay valid
  return fmt::format("{:.0f}", integer + step <= range.hi ? integer + step : integer - step);
}

// "a.b.c: value" as nested YAML, as `run --set a.b.c=value` gives it.
std::string yamlAt(const std::string& path, const std::string& value) { return assignmentAsYaml(path + "=" + value, "test"); }

TEST(TrialConfig, EveryDocumentedKeyReachesTheConfigurationATrialRuns) {
  const scene::Scene scene = scene::builtInScenario("paper-1");
  const ConfigNode defaults = ConfigWriter::tree(TrialConfig{});
  const std::vector<std::string> paths = leafPaths(defaults);
  EXPECT_GT(paths.size(), 60u);
  for (const std::string& path : paths) {
    const ConfigNode* leaf = defaults.findPath(path);
    ASSERT_NE(leaf, nullptr) << path;
    const std::string value = alternative(path, *leaf);
    TrialConfig config;
    ASSERT_NO_THROW(readTrialConfigText(yamlAt(path, value), path, config)) << path << " = " << value;
    const ConfigNode resolved = ConfigWriter::tree(resolveTrialConfig(scene, config));
    const ConfigNode* reached = resolved.findPath(path);
    ASSERT_NE(reached, nullptr) << path;
    if (const auto* d = std::get_if<double>(&reached->scalar)) {
      EXPECT_NEAR(*d, std::stod(value), 1e-6 * std::abs(std::stod(value))) << path;
    } else {
      EXPECT_EQ(reached->text(), value) << path;
    }
    EXPECT_NE(reached->text(), leaf->text()) << path << ": the alternative must differ from the default";
  }
}

TEST(TrialConfig, YamlRoundTripIsExactAndResolvingFillsOnlyWhatIsUnset) {
  const scene::Scene scene = scene::builtInScenario("paper-1");
  TrialConfig config;
  config.planner.global.alpha = 0.1 + 0.2;  // a double whose shortest text is long
  config.planner.map.roi.hit = 0.3f;
  const TrialConfig resolved = resolveTrialConfig(scene, config);
  ASSERT_TRUE(resolved.planner.global.sampling_region.has_value());
  EXPECT_TRUE(resolved.planner.global.sampling_region->min.isApprox(samplingRegionFor(scene).min));
  EXPECT_EQ(resolved.robot.base, "static");
  EXPECT_EQ(resolved.scene.name, "paper-1");
  EXPECT_EQ(resolved.trial.planner_name, "combined");
  TrialConfig read;
  readTrialConfigText(trialConfigYaml(resolved), "config.yaml", read);
  EXPECT_EQ(trialConfigYaml(read), trialConfigYaml(resolved));
  EXPECT_EQ(read.planner.global.alpha, 0.1 + 0.2);
  EXPECT_EQ(read.planner.map.roi.hit, 0.3f);
  EXPECT_EQ(read.planner.global.sampling_region->max, resolved.planner.global.sampling_region->max);
  // A region the user set is kept as it is.
  config.planner.global.sampling_region = Aabb{Vec3(0, 0, 0), Vec3(1, 1, 1)};
  EXPECT_EQ(resolveTrialConfig(scene, config).planner.global.sampling_region->max, Vec3(1, 1, 1));
}

TEST(TrialConfig, LaterSourcesOverrideOnlyTheKeysTheyName) {
  TrialConfig config;
  readTrialConfigText("trial: {seed: 7}\nmap: {resolution: 0.02}\n", "first", config);
  readTrialConfigText("trial: {budget: 30}\n", "second", config);
  EXPECT_EQ(config.trial.seed, 7u);
  EXPECT_EQ(config.trial.budget, 30.0);
  EXPECT_EQ(config.planner.map.resolution, 0.02);
  try {
    readTrialConfigText("trial: {seed: -1}\n", "third", config);
    FAIL() << "a negative seed was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("third: trial.seed: expected a whole number"), std::string::npos) << e.what();
  }
  EXPECT_EQ(config.trial.seed, 7u) << "a failed read leaves the configuration as it was";
}

// Issue 35, item 12: a file that sets only scene.world is a whole scene (the default scenario
// under it goes), and a later layer's scenario replaces that world.
TEST(TrialConfig, AWorldAloneReplacesTheDefaultScenarioAndAScenarioTheWorld) {
  TrialConfig config;
  readTrialConfigText("scene:\n  world: /tmp/x.world\n", "a.yaml", config);
  EXPECT_EQ(config.scene.world, "/tmp/x.world");
  EXPECT_EQ(config.scene.scenario, "");
  EXPECT_NO_THROW((void)config.scene.request("a.yaml"));
  readTrialConfigText("trial:\n  budget: 30\n", "b.yaml", config);  // a layer without a scene keeps it
  EXPECT_EQ(config.scene.world, "/tmp/x.world");
  readTrialConfigText("scene:\n  scenario: paper-2\n", "c.yaml", config);
  EXPECT_EQ(config.scene.world, "");
  EXPECT_EQ(config.scene.scenario, "paper-2");
  // Both in one layer are taken as given (and refused together by request()).
  readTrialConfigText("scene:\n  world: /tmp/x.world\n  scenario: paper-1\n", "d.yaml", config);
  EXPECT_THROW((void)config.scene.request("d.yaml"), InputError);
}

}  // namespace
}  // namespace fruitcover::sim
