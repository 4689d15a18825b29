#pragma once
/// @file
/// The global viewpoint planner (paper sections "ROI Targeted Sampling" to "Viewpoint Selection"):
/// sample candidates at ROI frontiers and general frontiers, score them by U = IG − α·C, take the
/// ROI list when its best utility exceeds a threshold, else the exploration list, and try the
/// candidates best first until the robot's motion planner succeeds.

#include "fruitcover/core/phase_times.hpp"
#include "fruitcover/core/rng.hpp"
#include "fruitcover/core/parameters.hpp"
#include "fruitcover/fruits/fruit_map.hpp"
#include "fruitcover/planning/information_gain.hpp"
#include "fruitcover/planning/interfaces.hpp"
#include "fruitcover/planning/samplers.hpp"
#include "fruitcover/planning/viewpoint.hpp"

#include <optional>
#include <string>
#include <vector>

namespace fruitcover::planning {

/// All numbers of the global planner, with the REFERENCE §5 defaults.
struct GlobalPlannerParams {
  SamplingParams sampling;
  GainParams gain;
  double alpha = 0.2;                  ///< U = IG − α·C, C in metres
  double roi_utility_threshold = 0.2;  ///< ROI list used when its best utility exceeds this
  double min_utility = 0.0;            ///< candidates at or below this are never tried
  int max_rounds = 3;                  ///< sampling rounds per step before giving up
  /// Candidates whose motion planning ran out of its time limit, per step, before the step gives
  /// up: each costs the whole limit, and a goal RRTConnect cannot reach in it is almost always
  /// enclosed by the plants (successful plans take ≤ 3 s, most ≤ 0.1 s; docs/performance.md).
  int max_timed_out_motions = 2;
  /// Where general frontiers count (the plants' region); ROI frontiers are taken everywhere. Not
  /// set: a trial takes the plants' bounds grown by 10 cm sideways and up; a real robot must set it.
  std::optional<Aabb> sampling_region;
  /// Frontiers (ROI and general) count only within this distance of the camera along x and y, a
  /// window that keeps a step's cost bound by what is near the arm on a row of any length; when
  /// the window holds none, it doubles until it holds some or the whole region. Not set: the
  /// whole map. 4 m holds the paper's plant regions from every camera position (ROI voxels
  /// farther away, e.g. false ones on a room's far wall, are left out).
  std::optional<double> frontier_radius = 4.0;
  /// What a step does when the paper's rule moves nowhere (no candidate worth its cost, or none
  /// the motion planner reaches): look farther — frontiers anywhere in the sampling region, and
  /// every candidate that still sees something (gain above persist_min_gain), best utility first
  /// — then retreat to a posture clear of the plants and start again from there. Without it a
  /// trial ends while unseen space is left (docs/reliability.md: trials that give up).
  bool persist = true;
  /// The least gain a candidate needs to be tried when none is worth its cost: below it a view
  /// adds less than a hundredth of a ray's worth of unknown space.
  double persist_min_gain = 0.01;
  /// Camera goals the motion planner failed to reach are not tried again within this distance for
  /// failed_goal_steps steps: a goal enclosed by leaves stays enclosed, and each timed-out attempt
  /// costs the planner's whole time limit.
  double failed_goal_radius = 0.05;
  int failed_goal_steps = 10;

