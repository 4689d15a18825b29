// The step-by-step environment in C++: what Python's fruitcover.Environment costs on top of it is
// measured by bench/python_environment_bench.py, which runs this binary in the same run.
// One iteration = a reset and 8 steps of the global planner on paper-1 (render, insert, evaluate,
// sample, score, plan, execute), the same sequence every time (same seed).

#include "fruitcover/sim/environment.hpp"

#include <benchmark/benchmark.h>

namespace {

constexpr int kSteps = 8;

void BM_EnvironmentGlobalSteps(benchmark::State& state) {
  fruitcover::sim::TrialConfig config;
  config.scene.scenario = "paper-1";
  config.trial.planner = "global";
  config.trial.seed = 1;
  config.trial.budget = 1e6;
  fruitcover::sim::CoverageEnvironment env(config);
  int moved = 0;
  for (auto _ : state) {
    env.reset();
    for (int i = 0; i < kSteps; ++i) moved += env.stepPlanner().moved ? 1 : 0;
  }
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(state.iterations() * kSteps), benchmark::Counter::kIsRate);
  state.counters["moved"] = static_cast<double>(moved) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_EnvironmentGlobalSteps)->Unit(benchmark::kMillisecond)->Iterations(3)->Repetitions(3)->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
