// Information gain of 200 candidate viewpoints on a world19 map after 10 views (issue 5 target:
// ≤ 50 ms on 2 cores and ≥ 20× faster than the reference way, OctoMap computeRayKeys + search).
//   build/bench/planning_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include "bench_frames.hpp"

#include "fruitcover/planning/global_planner.hpp"

#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <numeric>

namespace {

using namespace fruitcover;
using namespace fruitcover::planning;

// Accepts every pose: the gain's cost does not depend on where candidates came from, and the
// benchmark should not depend on the robot.
class AcceptingRobot : public RobotInterface {
 public:
  Pose cameraPose() const override { return lookAtPose(Vec3(-0.2, -0.2, 0.9), Vec3(0.75, 0.75, 0.4)); }
  bool inWorkspace(const Vec3&) const override { return true; }
  bool reachable(const Pose&) const override { return true; }
  MotionResult moveTo(const Pose&) override { return {}; }
  MotionResult moveStraight(const Pose&) override { return {}; }
  void updateObstacles(const map::RoiMap&) override {}
};

struct GainScene {
  fruits::FruitMap map;  // with its fruit instances: the global planner samples at them
  std::vector<Pose> poses;
  std::vector<Vec3> targets;
};

// world19 after ten views; 200 candidates from the planner's own samplers (ROI and exploration).
const GainScene& gainScene() {
  static const GainScene scene = [] {
    GainScene s;
    const bench::Frames& f = bench::frames("world19");
    for (const LabelledScan& cloud : f.clouds) {
      s.map.insert(cloud);
    }
    GlobalPlannerParams params;
    params.sampling_region = Aabb{f.plants.min - Vec3(0.1, 0.1, 0.0), f.plants.max + Vec3(0.1, 0.1, 0.1)};
    GlobalPlanner planner(params, sensor::CameraIntrinsics::paperCamera(), 7);
    const AcceptingRobot robot;
    while (s.poses.size() < 200) {
      const CandidateSet set = planner.sample(s.map, robot);
      for (const auto* list : {&set.roi, &set.exploration}) {
        for (const Viewpoint& v : *list) {
          if (s.poses.size() < 200) {
            s.poses.push_back(v.pose);
            s.targets.push_back(v.target);
          }
        }
      }
    }
    return s;
  }();
  return scene;
}

GainParams gridParams(int x, int y) {
  GainParams p;
  p.rays_x = x;
  p.rays_y = y;
  return p;
}

void runOurs(benchmark::State& state, int threads) {
  const GainScene& s = gainScene();
  const GainEvaluator gains(s.map.roi(), sensor::CameraIntrinsics::paperCamera(), GainParams{});
  tbb::task_arena arena(threads);
  for (auto _ : state) {
    arena.execute([&] { benchmark::DoNotOptimize(gains.gains(s.poses, s.targets)); });
  }
  state.counters["candidates"] = static_cast<double>(s.poses.size());
}

void BM_Gain200_Ours_2Threads(benchmark::State& state) { runOurs(state, 2); }


void BM_Gain200_Ours_1Thread(benchmark::State& state) { runOurs(state, 1); }

// The evaluator's construction (dense proximity copy) is part of each planning round too.
void BM_GainEvaluatorSetup(benchmark::State& state) {
  const GainScene& s = gainScene();
  for (auto _ : state) {
    const GainEvaluator gains(s.map.roi(), sensor::CameraIntrinsics::paperCamera(), GainParams{});
    benchmark::DoNotOptimize(&gains);
  }
}

double referenceAll(const GainScene& s, const GainEvaluator& rays) {
  double sum = 0.0;
  for (std::size_t i = 0; i < s.poses.size(); ++i) {
    sum += referenceGain(s.map.roi(), s.poses[i].translation(), rays.rayEnds(s.poses[i], s.targets[i]));
  }
  return sum;
}

void BM_Gain200_Reference_1Thread(benchmark::State& state) {
  const GainScene& s = gainScene();
  const GainEvaluator rays(s.map.roi(), sensor::CameraIntrinsics::paperCamera(), GainParams{});
  for (auto _ : state) {
    benchmark::DoNotOptimize(referenceAll(s, rays));
  }
}

// Both ways alternately in one loop, so that machine load hits both alike; the speed-ups are
// median(reference, 1 thread) / median(ours, 1 or 2 threads). Also checks they agree.
void BM_Gain200_Ratio(benchmark::State& state) {
  const GainScene& s = gainScene();
  const GainEvaluator gains(s.map.roi(), sensor::CameraIntrinsics::paperCamera(), GainParams{});
  std::vector<double> ours1;
  std::vector<double> ours2;
  std::vector<double> reference;
  double max_difference = 0.0;
  tbb::task_arena one(1);
  tbb::task_arena two(2);
  using Clock = std::chrono::steady_clock;
  std::vector<double> fast;
  std::vector<double> slow(s.poses.size());
  const auto timed = [](std::vector<double>& into, auto&& work) {
    const auto t0 = Clock::now();
    work();
    into.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  };
  const auto run_two = [&] { timed(ours2, [&] { two.execute([&] { fast = gains.gains(s.poses, s.targets); }); }); };
  const auto run_one = [&] { timed(ours1, [&] { one.execute([&] { fast = gains.gains(s.poses, s.targets); }); }); };
  const auto run_reference = [&] {
    timed(reference, [&] {
      for (std::size_t i = 0; i < s.poses.size(); ++i) {
        slow[i] = referenceGain(s.map.roi(), s.poses[i].translation(), gains.rayEnds(s.poses[i], s.targets[i]));
      }
    });
  };
  // The three take turns at going first: whichever runs right after another walk over the same
  // map finds it in the cache (a change once looked 9 % faster in the 1-thread run that always
  // followed the 2-thread one, and was not when run alone).
  int round = 0;
  for (auto _ : state) {
    for (int k = 0; k < 3; ++k) {
      switch ((round + k) % 3) {
        case 0: run_two(); break;
        case 1: run_one(); break;
        default: run_reference(); break;
      }
    }
    ++round;
    for (std::size_t i = 0; i < s.poses.size(); ++i) {
      max_difference = std::max(max_difference, std::abs(slow[i] - fast[i]));
    }
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  state.counters["ours_2t_ms"] = median(ours2);
  state.counters["ours_1t_ms"] = median(ours1);
  state.counters["reference_ms"] = median(reference);
  state.counters["speedup_1t"] = median(reference) / median(ours1);
  state.counters["speedup_2t"] = median(reference) / median(ours2);
  state.counters["max_abs_difference"] = max_difference;
}

// Which ray grid: agreement of each grid's ranking with a dense 64 × 48 grid over the 200
// candidates (Spearman's rho, and whether the best candidate and the top 10 agree), and its time.
void BM_RayGridStudy(benchmark::State& state) {
  const GainScene& s = gainScene();
  const int x = static_cast<int>(state.range(0));
  const int y = x * 3 / 4;
  const auto ranks = [](const std::vector<double>& v) {
    std::vector<std::size_t> order(v.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] > v[b]; });
    std::vector<double> r(v.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
      r[order[i]] = static_cast<double>(i);
    }
    return std::pair{r, order};
  };
  static const std::vector<double> dense =
      GainEvaluator(s.map.roi(), sensor::CameraIntrinsics::paperCamera(), gridParams(64, 48)).gains(s.poses, s.targets);
  const GainEvaluator gains(s.map.roi(), sensor::CameraIntrinsics::paperCamera(), gridParams(x, y));
  std::vector<double> values;
  for (auto _ : state) {
    values = gains.gains(s.poses, s.targets);
  }
  const auto [rd, od] = ranks(dense);
  const auto [rg, og] = ranks(values);
  double d2 = 0.0;
  for (std::size_t i = 0; i < rd.size(); ++i) {
    d2 += (rd[i] - rg[i]) * (rd[i] - rg[i]);
  }
  const double n = static_cast<double>(rd.size());
  int top10 = 0;
  for (std::size_t i = 0; i < 10; ++i) {
    top10 += std::find(og.begin(), og.begin() + 10, od[i]) != og.begin() + 10 ? 1 : 0;
  }
  double max_error = 0.0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    max_error = std::max(max_error, std::abs(values[i] - dense[i]));
  }
  state.counters["rays"] = x * y;
  state.counters["spearman"] = 1.0 - 6.0 * d2 / (n * (n * n - 1.0));
  state.counters["same_best"] = og.front() == od.front() ? 1 : 0;
  state.counters["top10_overlap"] = top10;
  state.counters["max_abs_gain_error"] = max_error;
}

}  // namespace

BENCHMARK(BM_Gain200_Ours_2Threads)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Gain200_Ours_1Thread)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GainEvaluatorSetup)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Gain200_Reference_1Thread)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_Gain200_Ratio)->Unit(benchmark::kMillisecond)->Iterations(6);  // each order twice
BENCHMARK(BM_RayGridStudy)->Arg(4)->Arg(8)->Arg(12)->Arg(16)->Arg(32)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