  /// The fields as a planner configuration names them (flat: the sampling and gain settings too).
  template <class Archive>
  void serialize(Archive& a) {
    a.visit("roi_attempts", sampling.roi_attempts, "ROI-targeted draws per sampling round", Range{0, 100000});
    a.visit("exploration_targets", sampling.exploration_targets, "distinct general frontiers per sampling round",
            Range{0, 100000});
    a.visit("min_distance", sampling.min_distance, "closest camera distance from its target (m)", Range{0.0, 10.0});
    a.visit("max_distance", sampling.max_distance, "farthest camera distance from its target (m)", Range{0.0, 10.0});
    a.visit("shape_attempts", sampling.shape_attempts,
            "shape-aware draws per sampling round: cameras facing a fitted fruit's unseen side (0: none)", Range{0, 100000});
    a.visit("shape_max_seen", sampling.shape_max_seen,
            "shape-aware draws aim at fruits with at most this share of their surface seen", Range{0.0, 1.0});
    a.visit("gain", gain.model, "information gain over the field of view's rays or one ray to the target");
    a.visit("rays_x", gain.rays_x, "rays across the image (bundle gain)", Range{1, 4096});
    a.visit("rays_y", gain.rays_y, "rays down the image (bundle gain)", Range{1, 4096});
    a.visit("range", gain.range, "depth where every gain ray ends (m)", Range{0.01, 100.0});
    a.visit("alpha", alpha, "cost weight of U = IG − α·C (C in metres)", Range{0.0, 1000.0});
    a.visit("roi_utility_threshold", roi_utility_threshold, "the ROI list is used when its best utility exceeds this",
            Range{-1000.0, 1000.0});
    a.visit("min_utility", min_utility, "candidates at or below this utility are never tried", Range{-1000.0, 1000.0});
    a.visit("max_rounds", max_rounds, "sampling rounds per step before giving up", Range{1, 1000});
    a.visit("max_timed_out_motions", max_timed_out_motions,
            "candidates per step whose motion planning may run out of time before the step gives up", Range{1, 100000});
    a.visit("sampling_region", sampling_region,
            "box where general frontiers count; ~ = the plants' bounds grown by 10 cm sideways and up");
    a.visit("frontier_radius", frontier_radius,
            "frontiers count within this x and y distance of the camera (m), doubled while none is there; ~ = everywhere",
            Range{0.1, 1e4});
    a.visit("persist", persist,
            "when no candidate is worth its cost or reachable: try views that still see something anywhere in the "
            "region, then retreat, before a step gives up (false: the paper's rule)");
    a.visit("persist_min_gain", persist_min_gain, "least gain of a view tried when none is worth its cost (persist)",
            Range{0.0, 1.0});
    a.visit("failed_goal_radius", failed_goal_radius,
            "camera goals the motion planner failed to reach are not tried again within this distance (m)", Range{0.0, 10.0});
    a.visit("failed_goal_steps", failed_goal_steps, "for this many steps (0: always tried again)", Range{0, 100000});
  }
  /// Reads a global planner parameter file (the fields above); errors name the file and field.
  static GlobalPlannerParams fromYaml(const YamlField& node);
  /// Throws InputError naming `what` (the file or section the values came from) and the field for
  /// values that do not fit together.
  void validate(const std::string& what) const;
};

/// What one planning step did.
enum class StepOutcome {
  Moved,            ///< a candidate was reached
  NoCandidates,     ///< every round found no candidate above the minimum utility
  AllMotionsFailed, ///< candidates existed but the motion planner reached none of them
  Retreated,        ///< no candidate was reached; the arm retreated to a posture clear of the plants
};

/// Which rule of a step found its motion.
enum class StepStage {
  Near,     ///< the paper's rule: U = IG − α·C above min_utility, frontiers near the camera
  Farther,  ///< persist: any view that still sees something, frontiers anywhere in the region
  Retreat,  ///< persist: the robot's retreat posture
};

std::string toString(StepStage stage);

std::string toString(StepOutcome outcome);

/// A report of one planning step, for logs, metrics and tests.
struct StepReport {
  StepOutcome outcome = StepOutcome::NoCandidates;
  StepStage stage = StepStage::Near;  ///< the last rule the step tried
  std::optional<Viewpoint> chosen;  ///< the viewpoint reached
  /// The list the last round tried from, best first (for displays: RViz markers, the viewer).
  std::vector<Viewpoint> candidates;
  MotionResult motion;              ///< the successful motion (or the last failure)
  std::size_t roi_frontiers = 0;
  std::size_t general_frontiers = 0;
  std::size_t roi_candidates = 0;
  std::size_t exploration_candidates = 0;
  std::size_t motions_tried = 0;
  std::size_t motions_failed = 0;
  int rounds = 0;
  double motion_duration_s = 0.0;   ///< trajectory time of the executed motion
  double sampling_ms = 0.0;         ///< frontiers, sampling and gains, summed over rounds
  PhaseTimes times;                 ///< the same by phase, with the motion planning of every candidate tried
  std::string message;              ///< what happened, in one line
};

/// Scored candidates of one sampling round.
struct CandidateSet {
  PhaseTimes times;                    ///< sampling, proximity grid and gains of this round
  std::vector<Viewpoint> roi;          ///< sorted by utility, best first
  std::vector<Viewpoint> exploration;  ///< sorted by utility, best first
  std::size_t roi_frontiers = 0;
  std::size_t general_frontiers = 0;
  SamplingStats roi_stats;
  SamplingStats shape_stats;  ///< the shape-aware draws (their candidates join `roi`)
  SamplingStats exploration_stats;

