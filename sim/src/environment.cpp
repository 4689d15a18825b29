#include "fruitcover/sim/environment.hpp"

#include "fruitcover/sim/trial_cell.hpp"

#include "fruitcover/core/error.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/scene/scenarios.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace fruitcover::sim {

double metricValue(const eval::Metrics& metrics, const std::string& metric) {
  const nlohmann::json values = metricsJson(metrics);
  const auto it = values.find(metric);
  if (it == values.end() || !it->is_number()) {
    std::string names;
    for (const auto& [name, value] : values.items()) {
      if (value.is_number()) names += (names.empty() ? "" : ", ") + name;
    }
    throw InputError(fmt::format("reward metric '{}': expected one of {}", metric, names));
  }
  return it->get<double>();
}

namespace {

TrialConfig resolved(const scene::Scene& scene, TrialConfig config) { return resolveTrialConfig(scene, std::move(config)); }

}  // namespace

CoverageEnvironment::CoverageEnvironment(TrialConfig config, std::string reward_metric)
    : config_(std::move(config)),
      scene_(scene::loadScene(config_.scene.request("the environment's configuration"), meshes_)),
      truth_(scene::extractGroundTruth(scene_)),
      models_(trialRobots(resolved(scene_, config_))),
      workspaces_(trialWorkspaces(models_)),
      reward_metric_(std::move(reward_metric)) {
  config_ = resolved(scene_, config_);
  checkTrial(scene_, config_);  // every check a trial makes (`run --check`), before the first step
  (void)metricValue(eval::Metrics{}, reward_metric_);  // a bad name fails here, not in the first step
  reset();
}

CoverageEnvironment::~CoverageEnvironment() = default;

void CoverageEnvironment::reset(std::optional<std::uint64_t> seed) {
  seed_ = seed.value_or(config_.trial.seed);
  cell_.reset();  // the old episode's cell goes before the new one is made
  cell_ = std::make_unique<TrialCell>(scene_, truth_, config_, models_, workspaces_, seed_);
  cell_->planner.start(cell_->robot, cell_->cameras);
  evaluator_ = std::make_unique<eval::Evaluator>(truth_, cell_->planner.map().resolution());
  metrics_ = evaluator_->evaluate(cell_->planner.fruitMap());
  candidates_.reset();
  plan_duration_s_ = 0.0;
}

EnvironmentStep CoverageEnvironment::finish(const std::string& kind, const planning::MotionResult& motion,
                                            const std::string& message) {
  EnvironmentStep out;
  out.moved = motion.ok;
  out.kind = kind;
  out.message = message;
  if (motion.ok) {
    candidates_.reset();
    plan_duration_s_ += motion.duration_s;
    out.motion_duration_s = motion.duration_s;
    const double before = metricValue(metrics_, reward_metric_);
    metrics_ = evaluator_->evaluate(cell_->planner.fruitMap());
    out.reward = metricValue(metrics_, reward_metric_) - before;
  }
  out.plan_duration_s = plan_duration_s_;
  out.truncated = truncated();
  out.metrics = metrics_;
  return out;
}

EnvironmentStep CoverageEnvironment::stepTo(const Pose& camera) {
  if (!camera.matrix().allFinite()) throw InputError("action: the camera pose is not finite");
  const planning::MotionResult motion = cell_->planner.moveAndObserve(cell_->robot, cell_->cameras, camera);
  return finish("pose", motion, motion.ok ? "moved to the pose" : motion.failure);
}

EnvironmentStep CoverageEnvironment::stepCandidate(std::size_t index) {
  const std::vector<planning::Viewpoint> list = candidateList();
  if (index >= list.size()) {
    throw InputError(fmt::format("action: candidate {} of {} (indices 0…{})", index, list.size(),
                                 list.empty() ? 0 : list.size() - 1));
  }
  const planning::Viewpoint chosen = list[index];
  const planning::MotionResult motion = cell_->planner.moveAndObserve(cell_->robot, cell_->cameras, chosen.pose);
  return finish(planning::toString(chosen.kind), motion,
                motion.ok ? fmt::format("candidate {} ({}, utility {:.3f})", index, planning::toString(chosen.kind),
                                        chosen.utility)
                          : motion.failure);
}

EnvironmentStep CoverageEnvironment::stepPlanner() {
  const planning::PlannerStep step = cell_->planner.step(cell_->robot, cell_->cameras);
  planning::MotionResult motion = step.motion;
  motion.ok = step.moved;
  return finish(step.moved ? planning::toString(step.kind) : "none", motion, step.message);
}

const planning::CandidateSet& CoverageEnvironment::candidates() {
  if (!candidates_) candidates_ = cell_->planner.sampleCandidates(cell_->robot);
  return *candidates_;
}

std::vector<planning::Viewpoint> CoverageEnvironment::candidateList() {
  const planning::CandidateSet& set = candidates();
  std::vector<planning::Viewpoint> list = set.roi;
  list.insert(list.end(), set.exploration.begin(), set.exploration.end());
  return list;
}

const map::RoiMap& CoverageEnvironment::map() const { return cell_->planner.map(); }
const fruits::FruitMap& CoverageEnvironment::fruitMap() const { return cell_->planner.fruitMap(); }
const planning::Observation& CoverageEnvironment::observation() const { return cell_->planner.lastObservation(); }
Pose CoverageEnvironment::cameraPose() const { return cell_->robot.cameraPose(); }
robot::Configuration CoverageEnvironment::configuration() const { return cell_->robot.configuration(); }

}  // namespace fruitcover::sim
