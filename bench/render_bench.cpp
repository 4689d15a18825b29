// Rendering speed: one RGB-D frame and one 9-image camera-array step of world19 (the paper's
// scenario-2 world, four 32k-triangle plants) and of the generated paper-2 scene.
// Target (issue 2): ≤ 25 ms per 640×480 image on 2 threads.
//   build/bench/render_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/scene/scenarios.hpp"
#include "fruitcover/scene/sdf_loader.hpp"
#include "fruitcover/renderer/renderer.hpp"

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <cstdio>
#include <filesystem>
#include <memory>

namespace {

using namespace fruitcover;

struct Fixture {
  scene::Scene scene;
  std::unique_ptr<sensor::Renderer> renderer;
  Pose view;
};

// The camera 0.5 m in front of a plant's fruit zone, looking at it.
Pose viewOnto(const scene::Scene& s, const std::string& plant) {
  const Vec3 base = s.models[static_cast<std::size_t>(s.findModel(plant))].world_from_model.translation();
  const Vec3 target = base + Vec3(-0.07, 0.03, 0.38);
  return lookAtPose(target + Vec3(0.0, -0.5, 0.1), target);
}

Fixture& world19() {
  static Fixture fixture = [] {
    const std::filesystem::path shared(FRUITCOVER_SHARED_DIR);
    if (!std::filesystem::is_directory(shared / "gazebo")) {
      std::fprintf(stderr, "render_bench: shared test data missing at %s\n", (shared / "gazebo").c_str());
      std::exit(2);
    }
    Fixture f;
    scene::MeshLibrary meshes;
    f.scene = scene::loadSdfWorld(shared / "gazebo/worlds/world19.world",
                                  scene::ModelPath{{shared / "gazebo/models"}}, meshes);
    f.renderer = std::make_unique<sensor::Renderer>(f.scene, scene::extractGroundTruth(f.scene));
    f.view = viewOnto(f.scene, "capsicum_plant_6_0");
    return f;
  }();
  return fixture;
}

Fixture& paper2() {
  static Fixture fixture = [] {
    Fixture f;
    f.scene = scene::builtInScenario("paper-2");
    f.renderer = std::make_unique<sensor::Renderer>(f.scene, scene::extractGroundTruth(f.scene));
    f.view = viewOnto(f.scene, "plant_0");
    return f;
  }();
  return fixture;
}

void renderRgbd(benchmark::State& state, Fixture& f) {
  for (auto _ : state) {
    const sensor::RgbdFrame frame = f.renderer->renderRgbd(f.view).frame;
    benchmark::DoNotOptimize(frame.depth.data);
  }
  state.counters["s_per_image"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["triangles"] = static_cast<double>(f.scene.triangleCount());
}

void renderArray(benchmark::State& state, Fixture& f) {
  for (auto _ : state) {
    const sensor::ArrayImages images = f.renderer->renderArray(f.view);
    benchmark::DoNotOptimize(images.color[0].data);
  }
  state.counters["s_per_image"] = benchmark::Counter(9.0 * static_cast<double>(state.iterations()),
                                                      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_World19_RgbdFrame(benchmark::State& state) { renderRgbd(state, world19()); }
void BM_World19_ArrayStep(benchmark::State& state) { renderArray(state, world19()); }
// The same frame on one thread, to show how rendering scales with cores.
void BM_World19_RgbdFrame_OneThread(benchmark::State& state) {
  const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  renderRgbd(state, world19());
}
void BM_Paper2_RgbdFrame(benchmark::State& state) { renderRgbd(state, paper2()); }
void BM_Paper2_ArrayStep(benchmark::State& state) { renderArray(state, paper2()); }

void BM_World19_SceneBuild(benchmark::State& state) {
  const Fixture& f = world19();
  const scene::GroundTruth truth = scene::extractGroundTruth(f.scene);
  for (auto _ : state) {
    sensor::Renderer renderer(f.scene, truth);
    benchmark::DoNotOptimize(&renderer);
  }
}

}  // namespace

BENCHMARK(BM_World19_RgbdFrame)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_World19_ArrayStep)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_World19_RgbdFrame_OneThread)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Paper2_RgbdFrame)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Paper2_ArrayStep)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_World19_SceneBuild)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
