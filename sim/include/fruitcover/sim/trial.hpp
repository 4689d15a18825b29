#pragma once
/// @file
/// One trial: a planner drives the simulated arm and cameras until the summed trajectory duration
/// reaches the budget (REFERENCE §7: 120 s of plan duration, not wall time), with the metrics
/// logged after every executed motion.

#include "fruitcover/eval/metrics.hpp"
#include "fruitcover/planning/viewpoint_planner.hpp"
#include "fruitcover/scene/scene.hpp"
#include "fruitcover/sim/simulated_robot.hpp"

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace fruitcover::sim {

/// What a trial runs.
struct TrialConfig {
  planning::PlannerParams planner;
  robot::PlannerSettings motion;
  double budget_s = 120.0;        ///< plan duration at which the trial ends
  std::uint64_t seed = 1;
  /// Consecutive steps without a motion before the trial ends early (the map has nothing left
  /// worth a move, or nothing is reachable); the metrics then stay as they are to the budget.
  int max_idle_steps = 10;
  std::string arm = "ur5";        ///< ur5 | ur5e
  std::string base;               ///< "static" | "gantry" | "" (the scene's)
  std::string planner_name;       ///< the name reports group the trial by ("": the planner kind)
  bool keep_views = false;        ///< keep the colour image at every viewpoint (views/ of the outputs)
};

/// One row of metrics.csv: the state after an executed motion (row 0: the start view).
struct TrialRow {
  int step = 0;
  std::string kind;               ///< start | roi | exploration | m2s | random
  double motion_duration_s = 0.0;
  double motion_length = 0.0;     ///< joint-space L1 of this motion
  double plan_duration_s = 0.0;   ///< summed so far
  double plan_length = 0.0;       ///< summed so far
  double wall_time_s = 0.0;       ///< since the trial started (timing.csv, not metrics.csv)
  double m2s_delta = 0.0;
  double m2s_area_before = 0.0;   ///< centre image target area (fraction) before / after a 3DMTS step
  double m2s_area_after = 0.0;
  /// Ground-truth check of a 3DMTS step: the fruit under the centre image's target (the largest
  /// contour before the step; 0 if none) and how many of its pixels the centre image shows before
  /// and after the step. It tells a step that revealed the target from one where the detector's
  /// largest contour switched to another fruit.
  int m2s_fruit = 0;
  int m2s_fruit_px_before = 0;
  int m2s_fruit_px_after = 0;
  eval::Metrics metrics;
  Pose camera = Pose::Identity();
  robot::Configuration configuration;
  std::vector<std::uint8_t> view_png;  ///< the colour image here, PNG-encoded (when keep_views)
};

/// Everything a trial produced.
struct TrialResult {
  std::vector<TrialRow> rows;
  std::string end_reason;         ///< "budget" or why it stopped early
  double wall_time_s = 0.0;
  int steps = 0;                  ///< planner steps, including those without a motion
};

/// Runs one trial on `scene` (ground truth for the metrics only; the planner never sees it).
/// `progress(plan_duration_s, budget_s)` is called after every step when set; the final map is
/// moved into `final_map` when it is not null. Seeds OMPL's process-wide generator: run one trial
/// per process for reproducible results (the experiment runner does).
TrialResult runTrial(const scene::Scene& scene, const TrialConfig& config,
                     const std::function<void(double, double)>& progress = {}, map::RoiMap* final_map = nullptr);

/// The sampling region the planner is given: the plants' bounds grown by 10 cm sideways and up
/// (standing in for the region a user configures for a real row).
Aabb samplingRegionFor(const scene::Scene& scene);

/// Writes metrics.csv (deterministic: the same seed gives the same bytes), timing.csv (wall
/// times), trajectory.csv, the map when given (map.ot, map.ply), overview.png when the scene is
/// given too, views/step-NNN.png for rows with a view and, last, summary.json into `dir`, each
/// atomically.
void writeTrialOutputs(const std::filesystem::path& dir, const TrialResult& result, const TrialConfig& config,
                       const std::string& scene_name, const map::RoiMap* map, const scene::Scene* scene = nullptr);

/// metrics.csv's text (exposed for tests of byte-for-byte reproducibility).
std::string metricsCsv(const TrialResult& result);

}  // namespace fruitcover::sim
