// Cost against row length (issues 18 and 36): one trial of each planner (combined and the row
// planner by default) on each generated glasshouse row (row-12, row-48, row-120 by default) with
// the same plan duration per metre of row, run the way `fruitcover run` runs it. Reports, per row: wall time per second of plan duration, the peak
// resident memory, the map's memory, and the mean time per motion of the planner's phases
// (everything a real arm's session runs too), of the simulator's (rendering) and of the
// evaluation (metrics, viewer history). The per-step figures are what must stay bounded by what is
// near the arm, not by the row's length. Every row is its own benchmark (one iteration: a trial
// is long and deterministic); with --figure=PNG the per-step costs are drawn against row length.
//
//   build/bench/row_scaling_bench --figure=docs/figures/row-scaling.png
//   build/bench/row_scaling_bench --rows=12,48 --per-metre=5      (a shorter look)
//   build/bench/row_scaling_bench --planners=row --rows=12,120    (the row planner's scaling)
// The planner's time per step (median and 95th percentile) is the issue-36 target's figure.

#include "fruitcover/core/phase_times.hpp"
#include "fruitcover/experiment/plot.hpp"
#include "fruitcover/planning/planner_registry.hpp"
#include "fruitcover/scene/scenarios.hpp"
#include "fruitcover/sim/trial.hpp"

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>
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

std::map<std::pair<std::string, int>, RowCost>& costs() {
  static std::map<std::pair<std::string, int>, RowCost> by_planner_and_plants;
  return by_planner_and_plants;
}

// The q-quantile (0..1) of `values` (nearest rank).
double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size())));
  return values[std::clamp<std::size_t>(rank, 1, values.size()) - 1];
}

double lastRecall(const fruitcover::sim::TrialResult& result) {
  const auto& m = result.rows.back().metrics;
  return m.gt_fruits > 0 ? static_cast<double>(m.detected_fruits) / m.gt_fruits : 0.0;
}

double perMotion(const fruitcover::sim::TrialResult& result, std::initializer_list<Phase> phases) {
  double sum = 0.0;
  for (const fruitcover::sim::TrialRow& row : result.rows) {
    for (const Phase phase : phases) sum += row.times[phase];
  }
  return sum / static_cast<double>(std::max<std::size_t>(1, result.rows.size()));
}

void BM_RowTrial(benchmark::State& state, const std::string& planner_name, int plants, double per_metre) {
  const fruitcover::scene::Scene scene = fruitcover::scene::builtInScenario(fmt::format("row-{}", plants));
  fruitcover::sim::TrialConfig config;
  config.scene.scenario = scene.name;
  config.trial.planner = planner_name;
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
  const std::initializer_list<Phase> planner_phases = {Phase::Detection, Phase::ScanBuilding, Phase::MapInsert,
                                                       Phase::Obstacles, Phase::MoveToSee,  Phase::Frontiers,
                                                       Phase::Proximity, Phase::Sampling,   Phase::Gain,
                                                       Phase::MotionPlanning};
  const double planner = perMotion(result, planner_phases);
  std::vector<double> per_step;
  for (std::size_t r = 1; r < result.rows.size(); ++r) {
    double ms = 0.0;
    for (const Phase phase : planner_phases) ms += result.rows[r].times[phase];
    per_step.push_back(ms);
  }
  state.counters["planner_ms_median"] = quantile(per_step, 0.5);
  state.counters["planner_ms_p95"] = quantile(per_step, 0.95);
  state.counters["wall_s"] = result.wall_time_s;
  state.counters["recall"] = lastRecall(result);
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
  RowCost& cost = costs()[{planner_name, plants}];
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
  figure.title = "Cost per motion against row length (same plan time per metre)";
  figure.x_label = "row length (m)";
  figure.y_label = "mean time per motion (ms)";
  std::map<std::string, fruitcover::experiment::BandSeries> series;
  double y_max = 0.0;
  std::set<std::string> planners;
  for (const auto& [key, _] : costs()) planners.insert(key.first);
  for (const auto& [key, cost] : costs()) {
    for (const auto& [name, ms] : cost.per_step_ms) {
      // With several planners, each planner's total; with one, all its phases.
      if (planners.size() > 1 && name != "planner (all its phases)") continue;
      const std::string label = planners.size() > 1 ? fmt::format("{}: {}", key.first, name) : name;
      fruitcover::experiment::BandSeries& s = series[label];
      s.label = label;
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
  std::vector<std::string> planners = {"combined", "row"};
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
    } else if (arg.rfind("--planners=", 0) == 0) {
      planners.clear();
      std::stringstream in(arg.substr(11));
      for (std::string name; std::getline(in, name, ',');) {
        try {
          (void)fruitcover::planning::findPlanner(name, "--planners");
        } catch (const std::exception& e) {
          std::cerr << "row_scaling_bench: " << e.what() << "\n";
          return 2;
        }
        planners.push_back(name);
      }
    } else if (arg.rfind("--figure=", 0) == 0) {
      figure = arg.substr(9);
    } else {
      rest.push_back(argv[i]);
    }
  }
  for (const std::string& planner : planners) {
    for (const int n : rows) {
      benchmark::RegisterBenchmark(fmt::format("BM_RowTrial/{}/row-{}", planner, n).c_str(),
                                   [planner, n, per_metre](benchmark::State& state) { BM_RowTrial(state, planner, n, per_metre); })
          ->Unit(benchmark::kSecond)
          ->Iterations(1);
    }
  }
  int rest_count = static_cast<int>(rest.size());
  benchmark::Initialize(&rest_count, rest.data());
  if (benchmark::ReportUnrecognizedArguments(rest_count, rest.data())) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (!figure.empty() && !costs().empty()) writeFigure(figure);
  return 0;
}
