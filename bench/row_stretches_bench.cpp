// The row planner's stretch bookkeeping against row length (issue 36): after a view, update()
// re-estimates only the stretches the map changed in, so its cost must not grow with the row; the
// baseline in the same run is a full estimate of every stretch (what a fresh bookkeeping, or one
// without the map's change log, computes). world19's ten views stand for the part of the row the
// arm has seen; the row runs on along x for 6, 24 or 60 m (row-12, row-48, row-120), 1 m stretches.
//   build/bench/row_stretches_bench

#include "bench_frames.hpp"

#include "fruitcover/map/roi_map.hpp"
#include "fruitcover/planning/row_stretches.hpp"

#include <benchmark/benchmark.h>

#include <map>
#include <memory>

namespace {

using namespace fruitcover;

// The world19 map before and after its last view, and the bookkeeping as it stood before it.
struct SeenRow {
  map::RoiMap map;
  planning::RowStretches before;
};

Aabb rowBox(const Aabb& plants, double metres) {
  Aabb row = plants;
  row.max.x() = row.min.x() + metres;
  return row;
}

SeenRow& seenRow(double metres) {
  static std::map<double, std::unique_ptr<SeenRow>> rows;
  std::unique_ptr<SeenRow>& slot = rows[metres];
  if (!slot) {
    const bench::Frames& f = bench::frames("world19");
    map::RoiMap map;
    for (std::size_t k = 0; k + 1 < f.clouds.size(); ++k) map.insert(f.clouds[k]);
    planning::RowStretches stretches(rowBox(f.plants, metres), 1);
    stretches.update(map);
    map.insert(f.clouds.back());
    slot = std::make_unique<SeenRow>(SeenRow{std::move(map), std::move(stretches)});
  }
  return *slot;
}

// The update after one view: only where the view changed the map.
void BM_UpdateAfterAView(benchmark::State& state) {
  const double metres = static_cast<double>(state.range(0));
  SeenRow& row = seenRow(metres);
  std::size_t stretches = 0;
  for (auto _ : state) {
    planning::RowStretches stretches_now = row.before;
    stretches_now.update(row.map);
    stretches = stretches_now.stretches().size();
    benchmark::DoNotOptimize(stretches_now);
  }
  state.counters["stretches"] = static_cast<double>(stretches);
}

// The baseline: every stretch estimated from the whole map.
void BM_FullEstimate(benchmark::State& state) {
  const double metres = static_cast<double>(state.range(0));
  SeenRow& row = seenRow(metres);
  const Aabb box = rowBox(bench::frames("world19").plants, metres);
  for (auto _ : state) {
    planning::RowStretches fresh(box, 1);
    fresh.update(row.map);
    benchmark::DoNotOptimize(fresh);
  }
}

}  // namespace

BENCHMARK(BM_UpdateAfterAView)->Arg(6)->Arg(24)->Arg(60)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FullEstimate)->Arg(6)->Arg(24)->Arg(60)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
