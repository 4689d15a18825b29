#include "common.hpp"

#include <spdlog/spdlog.h>

#include "fruitcover/core/error.hpp"
#include "fruitcover/core/text.hpp"
#include "fruitcover/planning/planner_registry.hpp"
#include "fruitcover/robot/robot_model.hpp"
#include "fruitcover/sim/config_aliases.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <unistd.h>
#include <sstream>

namespace fruitcover::cli {

CLI::Validator finiteRange(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || !std::isfinite(v)) {
          return fmt::format("expected a finite number in [{}, {}], got '{}'", lo, hi, text);
        }
        if (v < lo || v > hi) return fmt::format("expected a number in [{}, {}], got {}", lo, hi, text);
        return std::string();
      },
      fmt::format("NUMBER in [{}, {}]", lo, hi));
}

CLI::Validator declaredValues(const ConfigNode& node) {
  if (!node.choices.empty()) {
    const std::vector<std::string> choices = node.choices;
    return CLI::Validator(
        [choices](std::string& text) -> std::string {
          if (std::find(choices.begin(), choices.end(), text) != choices.end()) return std::string();
          return fmt::format("expected one of {}, got '{}'", fmt::join(choices, ", "), text);
        },
        fmt::format("{{{}}}", fmt::join(choices, ",")));
  }
  const Range range = node.range.value_or(Range{});
  if (node.type.ends_with("integer")) {
    // Compared as integers: a double bound such as 2^62 does not tell 2^62 + 1 from itself.
    const auto bound = [](double x) {
      return x <= -9.2e18 ? std::numeric_limits<long long>::min() : x >= 9.2e18 ? std::numeric_limits<long long>::max()
                                                                             : static_cast<long long>(x);
    };
    const long long lo = bound(range.lo);
    const long long hi = bound(range.hi);
    return CLI::Validator(
        [lo, hi](std::string& text) -> std::string {
          long long v = 0;
          const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
          if (text.empty() || ec != std::errc() || end != text.data() + text.size() || v < lo || v > hi) {
            return fmt::format("expected a whole number in [{}, {}], got '{}'", lo, hi, text);
          }
          return std::string();
        },
        fmt::format("INT in [{}, {}]", lo, hi));
  }
  return finiteRange(range.lo, range.hi);
}

std::vector<std::string> baseChoices() {
  std::vector<std::string> choices = robot::BaseConfig::names();
  choices.emplace_back("scene");
  return choices;
}

CLI::Validator seedRange() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        unsigned long long v = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (text.empty() || ec != std::errc() || end != text.data() + text.size() || v > kMaxSeed) {
          return fmt::format("expected a seed, a whole number in [0, {}], got '{}'", kMaxSeed, text);
        }
        return std::string();
      },
      fmt::format("SEED in [0, {}]", kMaxSeed));
}

void SceneOptions::add(CLI::App& command) {
  world_option_ = command.add_option("--world", world, "Gazebo SDF world (.world, .sdf) or fruitcover YAML scene (.yaml)");
  scenario_option_ = command.add_option(
      "--scenario", scenario, fmt::format("built-in scene of generated plants: {}", fmt::join(scene::scenarioNames(), ", ")));
  model_path_option_ = command.add_option(
      "--model-path", model_paths,
      "folder holding Gazebo models for model:// URIs (repeatable; GAZEBO_MODEL_PATH is searched after)");
  seed_option_ = command.add_option("--scene-seed", scene_seed, "seed of the generated plants of a built-in scenario")
                     ->capture_default_str()
                     ->check(seedRange());
}

sim::SceneArguments SceneOptions::arguments() const {
  sim::SceneArguments given;
  given.names = {"--world FILE", "--scenario NAME", "--model-path"};
  if (world_option_->count() > 0) given.world = world;
  if (scenario_option_->count() > 0) given.scenario = scenario;
  if (model_path_option_->count() > 0) given.model_paths = model_paths;
  if (seed_option_->count() > 0) given.scene_seed = scene_seed;
  return given;
}

void SceneOptions::applyTo(sim::SceneConfig& scene) const { sim::applySceneArguments(arguments(), scene); }

scene::SceneRequest SceneOptions::request() const {
  sim::SceneArguments given = arguments();
  given.scene_seed = scene_seed;  // the option's default when not given
  return sim::sceneRequestFor(given);
}

ProgressDisplay::ProgressDisplay() : tty_(isatty(fileno(stderr)) != 0), start_(std::chrono::steady_clock::now()) {}

double ProgressDisplay::elapsedSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void ProgressDisplay::update(double fraction, const std::string& detail, bool force_line) {
  if (!spdlog::should_log(spdlog::level::info)) {
    return;  // --quiet: errors only, and progress is news, not an error
  }
  fraction = std::clamp(fraction, 0.0, 1.0);
  if (tty_) {
    const int width = 30;
    const int filled = static_cast<int>(fraction * width);
    std::fprintf(stderr, "\r[%s%s] %s\033[K", std::string(static_cast<std::size_t>(filled), '#').c_str(),
                 std::string(static_cast<std::size_t>(width - filled), '.').c_str(), detail.c_str());
    std::fflush(stderr);
    return;
  }
  const int tenths = static_cast<int>(fraction * 10);
  if (force_line || tenths > reported_tenths_) {
    reported_tenths_ = std::max(reported_tenths_, tenths);
    std::fprintf(stderr, "progress: %s\n", detail.c_str());
  }
}

void ProgressDisplay::finish() {
  if (tty_ && spdlog::should_log(spdlog::level::info)) {
    std::fprintf(stderr, "\n");
  }
}

experiment::KnownNames experimentKnownNames() {
  experiment::KnownNames known{scene::scenarioNames(), planning::plannerNames(), {}, ConfigWriter::tree(sim::TrialConfig{})};
  for (const sim::ConfigAlias& alias : sim::trialConfigAliases()) {
    if (!alias.switch_value) known.run_aliases.push_back(alias.flag);
  }
  return known;
}

}  // namespace fruitcover::cli
