#include "fruitcover/planning/global_planner.hpp"

#include "fruitcover/core/config.hpp"

#include "fruitcover/core/error.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <limits>

namespace fruitcover::planning {

std::string toString(StepOutcome outcome) {
  switch (outcome) {
    case StepOutcome::Moved:
      return "moved";
    case StepOutcome::NoCandidates:
      return "no candidates";
    case StepOutcome::AllMotionsFailed:
      return "all motions failed";
    case StepOutcome::Retreated:
      return "retreated";
  }
  return "unknown";
}

std::string toString(StepStage stage) {
  switch (stage) {
    case StepStage::Near:
      return "near";
    case StepStage::Farther:
      return "farther";
    case StepStage::Retreat:
      return "retreat";
  }
  return "unknown";
}

GlobalPlannerParams GlobalPlannerParams::fromYaml(const YamlField& node) { return readCheckedParams<GlobalPlannerParams>(node); }

void GlobalPlannerParams::validate(const std::string& what) const {
  const auto check = [&](bool ok, const char* field, const char* expected) {
    if (!ok) {
      throw InputError(fmt::format("{}: {}: expected {}", what, field, expected));
    }
  };
  check(sampling.min_distance > 0.0 && sampling.min_distance <= sampling.max_distance, "min_distance",
        "0 < min_distance ≤ max_distance");
  check(gain.rays_x >= 1 && gain.rays_y >= 1, "rays_x", "at least one ray in each direction");
  // The gain of 200 candidates costs rays × candidates walks per step: 4096 rays (64 × 64) is
  // already 20× the default and keeps a step within seconds; beyond, a trial would not end.
  check(static_cast<long long>(gain.rays_x) * gain.rays_y <= 4096, "rays_x × rays_y", "at most 4096 rays (e.g. 64 × 64)");
  check(gain.range > 0.0, "range", "a range > 0");
  check(alpha >= 0.0, "alpha", "α ≥ 0");
  check(max_rounds >= 1, "max_rounds", "at least 1");
  check(!sampling_region || (sampling_region->max.array() > sampling_region->min.array()).all(), "sampling_region",
        "[xmin, ymin, zmin, xmax, ymax, zmax] with each max > min");
  check(!frontier_radius || *frontier_radius > 0.0, "frontier_radius", "a radius > 0 m, or ~ for everywhere");
  check(persist_min_gain >= 0.0, "persist_min_gain", "a gain ≥ 0");
  check(failed_goal_radius >= 0.0 && failed_goal_steps >= 0, "failed_goal_radius", "a radius ≥ 0 m and failed_goal_steps ≥ 0");
}

const std::vector<Viewpoint>& CandidateSet::chosen(double roi_threshold) const {
  return !roi.empty() && roi.front().utility > roi_threshold ? roi : exploration;
}

GlobalPlanner::GlobalPlanner(GlobalPlannerParams params, const sensor::CameraIntrinsics& camera, std::uint64_t seed)
    : params_(std::move(params)), camera_(camera), rng_(seed) {
  params_.validate("global planner parameters");
  if (!params_.sampling_region) {
    throw InputError("global planner parameters: sampling_region: not set (give the box where the plants stand)");
  }
}

void GlobalPlanner::score(std::vector<Viewpoint>& candidates, const GainEvaluator& gains, const RobotInterface& robot) const {
  const Vec3 camera = robot.cameraPose().translation();
  if (focus_) {
    // A focus is a stretch of one aisle: its views are taken from there, the far side's from
    // the other aisle's stretches.
    std::erase_if(candidates, [&](const Viewpoint& v) { return robot.transferSeconds(v.pose) > 0.0; });
  }
  std::vector<Pose> poses;
  std::vector<Vec3> targets;
  for (const Viewpoint& v : candidates) {
    poses.push_back(v.pose);
    targets.push_back(v.target);
  }
  const std::vector<double> ig = gains.gains(poses, targets);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    candidates[i].gain = ig[i];
    // The paper's cost is the camera's travel (m). A view only the other aisle reaches also costs
    // the change of aisle: each of its seconds counts as a metre, what the trolley drives in it.
    candidates[i].cost = (candidates[i].pose.translation() - camera).norm() +
                         kTransferMetresPerSecond * robot.transferSeconds(candidates[i].pose);
    candidates[i].utility = ig[i] - params_.alpha * candidates[i].cost;
  }
  // Stable: equal utilities keep their sampling order, so ties never depend on the sort.
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Viewpoint& a, const Viewpoint& b) { return a.utility > b.utility; });
}

