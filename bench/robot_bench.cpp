// Robot speed. Targets (issue 4): IK ≤ 5 µs per call (all solutions); planning between sampled
// viewpoints median ≤ 20 ms, 95th percentile ≤ 200 ms.
//   build/bench/robot_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include "fruitcover/core/constants.hpp"
#include "fruitcover/perception/scan_builder.hpp"
#include "fruitcover/core/rng.hpp"
#include "fruitcover/perception/roi_detector.hpp"
#include "fruitcover/robot/motion_planner.hpp"
#include "fruitcover/robot/ur_kinematics.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/scene/sdf_loader.hpp"
#include "fruitcover/renderer/renderer.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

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
      q[i] = rng.uniform(-kPi, kPi);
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

// A planning benchmark scene: a shared world mapped from a few views, the robot on its base, and
// viewpoints 0.3–0.5 m from random targets on the fruit plants that IK can reach without collision.
struct PlanningScene {
  scene::Scene world;
  map::RoiMap map;
  RobotModel robot;
  ObstacleGrid grid;
  std::vector<Pose> viewpoints;
};

std::unique_ptr<PlanningScene> makePlanningScene(const char* world_file, BaseConfig base,
                                                 const std::vector<std::pair<Vec3, Vec3>>& views,
                                                 const std::vector<Vec3>& plant_centres) {
  const std::filesystem::path shared(FRUITCOVER_SHARED_DIR);
  if (!std::filesystem::is_directory(shared / "gazebo")) {
    std::fprintf(stderr, "robot_bench: shared test data missing at %s\n", (shared / "gazebo").c_str());
    std::exit(2);
  }
  scene::MeshLibrary meshes;
  auto ps = std::make_unique<PlanningScene>(PlanningScene{
      scene::loadSdfWorld(shared / "gazebo/worlds" / world_file, scene::ModelPath{{shared / "gazebo/models"}}, meshes),
      map::RoiMap(), RobotModel(UrParams::ur5(), std::move(base)), ObstacleGrid(), {}});
  const sensor::Renderer renderer(ps->world, scene::extractGroundTruth(ps->world));
  const perception::ScanBuilder scans(perception::RoiDetectorParams::globalPlanner(), 0.01);
  for (const auto& [eye, target] : views) {
    const sensor::RgbdFrame frame = renderer.renderRgbd(lookAtPose(eye, target)).frame;
    ps->map.insert(scans.build(frame));
  }
  ps->grid = structureObstacles(ps->world, ps->robot);
  ps->grid.addOccupiedVoxels(ps->map);
  MotionPlanner checker(ps->robot);
  checker.setObstacles(&ps->grid);
  Rng rng(21);
  while (ps->viewpoints.size() < 40) {
    const Vec3& plant = plant_centres[rng.uniformIndex(plant_centres.size())];
    const Vec3 target = plant + rng.uniform3(Vec3(-0.15, -0.15, 0.25), Vec3(0.15, 0.15, 0.55));
    const double a = rng.uniform(-kPi, kPi);
    const double r = rng.uniform(0.3, 0.5);
    const Vec3 eye = target + Vec3(r * std::cos(a), r * std::sin(a), rng.uniform(-0.1, 0.25));
    const Pose pose = lookAtPose(eye, target);
    const auto ik = ps->robot.inverseCamera(pose, ps->robot.base().start);
    if (!ps->grid.occupied(eye) && std::any_of(ik.begin(), ik.end(), [&](const Configuration& c) { return checker.valid(c); })) {
      ps->viewpoints.push_back(pose);
    }
  }
  return ps;
}

// Plans from viewpoint to viewpoint, as the planner's best-first loop would, and reports the
// median and 95th percentile planning time.
void runPlanningQueries(benchmark::State& state, const PlanningScene& ps) {
  PlannerSettings settings;
  if (const char* limit = std::getenv("FRUITCOVER_BENCH_TIME_LIMIT")) {
    settings.time_limit = std::atof(limit);
  }
  MotionPlanner planner(ps.robot, settings, 11);
  planner.setObstacles(&ps.grid);
  std::vector<double> times;
  int failures = 0;
  Configuration current = ps.robot.base().start;
  std::size_t i = 0;
  for (auto _ : state) {
    const Pose& goal = ps.viewpoints[i++ % ps.viewpoints.size()];
    const MotionPlan plan = planner.planToCamera(current, goal);
    times.push_back(plan.planning_seconds * 1e3);
    if (plan.ok()) {
      current = plan.goal();
    } else {
      ++failures;
      if (std::getenv("FRUITCOVER_BENCH_VERBOSE") != nullptr) {
        std::fprintf(stderr, "query %zu: %s (%s) after %.0f ms; goal camera %s\n", i, toString(plan.failure).c_str(),
                     plan.message.c_str(), plan.planning_seconds * 1e3, formatVec(goal.translation(), 2).c_str());
      }
    }
  }
  std::sort(times.begin(), times.end());
  state.counters["median_ms"] = times[times.size() / 2];
  state.counters["p95_ms"] = times[std::min(times.size() - 1, times.size() * 95 / 100)];
  state.counters["failures"] = failures;
}

// Scenario 1: static pole, world14 mapped from six views of the plant row.
void BM_PlanBetweenViewpoints_World14(benchmark::State& state) {
  const Vec3 row(0.0, 0.56, 0.4);
  static const auto ps = makePlanningScene(
      "world14.world", BaseConfig::staticPole(),
      {{Vec3(0.2, 0.0, 0.7), row}, {Vec3(-0.3, 0.05, 0.6), row}, {Vec3(0.6, 0.1, 0.6), row}, {Vec3(0.0, 0.1, 0.9), row},
       {Vec3(-0.5, 0.3, 0.5), row}, {Vec3(0.7, 0.3, 0.5), row}},
      {Vec3(0.2329, 0.5514, 0.0), Vec3(-0.2958, 0.5682, 0.0)});
  runPlanningQueries(state, *ps);
}

// Scenario 2: ceiling gantry (9 DOF), world19 with each of its four plants mapped from two sides.
void BM_PlanBetweenViewpoints_World19Gantry(benchmark::State& state) {
  std::vector<std::pair<Vec3, Vec3>> views;
  std::vector<Vec3> plants;
  for (const double x : {-0.75, 0.75}) {
    for (const double y : {-0.75, 0.75}) {
      plants.emplace_back(x, y, 0.031);
      const Vec3 centre(x - 0.08, y + 0.05, 0.4);
      views.emplace_back(centre + Vec3(0.0, -0.6 * (y > 0 ? 1 : -1), 0.3), centre);
      views.emplace_back(centre + Vec3(-0.6 * (x > 0 ? 1 : -1), 0.0, 0.3), centre);
    }
  }
  static const auto ps = makePlanningScene("world19.world", BaseConfig::ceilingGantry(), views, plants);
  runPlanningQueries(state, *ps);
}

}  // namespace

BENCHMARK(BM_PlanBetweenViewpoints_World14)->Iterations(60)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlanBetweenViewpoints_World19Gantry)->Iterations(60)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_InverseKinematics, ur5, UrParams::ur5())->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_InverseKinematics, ur5e, UrParams::ur5e())->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ForwardKinematics)->Unit(benchmark::kNanosecond);
BENCHMARK_MAIN();
