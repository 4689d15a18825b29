// Configuration files: a whole trial configuration (run --config), and the same bytes as a map
// parameter file (--map-config) and a global planner parameter file (--planner-config).
#include "fuzz_support.hpp"
#include "fruitcover/core/config.hpp"
#include "fruitcover/sim/trial.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fruitcover::fuzz::run(data, size, [](std::string_view bytes) {
    const std::string text(bytes);
    try {
      fruitcover::sim::TrialConfig config;
      fruitcover::sim::readTrialConfigText(text, "trial.yaml", config);
      (void)fruitcover::sim::trialConfigYaml(config);
    } catch (const fruitcover::InputError&) {
    }
    try {
      (void)fruitcover::fruits::FruitMapParams::fromYaml(fruitcover::YamlField::fromString(text, "map.yaml"));
    } catch (const fruitcover::InputError&) {
    }
    (void)fruitcover::planning::GlobalPlannerParams::fromYaml(fruitcover::YamlField::fromString(text, "planner.yaml"));
  });
}