GlobalPlanner::Frontiers GlobalPlanner::frontiers(const map::RoiMap& map, const Vec3& camera) const {
  const Aabb& region = *params_.sampling_region;
  if (focus_) {
    const Aabb general{region.min.cwiseMax(focus_->min), region.max.cwiseMin(focus_->max)};
    Frontiers found;
    found.roi = map.roiFrontiers(&*focus_);
    if ((general.max.array() > general.min.array()).all()) found.general = map.generalFrontiers(general);
    return found;
  }
  if (!params_.frontier_radius) {
    return Frontiers{map.roiFrontiers(), map.generalFrontiers(region)};
  }
  // Unbounded in z: a window is a stretch of the row, not a slice of it.
  constexpr double kTall = 1e4;
  for (double radius = *params_.frontier_radius;; radius *= 2.0) {
    const Aabb window{Vec3(camera.x() - radius, camera.y() - radius, -kTall), Vec3(camera.x() + radius, camera.y() + radius, kTall)};
    const bool whole = (window.min.head<2>().array() <= region.min.head<2>().array()).all() &&
                       (window.max.head<2>().array() >= region.max.head<2>().array()).all();
    Aabb general = region;
    general.min.head<2>() = general.min.head<2>().cwiseMax(window.min.head<2>());
    general.max.head<2>() = general.max.head<2>().cwiseMin(window.max.head<2>());
    Frontiers found;
    found.roi = map.roiFrontiers(&window);
    if ((general.max.array() > general.min.array()).all()) found.general = map.generalFrontiers(general);
    if (whole || !found.roi.empty() || !found.general.empty()) return found;
  }
}

CandidateSet GlobalPlanner::sample(const fruits::FruitMap& map, const RobotInterface& robot) {
  return sample(map, robot, frontiers(map.roi(), robot.cameraPose().translation()));
}

CandidateSet GlobalPlanner::sample(const fruits::FruitMap& fruit_map, const RobotInterface& robot,
                                   const Frontiers& frontiers) {
  const map::RoiMap& map = fruit_map.roi();
  CandidateSet set;
  set.roi_frontiers = frontiers.roi.size();
  set.general_frontiers = frontiers.general.size();
  {
    const ScopedPhase timer(set.times, Phase::Sampling);
    set.roi = sampleRoiTargeted(map, frontiers.roi, robot, params_.sampling, rng_, &set.roi_stats);
    if (params_.sampling.shape_attempts > 0) {
      const std::vector<Viewpoint> shaped =
          sampleShapeAware(map, fruit_map.fruitInstances(), robot, params_.sampling, rng_, &set.shape_stats);
      set.roi.insert(set.roi.end(), shaped.begin(), shaped.end());
    }
    set.exploration = sampleExploration(map, frontiers.general, robot, params_.sampling, rng_, &set.exploration_stats);
  }
  std::optional<GainEvaluator> gains;
  {
    const ScopedPhase timer(set.times, Phase::Proximity);
    gains.emplace(map, camera_, params_.gain);
  }
  const ScopedPhase timer(set.times, Phase::Gain);
  score(set.roi, *gains, robot);
  score(set.exploration, *gains, robot);
  return set;
}

GlobalPlanner::Frontiers GlobalPlanner::allFrontiers(const map::RoiMap& map) const {
  if (focus_) return frontiers(map, Vec3::Zero());  // the focus, wherever the camera is
  return Frontiers{map.roiFrontiers(), map.generalFrontiers(*params_.sampling_region)};
}

bool GlobalPlanner::failedBefore(const Vec3& camera) const {
  return std::any_of(failed_goals_.begin(), failed_goals_.end(), [&](const FailedGoal& failed) {
    return (failed.camera - camera).norm() <= params_.failed_goal_radius;
  });
}

template <class Pick, class Worth>
bool GlobalPlanner::tryRounds(const fruits::FruitMap& map, RobotInterface& robot, const Frontiers& frontiers,
                              StepStage stage, Pick&& pick, Worth&& worth, int& timed_out, StepReport& report) {
  report.stage = stage;
  for (int round = 1; round <= params_.max_rounds && timed_out < params_.max_timed_out_motions; ++round) {
    ++report.rounds;
    const auto start = std::chrono::steady_clock::now();
    const CandidateSet set = sample(map, robot, frontiers);
    report.sampling_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    report.times += set.times;
    report.roi_frontiers = set.roi_frontiers;
    report.general_frontiers = set.general_frontiers;
    report.roi_candidates = set.roi.size();
    report.exploration_candidates = set.exploration.size();
    report.candidates = pick(set);
    for (const Viewpoint& candidate : report.candidates) {
      if (timed_out >= params_.max_timed_out_motions) break;
      if (!worth(candidate)) break;  // sorted: nothing better follows
      if (failedBefore(candidate.pose.translation())) continue;
      ++report.motions_tried;
      const MotionResult motion = withoutThrowing([&] { return robot.moveTo(candidate.pose); });
      report.motion = motion;
      report.times.add(Phase::MotionPlanning, 1000.0 * motion.planning_s);
      if (motion.ok) {
        report.outcome = StepOutcome::Moved;
        report.chosen = candidate;
        report.motion_duration_s = motion.duration_s;
        report.message = fmt::format("{} viewpoint (utility {:.3f}, gain {:.3f}, {:.2f} m) after {} failed motion(s){}",
                                     toString(candidate.kind), candidate.utility, candidate.gain, candidate.cost,
                                     report.motions_failed,
                                     stage == StepStage::Farther ? ", farther: none near was worth its cost or reachable" : "");
        return true;
      }
      ++report.motions_failed;
      if (motion.timed_out) ++timed_out;
      if (params_.failed_goal_steps > 0) failed_goals_.push_back({candidate.pose.translation(), steps_});
      spdlog::debug("global: candidate {} ({}, utility {:.3f}) failed after {:.2f} s of planning: {}", report.motions_tried,
                    toString(stage), candidate.utility, motion.planning_s, motion.failure);
    }
  }
  return false;
}

