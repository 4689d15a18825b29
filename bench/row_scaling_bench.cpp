// Cost against row length (issue 18): one combined trial on each generated glasshouse row
// (row-12, row-48, row-120 by default) with the same plan duration per metre of row, run the way
// `fruitcover run` runs it. Reports, per row: wall time per second of plan duration, the peak
// resident memory, the map's memory, and the mean time per motion of the planner's phases
// (everything a real arm's session runs too), of the simulator's (rendering) and of the
// evaluation (metrics, viewer history). The per-step figures are what must stay bounded by what is
// near the arm, not by the row's length. Every row is its own benchmark (one iteration: a trial
// is long and deterministic); with --figure=PNG the per-step costs are drawn against row length.
//
//   build/bench/row_scaling_bench --figure=docs/figures/row-scaling.png
//   build/bench/row_scaling_bench --rows=12,48 --per-metre=5      (a shorter look)

#include "fruitcover/core/phase_times.hpp"
#include "fruitcover/experiment/plot.hpp"
#include "fruitcover/scene/scenarios.hpp"
#include "fruitcover/sim/trial.hpp"

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

using fruitcover::Phase;

// What one row's trial cost, for the figure.
struct RowCost {
  double row_metres = 0.0;
  std::map<std::string, double> per_step_ms;  // by series name
};

std::map<int, RowCost>& costs() {
  static std::map<int, RowCost> by_plants;
  return by_plants;
}

double perMotion(const fruitcover::sim::TrialResult& result, std::initializer_list<Phase> phases) {
  double sum = 0.0;
  for (const fruitcover::sim::TrialRow& row : result.rows) {
    for (const Phase phase : phases) sum += row.times[phase];
  }
  return sum / static_cast<double>(std::max<std::size_t>(1, result.rows.size()));
}

void BM_RowTrial(benchmark::State& state, int plants, double per_metre) {
  const fruitcover::scene::Scene scene = fruitcover::scene::builtInScenario(fmt::format("row-{}", plants));
  fruitcover::sim::TrialConfig config;
  config.scene.scenario = scene.name;
  config.trial.planner = "combined";
  config.trial.seed = 1;
  config.trial.budget_per_metre = per_metre;
  config = fruitcover::sim::resolveTrialConfig(scene, config);
  fruitcover::sim::TrialResult result;
  for (auto _ : state) {
    result = fruitcover::sim::runTrial(scene, config);
  }
  const fruitcover::Aabb plants_box = scene.plantBounds();
  const double metres = plants_box.max.x() - plants_box.min.x();
  const double plan_s = result.rows.back().plan_duration_s;
  const double planner = perMotion(result, {Phase::Detection, Phase::ScanBuilding, Phase::MapInsert, Phase::Obstacles,
                                            Phase::MoveToSee, Phase::Frontiers, Phase::Proximity, Phase::Sampling,
                                            Phase::Gain, Phase::MotionPlanning});
  state.counters["row_m"] = metres;
  state.counters["plan_s"] = plan_s;
  state.counters["motions"] = static_cast<double>(result.rows.size() - 1);
  state.counters["wall_per_plan_s"] = result.wall_time_s / plan_s;
  state.counters["peak_MB"] = static_cast<double>(result.peak_memory_bytes) / 1e6;
  state.counters["map_MB"] = static_cast<double>(result.map_memory_bytes) / 1e6;
  state.counters["planner_ms_step"] = planner;
  state.counters["frontiers_ms_step"] = perMotion(result, {Phase::Frontiers});
  state.counters["gain_ms_step"] = perMotion(result, {Phase::Proximity, Phase::Gain});
  state.counters["insert_ms_step"] = perMotion(result, {Phase::MapInsert});
  state.counters["motion_ms_step"] = perMotion(result, {Phase::MotionPlanning});
  state.counters["render_ms_step"] = perMotion(result, {Phase::Render, Phase::ArrayRender});
  state.counters["eval_ms_step"] = perMotion(result, {Phase::Metrics, Phase::Output});
  const fruitcover::sim::TrialRow& last = result.rows.back();
  state.counters["fruits_per_m"] = last.metrics.detected_fruits / metres;
  RowCost& cost = costs()[plants];
  cost.row_metres = metres;
  cost.per_step_ms = {{"planner (all its phases)", planner},
                      {"map insertion", state.counters["insert_ms_step"]},
                      {"frontiers", state.counters["frontiers_ms_step"]},
                      {"information gain", state.counters["gain_ms_step"]},
                      {"motion planning", state.counters["motion_ms_step"]},
                      {"rendering (simulator)", state.counters["render_ms_step"]},
                      {"metrics + outputs (evaluation)", state.counters["eval_ms_step"]}};
}

