// ROI map: frame insertion, ours (FrameInserter) against stock octomap::OcTree::insertPointCloud
// on the same labelled, voxel-filtered clouds rendered from world14 and world19; and frontier
// extraction / proximity upkeep after each of 10 frames.
//   build/bench/map_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include "bench_frames.hpp"

#include "fruitcover/map/roi_map.hpp"
#include "fruitcover/perception/scan_builder.hpp"
#include "fruitcover/perception/roi_detector.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/scene/sdf_loader.hpp"
#include "fruitcover/renderer/renderer.hpp"

#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>
#include <tbb/global_control.h>

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numbers>

namespace {

using namespace fruitcover;

using bench::frames;
using bench::Frames;

octomap::Pointcloud toOctomap(const LabelledScan& cloud) {
  octomap::Pointcloud out;
  out.reserve(cloud.points.size());
  for (const auto& p : cloud.points) {
    out.push_back(p.x(), p.y(), p.z());
  }
  return out;
}

octomap::point3d originOf(const LabelledScan& c) {
  return {static_cast<float>(c.origin.x()), static_cast<float>(c.origin.y()), static_cast<float>(c.origin.z())};
}

// Minor page faults of the process so far: first touches of fresh memory, which cost this
// machine's VM about 10 µs a page (0.1–0.3 µs on bare metal), so they are counted apart.
long minorFaults() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_minflt;
}

