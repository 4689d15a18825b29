#include "common.hpp"

#include "fruitcover/core/config.hpp"
#include "fruitcover/core/output_columns.hpp"
#include "fruitcover/experiment/spec.hpp"
#include "fruitcover/outputs/metrics_table.hpp"
#include "fruitcover/planning/planner_registry.hpp"
#include "fruitcover/sim/trial.hpp"

#include <fmt/format.h>

namespace fruitcover::cli {

namespace {

std::string configurationMarkdown() {
  const ConfigNode tree = ConfigWriter::tree(sim::TrialConfig{});
  std::string md =
      "# Configuration\n\n"
      "Every parameter of a trial, as `fruitcover run --config FILE` reads it and as every trial folder keeps it in\n"
      "`config.yaml` (and under `config` in `summary.json`). This page is generated from the declarations in the\n"
      "code (`fruitcover config --markdown`); a test checks that it is up to date.\n\n"
      "- A file may hold any subset of the sections and keys; the rest keep their defaults. Unknown keys, values\n"
      "  out of range and values of the wrong type are errors that name the file and the field.\n"
      "- Later sources win: the defaults, then each `--config` file in order, then `--planner-config` (the\n"
      "  `global_planner` section's keys at the top level of its own file) and `--map-config` (the `map` section's),\n"
      "  then the options given on the command line (`--seed`, `--planner`, ...), then each `--set SECTION.KEY=VALUE`.\n"
      "- A layer (file, flag or `--set`) that names `scene.world` without `scene.scenario` replaces the scenario\n"
      "  under it, the default `paper-1` included, and one that names only `scene.scenario` replaces the world.\n"
      "- Relative paths in a file's `scene` section are taken from that file's folder; `config.yaml` records them\n"
      "  absolute, so `fruitcover run --config TRIAL/config.yaml --out AGAIN` runs the same trial again, byte for byte.\n"
      "- `fruitcover run --check ...` prints the configuration a trial would run (scene-dependent values resolved)\n"
      "  and stops; `fruitcover config` prints the defaults as a commented YAML file to start from.\n\n"
      "## Planners\n\n| name | reads | description |\n|---|---|---|\n";
  for (const planning::PlannerInfo& info : planning::plannerRegistry()) {
    md += fmt::format("| `{}` | {} | {} |\n", info.name, fmt::join(info.parameter_sets, ", "), info.description);
  }
  for (const ConfigNode& node : tree.children) {
    md += fmt::format("\n## `{}`: {}\n\n| key | default | allowed | description |\n|---|---|---|---|\n", node.name, node.doc);
    md += toMarkdownRows(node, node.name);
  }
  return md;
}

}  // namespace

CommandRunner addConfigCommand(CLI::App& app) {
  CLI::App* command = app.add_subcommand(
      "config", "Print the default trial configuration as commented YAML (a file for run --config to start from)");
  auto markdown = std::make_shared<bool>(false);
  auto bare = std::make_shared<bool>(false);
  auto columns = std::make_shared<bool>(false);
  command->add_flag("--markdown", *markdown, "print the documentation of every parameter instead (docs/configuration.md)");
  command->add_flag("--metrics-columns", *columns,
                    "print metrics.csv's columns (name, unit, type, description) as a Markdown table instead (docs/metrics.md)");
  auto experiment_fields = std::make_shared<bool>(false);
  command->add_flag("--experiment-fields", *experiment_fields,
                    "print the experiment file's fields as a Markdown table instead (docs/experiments.md)");
  command->add_flag("--no-comments", *bare, "YAML without the descriptions");
  return [=]() {
    if (*experiment_fields) {
      fmt::print("{}", experiment::experimentFileMarkdown(experimentKnownNames()));
    } else if (*columns) {
      fmt::print("{}", columnMarkdownTable(outputs::metricsCsvColumns()));
    } else if (*markdown) {
      fmt::print("{}", configurationMarkdown());
    } else {
      fmt::print("{}", sim::trialConfigYaml(sim::TrialConfig{}, !*bare));
    }
    return 0;
  };
}

}  // namespace fruitcover::cli
