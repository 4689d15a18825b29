#pragma once
/// @file
/// Command-line flags that stand for configuration keys: `fruitcover run --budget 60` is
/// `--set trial.budget=60`. Each flag's help (description, default, allowed values) and its check
/// come from the key's declaration (TrialConfig::serialize), so a flag cannot drift from the
/// configuration it sets; experiment files take the same names in a planner entry's options.

#include "fruitcover/core/config.hpp"
#include "fruitcover/sim/trial.hpp"

#include <optional>
#include <string>
#include <vector>

namespace fruitcover::sim {

/// One flag and the configuration key it sets.
struct ConfigAlias {
  std::string flag;                         ///< without dashes: "budget", "m2s-step"
  std::string key;                          ///< the dotted key: "trial.budget"
  std::optional<std::string> switch_value;  ///< a switch (no value): the value it sets ("true")
};

/// Every alias of `fruitcover run`, in the order they are applied (after the configuration files,
/// before --set).
const std::vector<ConfigAlias>& trialConfigAliases();

/// The declaration of an alias's key in the default configuration (its doc, default, range or
/// choices).
const ConfigNode& aliasDeclaration(const ConfigAlias& alias);

/// "<description> (KEY; default D; allowed A)": an alias's help, from its declaration.
std::string aliasHelp(const ConfigAlias& alias);

/// Sets the key of the alias called `flag` (without dashes) to `value` as a file's value would be
/// set, with the key's checks; `source` names the value in errors ("--budget 60", "budget=60").
void applyAlias(const std::string& flag, const std::string& value, const std::string& source, TrialConfig& config);

/// The alias's value as YAML text for its key: strings and choices quoted, so that any text is
/// taken as it is; numbers and bools as given, so the key's reader checks them.
std::string aliasAssignment(const ConfigAlias& alias, const std::string& value);

}  // namespace fruitcover::sim