// Inserts all ten frames into a fresh map; returns seconds.
double insertOurs(const Frames& f, long* faults = nullptr) {
  map::RoiMap m;
  const long faults_before = minorFaults();
  const auto start = std::chrono::steady_clock::now();
  for (const auto& cloud : f.clouds) {
    m.insert(cloud);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (faults != nullptr) {
    *faults = minorFaults() - faults_before;
  }
  return seconds;
}

double insertStock(const Frames& f, const std::vector<octomap::Pointcloud>& clouds, long* faults = nullptr) {
  const long faults_before = minorFaults();
  octomap::OcTree tree(0.01);
  tree.setProbHit(0.7);
  tree.setProbMiss(0.4);
  tree.setClampingThresMin(0.1192);
  tree.setClampingThresMax(0.971);
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < clouds.size(); ++i) {
    tree.insertPointCloud(clouds[i], originOf(f.clouds[i]));
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (faults != nullptr) {
    *faults = minorFaults() - faults_before;
  }
  return seconds;
}

void insertionOurs(benchmark::State& state, const std::string& world) {
  const Frames& f = frames(world);
  std::vector<double> times;
  for (auto _ : state) {
    times.push_back(insertOurs(f));
    state.SetIterationTime(times.back());
  }
  std::sort(times.begin(), times.end());
  state.counters["median_ms_per_frame"] = 100.0 * times[times.size() / 2];
  std::size_t points = 0;
  for (const auto& c : f.clouds) {
    points += c.size();
  }
  state.counters["points_per_frame"] = static_cast<double>(points) / 10.0;
  // Where the time goes, from one more pass.
  map::RoiMap m;
  map::InsertStats sum;
  for (const auto& cloud : f.clouds) {
    const map::InsertStats s = m.insert(cloud);
    sum.raycast_ms += s.raycast_ms;
    sum.update_ms += s.update_ms;
    sum.proximity_ms += s.proximity_ms;
    sum.free_updates += s.free_updates;
    sum.ray_steps += s.ray_steps;
  }
  state.counters["raycast_ms"] = sum.raycast_ms / 10.0;
  state.counters["tree_update_ms"] = sum.update_ms / 10.0;
  state.counters["proximity_ms"] = sum.proximity_ms / 10.0;
  state.counters["free_voxels_per_frame"] = static_cast<double>(sum.free_updates) / 10.0;
  state.counters["ray_steps_per_frame"] = static_cast<double>(sum.ray_steps) / 10.0;
}

void insertionStock(benchmark::State& state, const std::string& world) {
  const Frames& f = frames(world);
  std::vector<octomap::Pointcloud> clouds;
  for (const auto& c : f.clouds) {
    clouds.push_back(toOctomap(c));
  }
  std::vector<double> times;
  for (auto _ : state) {
    times.push_back(insertStock(f, clouds));
    state.SetIterationTime(times.back());
  }
  std::sort(times.begin(), times.end());
  state.counters["median_ms_per_frame"] = 100.0 * times[times.size() / 2];
}

// Both methods alternately in one benchmark, so the shared machine's load hits both alike:
// `speedup` is median(stock) / median(ours) over the rounds.
void insertionRatio(benchmark::State& state, const std::string& world) {
  const Frames& f = frames(world);
  std::vector<octomap::Pointcloud> clouds;
  for (const auto& c : f.clouds) {
    clouds.push_back(toOctomap(c));
  }
  std::vector<double> ours;
  std::vector<double> stock;
  long ours_faults = 0;
  long stock_faults = 0;
  for (auto _ : state) {
    ours.push_back(insertOurs(f, &ours_faults));
    stock.push_back(insertStock(f, clouds, &stock_faults));
    state.SetIterationTime(ours.back() + stock.back());
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  state.counters["ours_ms_per_frame"] = 100.0 * median(ours);
  state.counters["stock_ms_per_frame"] = 100.0 * median(stock);
  state.counters["speedup"] = median(stock) / median(ours);
  // From the last round: minor page faults per frame (see minorFaults()).
  state.counters["ours_faults_per_frame"] = static_cast<double>(ours_faults) / 10.0;
  state.counters["stock_faults_per_frame"] = static_cast<double>(stock_faults) / 10.0;
}

void BM_Insert_World14_Ours(benchmark::State& s) { insertionOurs(s, "world14"); }
void BM_Insert_World14_Stock(benchmark::State& s) { insertionStock(s, "world14"); }
void BM_Insert_World14_Ratio(benchmark::State& s) { insertionRatio(s, "world14"); }
void BM_Insert_World19_Ours(benchmark::State& s) { insertionOurs(s, "world19"); }
void BM_Insert_World19_Stock(benchmark::State& s) { insertionStock(s, "world19"); }
void BM_Insert_World19_Ratio(benchmark::State& s) { insertionRatio(s, "world19"); }
void BM_Insert_World19_Ours_OneThread(benchmark::State& s) {
  const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  insertionOurs(s, "world19");
}

// After frame k (1..10): ROI frontiers, general frontiers in the plants' box, and the proximity
// upkeep that insertion did for frame k.
void BM_Frontiers_World19(benchmark::State& state) {
  const Frames& f = frames("world19");
  const auto k = static_cast<std::size_t>(state.range(0));
  map::RoiMap m;
  double proximity_ms = 0.0;
  for (std::size_t i = 0; i < k; ++i) {
    proximity_ms = m.insert(f.clouds[i]).proximity_ms;
  }
  std::size_t roi_frontiers = 0;
  std::size_t general_frontiers = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    roi_frontiers = m.roiFrontiers().size();
    general_frontiers = m.generalFrontiers(f.plants).size();
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  state.counters["roi_frontiers"] = static_cast<double>(roi_frontiers);
  state.counters["general_frontiers"] = static_cast<double>(general_frontiers);
  state.counters["roi_voxels"] = static_cast<double>(m.roiVoxels().size());
  state.counters["proximity_update_ms"] = proximity_ms;
}

}  // namespace

BENCHMARK(BM_Insert_World14_Ours)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_Insert_World14_Stock)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_Insert_World14_Ratio)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_Insert_World19_Ours)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_Insert_World19_Stock)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_Insert_World19_Ratio)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_Insert_World19_Ours_OneThread)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_Frontiers_World19)->DenseRange(1, 10)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_MAIN();
