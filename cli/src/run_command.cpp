#include "common.hpp"

#include "fruitcover/core/error.hpp"
#include "fruitcover/sim/trial.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>


namespace fruitcover::cli {
namespace {

// The plan-duration budget as a progress bar (a plain line every 10 % when not a terminal).
class BudgetProgress {
 public:
  void update(double done, double budget) {
    const double fraction = std::clamp(done / budget, 0.0, 1.0);
    const double elapsed = display_.elapsedSeconds();
    const double eta = fraction > 0.0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
    display_.update(fraction, fmt::format("{:5.1f} / {:.0f} s plan time, {:4.0f} s wall, ETA {:4.0f} s", done, budget, elapsed, eta));
  }
  void finish() { display_.finish(); }

 private:
  ProgressDisplay display_;
};

}  // namespace

CommandRunner addRunCommand(CLI::App& app) {
  CLI::App* command = app.add_subcommand(
      "run", "Run one trial: a planner moves the arm until the plan-duration budget is spent; writes metrics, "
             "summary, trajectory and map (default: scenario paper-1, combined planner)");
  auto options = std::make_shared<SceneOptions>();
  auto planner = std::make_shared<std::string>("combined");
  auto base = std::make_shared<std::string>();
  auto arm = std::make_shared<std::string>("ur5");
  auto ig = std::make_shared<std::string>("bundle");
  auto seed = std::make_shared<std::uint64_t>(1);
  auto budget = std::make_shared<double>(120.0);
  auto config_file = std::make_shared<std::string>();
  auto m2s_threshold = std::make_shared<double>(planning::MoveToSeeParams{}.threshold);
  auto m2s_step = std::make_shared<double>(planning::MoveToSeeParams{}.step_length);
  auto m2s_moves = std::make_shared<int>(planning::MoveToSeeParams{}.max_moves);
  auto m2s_matching = std::make_shared<std::string>(planning::toString(planning::MoveToSeeParams{}.matching));
  auto m2s_step_mode = std::make_shared<std::string>(planning::toString(planning::MoveToSeeParams{}.step_mode));
  auto m2s_normalisation = std::make_shared<std::string>(planning::toString(planning::MoveToSeeParams{}.normalisation));
  auto out = std::make_shared<std::string>("out/run");
  auto name = std::make_shared<std::string>();
  auto planner_name = std::make_shared<std::string>();
  auto views = std::make_shared<bool>(false);
  options->add(*command);
  command->add_option("--planner", *planner, "combined | global | random | m2s")
      ->capture_default_str()
      ->check(CLI::IsMember({"combined", "global", "random", "m2s"}));
  command->add_option("--base", *base, "static | gantry (default: what the scene asks for, else static)")
      ->check(CLI::IsMember({"static", "gantry"}));
  command->add_option("--arm", *arm, "ur5 | ur5e")->capture_default_str()->check(CLI::IsMember({"ur5", "ur5e"}));
  command->add_option("--ig", *ig, "information gain: bundle (field-of-view rays) | single-ray (to the target)")
      ->capture_default_str()
      ->check(CLI::IsMember({"bundle", "single-ray"}));
  command->add_option("--seed", *seed, "seed of every random choice")->capture_default_str();
  command->add_option("--budget", *budget, "plan duration (s) after which the trial ends")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 1e6));
  command->add_option("--planner-config", *config_file,
                      "YAML with global planner parameters (see docs/global_planner.md)");
  command->add_option("--m2s-threshold", *m2s_threshold, "3D Move to See: step while delta exceeds this")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e6));
  command->add_option("--m2s-step", *m2s_step, "3D Move to See: camera step length (m)")
      ->capture_default_str()
      ->check(CLI::Range(0.001, 1.0));
  command->add_option("--m2s-moves", *m2s_moves, "3D Move to See: steps per global viewpoint")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  command->add_option("--name", *name, "scene name in summary.json and reports (default: the scenario or the world file's stem)");
  command->add_option("--planner-name", *planner_name, "planner name in summary.json and reports (default: --planner)");
  command->add_flag("--views", *views, "also write the colour image at every viewpoint into views/");
  command->add_option("--m2s-matching", *m2s_matching,
                      "3D Move to See: finding the target in the outer images: parallax | nearest-centre (the paper's)")
      ->capture_default_str()
      ->check(CLI::IsMember({"parallax", "nearest-centre"}));
  command->add_option("--m2s-step-mode", *m2s_step_mode,
                      "3D Move to See: orbit (around the target, keeping the distance) | gradient (along ∇f, the paper's)")
      ->capture_default_str()
      ->check(CLI::IsMember({"orbit", "gradient"}));
  command->add_option("--m2s-normalisation", *m2s_normalisation, "3D Move to See: Δf as relative | image-fraction")
      ->capture_default_str()
      ->check(CLI::IsMember({"relative", "image-fraction"}));
  command->add_option("--out", *out, "output folder")->capture_default_str();
  return [=]() {
    SceneOptions scene_options = *options;
    if (scene_options.world.empty() && scene_options.scenario.empty()) {
      scene_options.scenario = "paper-1";
    }
    scene::MeshLibrary meshes;
    const scene::Scene scene = scene::loadScene(scene_options.request(), meshes);
    sim::TrialConfig config;
    config.planner.kind = planning::parsePlannerKind(*planner, "--planner");
    if (!config_file->empty()) {
      config.planner.global = planning::GlobalPlannerParams::fromYaml(YamlField::loadFile(*config_file));
    }
    config.planner.global.gain.model = planning::parseGainModel(*ig, "--ig");
    config.planner.move_to_see.threshold = *m2s_threshold;
    config.planner.move_to_see.step_length = *m2s_step;
    config.planner.move_to_see.max_moves = *m2s_moves;
    config.planner.move_to_see.matching = planning::parseTargetMatching(*m2s_matching, "--m2s-matching");
    config.planner.move_to_see.step_mode = planning::parseStepMode(*m2s_step_mode, "--m2s-step-mode");
    config.planner.move_to_see.normalisation = planning::parseDeltaNormalisation(*m2s_normalisation, "--m2s-normalisation");
    config.seed = *seed;
    config.budget_s = *budget;
    config.arm = *arm;
    config.base = *base;
    config.planner_name = *planner_name;
    config.keep_views = *views;
    const std::string scene_name = !name->empty()                  ? *name
                                   : scene_options.world.empty() ? scene_options.scenario
                                                                 : std::filesystem::path(scene_options.world).stem().string();
    spdlog::info("trial: {} on {}, seed {}, budget {} s", *planner, scene_name, *seed, *budget);
    BudgetProgress progress;
    map::RoiMap final_map;
    const sim::TrialResult result =
        sim::runTrial(scene, config, [&](double done, double total) { progress.update(done, total); }, &final_map);
    progress.finish();
    sim::writeTrialOutputs(*out, result, config, scene_name, &final_map, &scene);
    const sim::TrialRow& last = result.rows.back();
    fmt::print("{} motions, {:.1f} s plan time, {:.1f} s wall ({}): detected ROIs {} / {}, covered ROI volume {:.3f}, "
               "surface coverage {:.3f}\n",
               result.rows.size() - 1, last.plan_duration_s, result.wall_time_s, result.end_reason,
               last.metrics.detected_rois, last.metrics.gt_fruits, last.metrics.covered_roi_volume,
               last.metrics.mean_surface_coverage);
    spdlog::info("wrote {}/metrics.csv, summary.json, trajectory.csv, timing.csv, map.ot, map.ply, overview.png{}", *out,
                 *views ? ", views/" : "");
    return 0;
  };
}

}  // namespace fruitcover::cli