bool GlobalPlanner::retreat(RobotInterface& robot, StepReport& report, std::string& why_not) const {
  report.stage = StepStage::Retreat;
  const std::string last_failure = report.motion.failure;
  const MotionResult motion = withoutThrowing([&] { return robot.retreat(); });
  report.times.add(Phase::MotionPlanning, 1000.0 * motion.planning_s);
  if (!motion.ok) {
    spdlog::debug("global: retreat failed: {}", motion.failure);
    why_not = motion.failure;
    return false;
  }
  report.outcome = StepOutcome::Retreated;
  report.motion = motion;
  report.motion_duration_s = motion.duration_s;
  report.message = fmt::format("retreat: {} candidate(s) in {} round(s) reached none (last: {})", report.motions_tried,
                               report.rounds, last_failure);
  return true;
}

StepReport GlobalPlanner::step(const fruits::FruitMap& map, RobotInterface& robot, bool exploration_only) {
  ++steps_;
  std::erase_if(failed_goals_, [&](const FailedGoal& failed) { return steps_ - failed.step > params_.failed_goal_steps; });
  StepReport report;
  // The map does not change within a step (only moves change it), so its frontiers serve every
  // sampling round.
  const auto frontier_start = std::chrono::steady_clock::now();
  const Frontiers near = this->frontiers(map.roi(), robot.cameraPose().translation());
  report.sampling_ms +=
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - frontier_start).count();
  report.times.add(Phase::Frontiers, report.sampling_ms);
  const double roi_threshold = exploration_only ? std::numeric_limits<double>::infinity() : params_.roi_utility_threshold;
  int timed_out = 0;
  // The paper's rule: the list its threshold picks, candidates above the minimum utility.
  const auto paper_list = [&](const CandidateSet& set) { return set.chosen(roi_threshold); };
  const auto worth_its_cost = [&](const Viewpoint& v) { return v.utility > params_.min_utility; };
  if (tryRounds(map, robot, near, StepStage::Near, paper_list, worth_its_cost, timed_out, report)) return report;
  if (params_.persist) {
    // Farther: every view that still sees something, from frontiers anywhere in the region,
    // best utility first (the nearest good views lead; a far one is taken only when none is near).
    const auto frontier_all = std::chrono::steady_clock::now();
    const Frontiers all = params_.frontier_radius && !focus_ ? allFrontiers(map.roi()) : near;
    const double all_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - frontier_all).count();
    report.sampling_ms += all_ms;
    report.times.add(Phase::Frontiers, all_ms);
    const auto any_list = [&](const CandidateSet& set) {
      std::vector<Viewpoint> list = exploration_only ? std::vector<Viewpoint>{} : set.roi;
      list.insert(list.end(), set.exploration.begin(), set.exploration.end());
      std::erase_if(list, [&](const Viewpoint& v) { return !(v.gain > params_.persist_min_gain); });
      std::stable_sort(list.begin(), list.end(), [](const Viewpoint& a, const Viewpoint& b) { return a.utility > b.utility; });
      return list;
    };
    const auto sees_something = [](const Viewpoint&) { return true; };
    if (tryRounds(map, robot, all, StepStage::Farther, any_list, sees_something, timed_out, report)) return report;
    // Views are left that the arm cannot reach from here: back the way it came, or to a clear
    // posture, and start again from there.
    std::string no_retreat;
    if (report.motions_tried > 0 && retreat(robot, report, no_retreat)) return report;
    if (report.motions_tried > 0) {
      report.outcome = StepOutcome::AllMotionsFailed;
      report.message = fmt::format("explored as far as this arm reaches: {} candidate(s) tried in {} round(s), none "
                                   "reachable (last: {}), and no retreat ({})",
                                   report.motions_tried, report.rounds, report.motion.failure, no_retreat);
      return report;
    }
  }
  report.outcome = report.motions_tried > 0 ? StepOutcome::AllMotionsFailed : StepOutcome::NoCandidates;
  if (report.motions_tried > 0) {
    report.message = fmt::format("{} candidate(s) tried in {} round(s), no motion found (last: {})", report.motions_tried,
                                 report.rounds, report.motion.failure);
  } else if (params_.persist) {
    report.message = fmt::format("nothing left to see from where this arm reaches: no candidate above utility {} near the "
                                 "camera and none with gain above {} in the region, in {} round(s) ({} ROI frontiers, {} "
                                 "general)",
                                 params_.min_utility, params_.persist_min_gain, report.rounds, report.roi_frontiers,
                                 report.general_frontiers);
  } else {
    report.message = fmt::format("no candidate above utility {} in {} round(s) ({} ROI frontiers, {} general)",
                                 params_.min_utility, report.rounds, report.roi_frontiers, report.general_frontiers);
  }
  return report;
}

}  // namespace fruitcover::planning
