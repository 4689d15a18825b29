// Experiment specification files (experiment::loadExperimentFile).
#include "fuzz_support.hpp"
#include "fruitcover/experiment/spec.hpp"
#include "fruitcover/session/run_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // As the program fills it from the registries and sim::trialConfigAliases.
  static const fruitcover::experiment::KnownNames kKnown{
      {"paper-1", "paper-2", "paper-3"},
      {"combined", "global", "random", "m2s"},
      {"name", "planner", "planner-name", "seed", "budget", "budget-per-metre", "base", "arm", "ig", "m2s-threshold",
       "m2s-step", "m2s-moves", "m2s-matching", "m2s-step-mode", "m2s-normalisation"},
      fruitcover::ConfigWriter::tree(fruitcover::session::RunConfig{})};
  return fruitcover::fuzz::run(data, size, [](std::string_view bytes) {
    const auto file = fruitcover::experiment::loadExperimentFile(fruitcover::fuzz::writeScratch("study.yaml", bytes), kKnown);
    (void)file.spec.toYaml();
    (void)fruitcover::experiment::trialList(file.spec).size();
  });
}
