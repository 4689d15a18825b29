#include "fruitcover/sim/config_aliases.hpp"

#include "fruitcover/core/error.hpp"
#include "fruitcover/core/yaml_fields.hpp"
#include "fruitcover/sim/trial.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>

namespace fruitcover::sim {

const std::vector<ConfigAlias>& trialConfigAliases() {
  static const std::vector<ConfigAlias> aliases{
      {"name", "scene.name", {}},
      {"planner", "trial.planner", {}},
      {"planner-name", "trial.planner_name", {}},
      {"seed", "trial.seed", {}},
      {"budget", "trial.budget", {}},
      {"budget-per-metre", "trial.budget_per_metre", {}},
      {"views", "trial.views", "true"},
      {"no-viewer", "trial.viewer", "false"},
      {"base", "robot.base", {}},
      {"arm", "robot.arm", {}},
      {"ig", "global_planner.gain", {}},
      {"m2s-threshold", "move_to_see.threshold", {}},
      {"m2s-step", "move_to_see.step_length", {}},
      {"m2s-moves", "move_to_see.max_moves", {}},
      {"m2s-matching", "move_to_see.matching", {}},
      {"m2s-step-mode", "move_to_see.step_mode", {}},
      {"m2s-normalisation", "move_to_see.normalisation", {}},
  };
  return aliases;
}

const ConfigNode& aliasDeclaration(const ConfigAlias& alias) {
  static const ConfigNode tree = ConfigWriter::tree(TrialConfig{});
  const ConfigNode* node = tree.findPath(alias.key);
  if (node == nullptr) throw std::logic_error("alias --" + alias.flag + " names no configuration key: " + alias.key);
  return *node;
}

std::string aliasHelp(const ConfigAlias& alias) {
  const ConfigNode& node = aliasDeclaration(alias);
  if (alias.switch_value) return fmt::format("{} (sets {} to {}; default {})", node.doc, alias.key, *alias.switch_value, node.text());
  return declarationHelp(node, alias.key);
}

void applyAlias(const std::string& flag, const std::string& value, const std::string& source, TrialConfig& config) {
  const auto& aliases = trialConfigAliases();
  const auto it = std::find_if(aliases.begin(), aliases.end(), [&](const ConfigAlias& a) { return a.flag == flag; });
  if (it == aliases.end()) throw std::logic_error("no configuration alias '" + flag + "'");
  readTrialConfigText(assignmentAsYaml(aliasAssignment(*it, it->switch_value.value_or(value)), source), source, config);
}

std::string aliasAssignment(const ConfigAlias& alias, const std::string& value) {
  const ConfigNode& node = aliasDeclaration(alias);
  const bool text = node.type.ends_with("string") || node.type.ends_with("choice");
  if (!text) return alias.key + "=" + value;
  std::string quoted = "\"";
  for (const char c : value) {
    if (static_cast<unsigned char>(c) < 0x20U) {
      quoted += fmt::format("\\x{:02x}", static_cast<unsigned>(c));  // a YAML escape: the text stays one line
      continue;
    }
    if (c == '"' || c == '\\') quoted += '\\';
    quoted += c;
  }
  return alias.key + "=" + quoted + "\"";
}

}  // namespace fruitcover::sim
