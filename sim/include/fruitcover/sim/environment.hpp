#pragma once
/// @file
/// A step-by-step coverage environment for learning planners (the reset/step shape Gymnasium users
/// know): the action is a camera pose, an index into the global planner's sampled candidates, or
/// the configured planner's own step; a step plans and executes the motion on the simulated arm,
/// renders, inserts into the map and returns the new observation, the reward (the gain of a chosen
/// metric) and the plan-duration accounting. Seeded and deterministic, like trials.

#include "fruitcover/eval/metrics.hpp"
#include "fruitcover/planning/viewpoint_planner.hpp"
#include "fruitcover/scene/mesh_io.hpp"
#include "fruitcover/sim/simulated_robot.hpp"
#include "fruitcover/sim/trial.hpp"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace fruitcover::sim {

struct TrialCell;

/// What one environment step did.
struct EnvironmentStep {
  bool moved = false;
  std::string kind;     ///< pose | candidate | roi | exploration | m2s | random
  std::string message;  ///< why not, when it did not move; the planner's account otherwise
  double motion_duration_s = 0.0;
  double plan_duration_s = 0.0;  ///< summed since the reset
  double reward = 0.0;           ///< gain of the reward metric over the step
  bool truncated = false;        ///< the plan-duration budget is spent
  eval::Metrics metrics;         ///< after the step (ground truth: the simulator's, never the planner's)
};

/// The environment. Built once per scene (loading the scene and the arm's workspace); `reset`
/// starts a new episode.
class CoverageEnvironment {
 public:
  /// `config` as `fruitcover run` takes it; `reward_metric` names a metric of summary.json
  /// (covered_roi_volume, detected_fruits, mean_surface_coverage, ...). InputError on bad input.
  explicit CoverageEnvironment(TrialConfig config, std::string reward_metric = "covered_roi_volume");
  ~CoverageEnvironment();
  CoverageEnvironment(const CoverageEnvironment&) = delete;
  CoverageEnvironment& operator=(const CoverageEnvironment&) = delete;

  /// A new episode at the start pose with an empty map and the first observation integrated;
  /// `seed` replaces the configured trial seed (planner, motion planning, depth noise).
  void reset(std::optional<std::uint64_t> seed = std::nullopt);
  /// Moves to `camera` (planned around the structure and the map) and observes.
  EnvironmentStep stepTo(const Pose& camera);
  /// Moves to candidate `index` of `candidates()`.
  EnvironmentStep stepCandidate(std::size_t index);
  /// One step of the configured planner (Algorithm 1 for combined, ...).
  EnvironmentStep stepPlanner();

  /// The global planner's scored candidates at the current state (sampled once per state).
  const planning::CandidateSet& candidates();
  /// Candidates as one list: the ROI list then the exploration list, each best first.
  std::vector<planning::Viewpoint> candidateList();

  const TrialConfig& config() const { return config_; }
  const scene::Scene& scene() const { return scene_; }
  const scene::GroundTruth& truth() const { return truth_; }
  const map::RoiMap& map() const;
  /// The map with its fruit instances.
  const fruits::FruitMap& fruitMap() const;
  const planning::Observation& observation() const;
  Pose cameraPose() const;
  robot::Configuration configuration() const;
  double planDuration() const { return plan_duration_s_; }
  const eval::Metrics& metrics() const { return metrics_; }
  bool truncated() const { return plan_duration_s_ >= config_.trial.budget; }
  const std::string& rewardMetric() const { return reward_metric_; }
  std::uint64_t seed() const { return seed_; }

 private:
  EnvironmentStep finish(const std::string& kind, const planning::MotionResult& motion, const std::string& message);

  scene::MeshLibrary meshes_;  // before the scene, which it loads
  TrialConfig config_;
  scene::Scene scene_;
  scene::GroundTruth truth_;
  std::vector<robot::RobotModel> models_;  ///< the arm in each aisle
  std::vector<robot::Workspace> workspaces_;
  std::string reward_metric_;
  std::uint64_t seed_ = 0;
  std::unique_ptr<TrialCell> cell_;             ///< the episode's arm, renderer, cameras and planner
  std::unique_ptr<eval::Evaluator> evaluator_;
  std::optional<planning::CandidateSet> candidates_;
  eval::Metrics metrics_;
  double plan_duration_s_ = 0.0;
};

/// The value of `metric` (a summary.json metric name) in `metrics`; InputError naming it otherwise.
double metricValue(const eval::Metrics& metrics, const std::string& metric);

}  // namespace fruitcover::sim
