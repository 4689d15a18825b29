// Robot kinematics speed. Target (issue 4): IK ≤ 5 µs per call (all solutions).
//   build/bench/robot_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include "fruitcover/core/rng.hpp"
#include "fruitcover/perception/roi_detector.hpp"
#include "fruitcover/robot/motion_planner.hpp"
#include "fruitcover/robot/ur_kinematics.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/scene/sdf_loader.hpp"
#include "fruitcover/sensor/renderer.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>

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

// Planning between viewpoints sampled around the fruit plants of world14, with the plant row
// mapped from six views (the planner sees the map's occupied voxels, the floor and the pole).
void BM_PlanBetweenViewpoints_World14(benchmark::State& state) {
  const std::filesystem::path shared(FRUITCOVER_SHARED_DIR);
  if (!std::filesystem::is_directory(shared / "gazebo")) {
    std::fprintf(stderr, "robot_bench: shared test data missing at %s\n", (shared / "gazebo").c_str());
    std::exit(2);
  }
  scene::MeshLibrary meshes;
  const scene::Scene world = scene::loadSdfWorld(shared / "gazebo/worlds/world14.world",
                                                 scene::ModelPath{{shared / "gazebo/models"}}, meshes);
  const sensor::Renderer renderer(world, scene::extractGroundTruth(world));
  const perception::RoiDetector detector;
  map::RoiMap m;
  for (const Vec3& eye : {Vec3(0.2, 0.0, 0.7), Vec3(-0.3, 0.05, 0.6), Vec3(0.6, 0.1, 0.6), Vec3(0.0, 0.1, 0.9),
                          Vec3(-0.5, 0.3, 0.5), Vec3(0.7, 0.3, 0.5)}) {
    const sensor::RgbdFrame frame = renderer.renderRgbd(lookAtPose(eye, Vec3(0.0, 0.56, 0.4)));
    m.insert(perception::makeLabelledCloud(frame, detector.mask(frame.color), 0.01));
  }
  const RobotModel robot(UrParams::ur5(), BaseConfig::staticPole());
  ObstacleGrid grid(planningRegion(robot), 0.02);
  for (const scene::Model& model : world.models) {
    for (const scene::Element& e : model.collisions) {
      if (e.shape.kind == scene::ShapeKind::Box) {
        grid.addBox({model.world_from_model * e.model_from_element, e.shape.size});
      }
    }
  }
  for (const StaticBox& b : baseStructure(robot)) {
    grid.addBox(b);
  }
  grid.addOccupiedVoxels(m);
  seedMotionPlanning(11);
  PlannerSettings settings;
  if (const char* limit = std::getenv("FRUITCOVER_BENCH_TIME_LIMIT")) {
    settings.time_limit = std::atof(limit);
  }
  MotionPlanner planner(robot, settings);
  planner.setObstacles(&grid);
  // Viewpoints 0.3–0.5 m from targets on the two fruit plants, kept when IK has a valid solution.
  Rng rng(21);
  std::vector<Pose> viewpoints;
  while (viewpoints.size() < 40) {
    const Vec3 target(rng.uniform(-0.35, 0.3), rng.uniform(0.45, 0.7), rng.uniform(0.3, 0.6));
    const double a = rng.uniform(-2.8, -0.3);
    const double r = rng.uniform(0.3, 0.5);
    const Vec3 eye = target + Vec3(r * std::cos(a), r * std::sin(a), rng.uniform(-0.1, 0.25));
    const Pose pose = lookAtPose(eye, target);
    const auto ik = robot.inverseCamera(pose, robot.base().start);
    if (std::any_of(ik.begin(), ik.end(), [&](const Configuration& c) { return planner.valid(c); })) {
      viewpoints.push_back(pose);
    }
  }
  std::vector<double> times;
  int failures = 0;
  Configuration current = robot.base().start;
  std::size_t i = 0;
  for (auto _ : state) {
    const MotionPlan plan = planner.planToCamera(current, viewpoints[i++ % viewpoints.size()]);
    times.push_back(plan.planning_seconds * 1e3);
    if (plan.ok()) {
      current = plan.goal();
    } else {
      ++failures;
      if (std::getenv("FRUITCOVER_BENCH_VERBOSE") != nullptr) {
        std::fprintf(stderr, "query %zu: %s (%s) after %.0f ms\n", i, toString(plan.failure).c_str(), plan.message.c_str(),
                     plan.planning_seconds * 1e3);
        MotionPlanner free_planner(robot);
        const MotionPlan without_map = free_planner.planToCamera(current, viewpoints[(i - 1) % viewpoints.size()]);
        std::fprintf(stderr, "   without obstacles: %s in %.0f ms; goal camera %s\n", toString(without_map.failure).c_str(),
                     without_map.planning_seconds * 1e3, formatVec(viewpoints[(i - 1) % viewpoints.size()].translation(), 2).c_str());
      }
    }
  }
  std::sort(times.begin(), times.end());
  state.counters["median_ms"] = times[times.size() / 2];
  state.counters["p95_ms"] = times[std::min(times.size() - 1, times.size() * 95 / 100)];
  state.counters["failures"] = failures;
}

}  // namespace

BENCHMARK(BM_PlanBetweenViewpoints_World14)->Iterations(60)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_InverseKinematics, ur5, UrParams::ur5())->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_InverseKinematics, ur5e, UrParams::ur5e())->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ForwardKinematics)->Unit(benchmark::kNanosecond);
BENCHMARK_MAIN();