void writeFigure(const std::filesystem::path& png) {
  fruitcover::experiment::BandFigure figure;
  figure.title = "Cost per motion against row length (combined planner, same plan time per metre)";
  figure.x_label = "row length (m)";
  figure.y_label = "mean time per motion (ms)";
  std::map<std::string, fruitcover::experiment::BandSeries> series;
  double y_max = 0.0;
  for (const auto& [plants, cost] : costs()) {
    for (const auto& [name, ms] : cost.per_step_ms) {
      fruitcover::experiment::BandSeries& s = series[name];
      s.label = name;
      s.x.push_back(cost.row_metres);
      s.mean.push_back(ms);
      s.lower.push_back(ms);
      s.upper.push_back(ms);
      y_max = std::max(y_max, ms);
    }
    figure.x_max = std::max(figure.x_max, cost.row_metres);
  }
  std::size_t colour = 0;
  for (auto& [name, s] : series) {
    s.rgb = fruitcover::experiment::seriesColour(colour++);
    figure.series.push_back(s);
  }
  figure.x_max *= 1.05;
  figure.y_max = 1.1 * y_max;
  std::filesystem::path svg = png;
  svg.replace_extension(".svg");
  fruitcover::experiment::writeBandFigure(figure, png, svg);
  std::cerr << "wrote " << png.string() << " and " << svg.string() << "\n";
}

std::vector<int> parseRows(const std::string& text) {
  std::vector<int> rows;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const int n = std::atoi(item.c_str());
    if (n < 1 || n > fruitcover::scene::kMaxRowPlants) {
      std::cerr << "row_scaling_bench: --rows: expected plant counts 1.." << fruitcover::scene::kMaxRowPlants
                << " separated by commas, got '" << text << "'\n";
      std::exit(2);
    }
    rows.push_back(n);
  }
  return rows;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> rows = {12, 48, 120};
  double per_metre = 10.0;
  std::filesystem::path figure;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("--rows=", 0) == 0) {
      rows = parseRows(arg.substr(7));
    } else if (arg.rfind("--per-metre=", 0) == 0) {
      per_metre = std::atof(arg.substr(12).c_str());
      if (!(per_metre >= 0.01 && per_metre <= 1e5)) {
        std::cerr << "row_scaling_bench: --per-metre: expected seconds of plan duration per metre in [0.01, 1e5]\n";
        return 2;
      }
    } else if (arg.rfind("--figure=", 0) == 0) {
      figure = arg.substr(9);
    } else {
      rest.push_back(argv[i]);
    }
  }
  for (const int n : rows) {
    benchmark::RegisterBenchmark(fmt::format("BM_RowTrial/row-{}", n).c_str(),
                                 [n, per_metre](benchmark::State& state) { BM_RowTrial(state, n, per_metre); })
        ->Unit(benchmark::kSecond)
        ->Iterations(1);
  }
  int rest_count = static_cast<int>(rest.size());
  benchmark::Initialize(&rest_count, rest.data());
  if (benchmark::ReportUnrecognizedArguments(rest_count, rest.data())) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (!figure.empty() && !costs().empty()) writeFigure(figure);
  return 0;
}