  /// The list the paper's rule picks: ROI when its best utility exceeds `roi_threshold`.
  const std::vector<Viewpoint>& chosen(double roi_threshold) const;
};

/// The global planner. Holds its seeded generator, so the same seed, map and robot give the same
/// choices whatever the thread count.
class GlobalPlanner {
 public:
  GlobalPlanner(GlobalPlannerParams params, const sensor::CameraIntrinsics& camera, std::uint64_t seed);

  /// The frontiers a sampling round draws its targets from.
  struct Frontiers {
    std::vector<map::Key> roi;
    std::vector<map::Key> general;  ///< inside the sampling region
  };

  /// The frontiers near `camera`: within the frontier window (frontier_radius, doubled while
  /// the window holds no frontier), general ones also within the sampling region.
  Frontiers frontiers(const map::RoiMap& map, const Vec3& camera) const;

  /// Samples and scores one round of candidates on `map` from the robot's current camera.
  CandidateSet sample(const fruits::FruitMap& map, const RobotInterface& robot);
  /// The same with frontiers already found on this map.
  CandidateSet sample(const fruits::FruitMap& map, const RobotInterface& robot, const Frontiers& frontiers);
  /// One step of the paper's selection loop: sample, pick the list, try candidates best first
  /// until a motion succeeds; sample again (up to max_rounds) when none above the minimum
  /// utility is left; then, with `persist`, look farther and retreat (see the parameter). With
  /// `exploration_only` the ROI list is never taken. Never throws for an empty map, no frontiers
  /// or no reachable candidate: the outcome says so.
  StepReport step(const fruits::FruitMap& map, RobotInterface& robot, bool exploration_only = false);

  const GlobalPlannerParams& params() const { return params_; }

  /// Limits every later step's frontiers (ROI and general, the persist stage's too) to `box`, a
  /// row planner's stretch, so that a step's cost is bound by the box, not by the row, and its
  /// views to those reached without a change of aisle; none: the frontier window as configured.
  void setFocus(std::optional<Aabb> box) { focus_ = box; }
  const std::optional<Aabb>& focus() const { return focus_; }

 private:
  /// Metres of camera travel a second of a change of aisle weighs as in a candidate's cost: what
  /// the rail trolley (1 m/s) drives in it.
  static constexpr double kTransferMetresPerSecond = 1.0;

  void score(std::vector<Viewpoint>& candidates, const GainEvaluator& gains, const RobotInterface& robot) const;
  /// Frontiers of the whole sampling region, whatever the window.
  Frontiers allFrontiers(const map::RoiMap& map) const;
  /// Sampling rounds on `frontiers`, each trying `pick(round's candidates)` best first while
  /// `worth` holds; true when a motion succeeded (`report` says which).
  template <class Pick, class Worth>
  bool tryRounds(const fruits::FruitMap& map, RobotInterface& robot, const Frontiers& frontiers, StepStage stage,
                 Pick&& pick, Worth&& worth, int& timed_out, StepReport& report);
  bool failedBefore(const Vec3& camera) const;
  /// Asks the robot to retreat; true (and `report` says so) when it did, else `why_not` says why.
  bool retreat(RobotInterface& robot, StepReport& report, std::string& why_not) const;

  /// A camera goal the motion planner did not reach, and the step that tried it.
  struct FailedGoal {
    Vec3 camera;
    long long step = 0;
  };

  GlobalPlannerParams params_;
  sensor::CameraIntrinsics camera_;
  Rng rng_;
  long long steps_ = 0;                 ///< steps taken (the clock of failed_goals_)
  std::vector<FailedGoal> failed_goals_;  ///< of the last failed_goal_steps steps
  std::optional<Aabb> focus_;            ///< setFocus
};

}  // namespace fruitcover::planning
