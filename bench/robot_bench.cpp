// Robot kinematics speed. Target (issue 4): IK ≤ 5 µs per call (all solutions).
//   build/bench/robot_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include "fruitcover/core/rng.hpp"
#include "fruitcover/robot/ur_kinematics.hpp"

#include <benchmark/benchmark.h>

#include <numbers>

namespace {

using namespace fruitcover;
using namespace fruitcover::robot;

std::vector<Pose> randomTargets(const UrKinematics& kin) {
  Rng rng(3);
  std::vector<Pose> targets;
  for (int n = 0; n < 1024; ++n) {
    Joints6 q;
    for (int i = 0; i < 6; ++i) {
      q[i] = rng.uniform(-std::numbers::pi, std::numbers::pi);
    }
    targets.push_back(kin.forward(q));
  }
  return targets;
}

void BM_InverseKinematics(benchmark::State& state, const UrParams& params) {
  const UrKinematics kin(params);
  const std::vector<Pose> targets = randomTargets(kin);
  std::size_t i = 0;
  std::size_t solutions = 0;
  for (auto _ : state) {
    const std::vector<Joints6> ik = kin.inverse(targets[i++ & 1023U]);
    solutions += ik.size();
    benchmark::DoNotOptimize(ik.data());
  }
  state.counters["solutions_per_call"] = static_cast<double>(solutions) / static_cast<double>(state.iterations());
}

void BM_ForwardKinematics(benchmark::State& state) {
  const UrKinematics kin(UrParams::ur5());
  Joints6 q;
  q << 0.3, -1.1, 1.4, -0.7, 0.9, 0.2;
  for (auto _ : state) {
    benchmark::DoNotOptimize(kin.forward(q));
    q[0] += 1e-9;
  }
}

}  // namespace

BENCHMARK_CAPTURE(BM_InverseKinematics, ur5, UrParams::ur5())->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_InverseKinematics, ur5e, UrParams::ur5e())->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ForwardKinematics)->Unit(benchmark::kNanosecond);
BENCHMARK_MAIN();
