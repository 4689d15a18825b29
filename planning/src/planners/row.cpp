// row: the row planner (issue 36). Two levels, as FUEL and TARE split exploration: globally the
// row is cut into stretches along the rail (planning::RowStretches), visited in a sweep that does
// not drive back past done work unless a stretch's estimate says it pays; locally, within the
// stretch in work, first the stretch's station views that still see something, then the combined
// planner (global candidates with their frontiers limited to the stretch, and 3D Move to See).
// The stretch is left when its gain rate falls below what the next stretch is expected to give,
// or when it has taken its share of the budget left; every step's cost is bound by the stretch.

#include "fruitcover/planning/planner_registry.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <numeric>

namespace fruitcover::planning {
namespace {

/// What the planner keeps of one stretch beside RowStretches' state.
struct StretchWork {
  std::vector<Pose> views;  ///< its station views, made when it is first entered
  std::size_t next_view = 0;
  bool views_made = false;
};

/// The plan duration of station views so far (taken or passed over as seeing too little): what
/// the near aisle's stretches are expected to need of the budget before the far aisle's.
struct StationCost {
  double seconds = 0.0;     ///< Σ in-stretch plan duration of station views taken
  std::size_t passed = 0;   ///< station views taken or passed over

  /// Seconds per station view, once one was passed.
  std::optional<double> perView() const {
    if (passed == 0) return std::nullopt;
    return seconds / static_cast<double>(passed);
  }
};

class RowPlanner : public PlannerPolicy {
 public:
  PlannerStep step(PlannerCore& core, RobotInterface& robot, ObservationSource& cameras) override {
    if (!stretches_) begin(core, robot);
    if (current_ && shouldLeave(core)) leave(core, leave_reason_);
    for (std::size_t tries = 0; tries <= stretches_->stretches().size(); ++tries) {
      if (!current_ && !enterNext(core, robot)) break;
      PlannerStep out;
      if (coverStep(core, robot, cameras, out) || refineStep(core, robot, cameras, out)) {
        account(core, out);
        return out;
      }
      leave(core, out.message);
    }
    // No stretch promises anything: the combined planner over the whole region, so that the
    // trial does not end while the region still holds something to see.
    core.setFocus(std::nullopt);
    PlannerStep out = combinedStep(core, robot, cameras);
    out.message = "row: no stretch promises anything; whole region: " + out.message;
    if (out.moved) account(core, out);
    return out;
  }

 private:
  void begin(PlannerCore& core, const RobotInterface& robot) {
    const RowPlannerParams& p = core.params().row;
    p.validate("row planner parameters");
    stretches_.emplace(*core.params().global.sampling_region, robot.aisles(), p.stretches);
    work_.resize(stretches_->stretches().size());
    total_worth_ = totalWorth();
  }

  /// The stretches' estimates where the map changed (frontier work: timed as such).
  void updateStretches(PlannerCore& core) {
    const ScopedPhase timer(core.phaseTimes(), Phase::Frontiers);
    stretches_->update(core.map());
  }

  double totalWorth() const {
    const auto& all = stretches_->stretches();
    return std::accumulate(all.begin(), all.end(), 0.0, [](double sum, const Stretch& s) { return sum + s.estimate.worth; });
  }

  /// Enters the stretch the sweep goes to next; false when none promises anything.
  bool enterNext(PlannerCore& core, const RobotInterface& robot) {
    updateStretches(core);
    total_worth_ = totalWorth();
    const std::size_t from = last_ ? *last_ : stretches_->stretchAt(robot.aisle(), robot.cameraPose().translation().x());
    std::optional<std::size_t> next = last_ ? stretches_->next(from) : std::optional<std::size_t>(from);
    if (next && !last_ && stretches_->stretches()[*next].estimate.worth <= 0.0) next = stretches_->next(from);
    // A change of aisle that would leave less than its own time there is not made: the stretches
    // over there are given up and the sweep goes on in this aisle.
    while (next && !transferPays(core, robot, stretches_->stretches()[*next])) {
      spdlog::debug("row: stretch {} given up: the change of aisle would not pay", *next);
      stretches_->giveUp(*next);
      next = stretches_->next(from);
    }
    if (!next) return false;
    current_ = *next;
    stretches_->start(*current_);
    const Stretch& s = stretches_->stretches()[*current_];
    StretchWork& w = work_[*current_];
    if (!w.views_made) {
      w.views = stationViews(*core.params().global.sampling_region, core.params().sweep, s.x_min, s.x_max, s.aisle);
      w.views_made = true;
    }
    // The stretch's window across the row (all of it from one aisle, the nearer half from either
    // of two), the margin along it.
    Aabb focus = *core.params().global.sampling_region;
    focus.min.y() = s.window.min.y();
    focus.max.y() = s.window.max.y();
    focus.min.x() = s.x_min - core.params().row.focus_margin;
    focus.max.x() = s.x_max + core.params().row.focus_margin;
    core.setFocus(focus);
    entry_worth_ = s.estimate.worth;
    in_stretch_s_ = 0.0;
    cover_s_ = 0.0;
    cover_gain_ = 0.0;
    local_rate_.reset();
    combined_ = CombinedSteps{};  // a new stretch: 3D Move to See's count starts again
    pacing_ = pacingInputs(core, robot);
    const std::optional<double> need = nearAisleNeed(pacing_.here_left);
    need_known_ = need.has_value();
    allowance_s_ = allowance(core, pacing_, need);
    spdlog::debug("row: stretch {} ({:.2f}–{:.2f} m, worth {:.4f} m³) entered, allowance {:.1f} s (station views' need "
                  "{:.1f} s over {} stretches, {} views here, {} passed in {:.1f} s so far)",
                  *current_, s.x_min, s.x_max, s.estimate.worth, allowance_s_.value_or(-1.0), need.value_or(-1.0),
                  pacing_.here_left, w.views.size(), station_cost_.passed, station_cost_.seconds);
    return true;
  }

  /// The plan duration of a change of aisle to `stretch` from the aisle the trolley is in (0 in
  /// the same aisle).
  double transferTo(const PlannerCore& core, const RobotInterface& robot, const Stretch& stretch) const {
    if (stretch.aisle == robot.aisle()) return 0.0;
    const std::vector<Pose> there =
        stationViews(*core.params().global.sampling_region, core.params().sweep, stretch.x_min, stretch.x_max, stretch.aisle);
    return there.empty() ? 0.0 : robot.transferSeconds(there.front());
  }

  /// A change of aisle to `stretch` is made only when the budget left after it is at least the
  /// change's own time (always without a budget).
  bool transferPays(const PlannerCore& core, const RobotInterface& robot, const Stretch& stretch) const {
    const double transfer = transferTo(core, robot, stretch);
    const auto budget = core.planBudget();
    return transfer <= 0.0 || !budget || *budget - used_s_ - transfer >= transfer;
  }

  /// What the pacing of the stretch in work is computed from, as it stood when it was entered.
  struct PacingInputs {
    double left_s = 0.0;      ///< budget left less the change of aisle to the stretch
    double later_s = 0.0;     ///< the change of aisle still ahead after it (0: none, or made)
    double here_left = 0.0;   ///< stretches not done in its aisle, itself included (≥ 1)
    double other_left = 0.0;  ///< stretches not done ahead in the other aisle
  };

  /// The pacing's inputs for the stretch in work, from the trolley's aisle and the budget used.
  PacingInputs pacingInputs(const PlannerCore& core, const RobotInterface& robot) const {
    const auto& all = stretches_->stretches();
    const Stretch& here = all[*current_];
    PacingInputs in;
    std::optional<std::size_t> first_other;
    for (std::size_t k = *current_; k < all.size(); ++k) {
      if (all[k].state == StretchState::Done || all[k].state == StretchState::GivenUp) continue;
      if (all[k].aisle == here.aisle) {
        in.here_left += 1.0;
      } else {
        in.other_left += 1.0;
        if (!first_other) first_other = k;
      }
    }
    in.here_left = std::max(1.0, in.here_left);  // the stretch in work is never done while in work
    in.left_s = std::max(0.0, core.planBudget().value_or(0.0) - used_s_ - transferTo(core, robot, here));
    // The change of aisle still ahead is seen from the stretch's aisle: the trolley will be there.
    if (first_other && here.aisle == robot.aisle()) in.later_s = transferTo(core, robot, all[*first_other]);
    return in;
  }

  /// Pacing: the stretch in work's share of the budget left (none without a budget), over the
  /// stretches not done from here on in its aisle and, weighted by far_aisle_share, in the other
  /// when the other's share would at least pay for the change of aisle (which is not shared).
  /// The other aisle's share is at most what is left once this aisle's stretches have had
  /// near_aisle_need × what their station views are expected to take (`need`, when known).
  std::optional<double> allowance(const PlannerCore& core, const PacingInputs& in, std::optional<double> need) const {
    if (!core.planBudget()) return std::nullopt;
    const RowPlannerParams& p = core.params().row;
    if (in.other_left > 0.0) {
      const double weight = p.far_aisle_share * in.other_left;
      const double shared = std::max(0.0, in.left_s - in.later_s);
      double other_s = shared * weight / (in.here_left + weight);
      if (need) other_s = std::min(other_s, std::max(0.0, shared - p.near_aisle_need * *need));
      if (other_s >= in.later_s && other_s > 0.0) return p.pacing * (shared - other_s) / in.here_left;
    }
    return p.pacing * in.left_s / in.here_left;
  }

  /// What the station views of `stretches` stretches like the one in work are expected to take
  /// (s), from the station views passed so far; none before one was.
  std::optional<double> nearAisleNeed(double stretches) const {
    const auto per_view = station_cost_.perView();
    if (!per_view) return std::nullopt;
    return stretches * static_cast<double>(work_[*current_].views.size()) * *per_view;
  }

  void leave(PlannerCore& core, const std::string& why) {
    if (!current_) return;
    const Stretch& s = stretches_->stretches()[*current_];
    // What a fresh stretch gives per second per m³ it promised: the next stretch's expected rate.
    if (cover_s_ > 0.0 && entry_worth_ > 0.0) {
      rate_per_worth_sum_ += cover_gain_ / cover_s_ / entry_worth_;
      ++rate_samples_;
    }
    spdlog::debug("row: stretch {} ({:.2f}–{:.2f} m) left after {:.1f} s: {}", *current_, s.x_min, s.x_max, in_stretch_s_, why);
    stretches_->finish(*current_);
    last_ = current_;
    current_.reset();
    core.setFocus(std::nullopt);
  }

  /// The stretch's next station view that still sees something, when one is left.
  bool coverStep(PlannerCore& core, RobotInterface& robot, ObservationSource& cameras, PlannerStep& out) {
    StretchWork& w = work_[*current_];
    if (w.next_view >= w.views.size()) return false;
    const std::size_t first = w.next_view;
    const bool moved = takeStationView(core, robot, cameras, w, out);
    station_cost_.passed += w.next_view - first;
    return moved;
  }

  bool takeStationView(PlannerCore& core, RobotInterface& robot, ObservationSource& cameras, StretchWork& w,
                       PlannerStep& out) {
    const GainEvaluator gains = [&] {
      const ScopedPhase timer(core.phaseTimes(), Phase::Proximity);
      return core.gains();
    }();
    for (; w.next_view < w.views.size(); ++w.next_view) {
      const Pose& view = w.views[w.next_view];
      if (!robot.inWorkspace(view.translation()) || !robot.reachable(view)) continue;
      const double gain = [&] {
        const ScopedPhase timer(core.phaseTimes(), Phase::Gain);
        return gains.gain(view, view.translation() + view.linear().col(0));
      }();
      if (!(gain >= core.params().row.cover_min_gain)) continue;
      const MotionResult motion = core.moveAndObserve(robot, cameras, view);
      out.motion = motion;
      if (!motion.ok) continue;
      out.moved = true;
      out.kind = ViewpointKind::Sweep;
      out.message = fmt::format("row: stretch {} station view {} of {} (gain {:.3f})", *current_, w.next_view + 1,
                                w.views.size(), gain);
      ++w.next_view;
      out.camera = robot.cameraPose();
      covering_ = true;
      return true;
    }
    return false;
  }

  /// One step of the combined planner within the stretch.
  bool refineStep(PlannerCore& core, RobotInterface& robot, ObservationSource& cameras, PlannerStep& out) {
    out = combinedStep(core, robot, cameras);
    out.message = fmt::format("row: stretch {}: {}", *current_, out.message);
    covering_ = false;
    return out.moved;
  }

  /// The paper's Algorithm 1 (as the combined planner), on the global planner's focus.
  PlannerStep combinedStep(PlannerCore& core, RobotInterface& robot, ObservationSource& cameras) {
    return combined_.step(core, robot, cameras);
  }

  /// Books a step's plan duration and gain.
  void account(PlannerCore& core, const PlannerStep& out) {
    // A change of aisle is the sweep's cost, paid once on entering the far aisle, not the
    // stretch's: neither its share of the budget nor its rate counts it.
    const double in_stretch = std::max(0.0, out.motion.duration_s - out.motion.transfer_s);
    const double seconds = std::max(in_stretch, 1e-3);
    used_s_ += out.motion.duration_s;
    updateStretches(core);
    const double worth = totalWorth();
    const double gain = std::max(0.0, total_worth_ - worth);
    total_worth_ = worth;
    if (!current_) return;
    in_stretch_s_ += in_stretch;
    // Entered before any station view was passed (the first stretch): paced again, from the
    // inputs it was entered with, as soon as the station views' cost is known.
    if (!need_known_) {
      const std::optional<double> need = nearAisleNeed(pacing_.here_left);
      need_known_ = need.has_value();
      if (need_known_) allowance_s_ = allowance(core, pacing_, need);
    }
    if (covering_) {
      station_cost_.seconds += in_stretch;
      cover_s_ += in_stretch;
      cover_gain_ += gain;
    } else {
      const double rate = gain / seconds;
      // Over the last steps: one 3D Move to See step that sees little does not end a stretch.
      local_rate_ = local_rate_ ? 0.5 * *local_rate_ + 0.5 * rate : rate;
    }
  }

  /// The pacing and rate rules; leave_reason_ says which holds.
  bool shouldLeave(const PlannerCore& core) {
    if (allowance_s_ && in_stretch_s_ >= *allowance_s_) {
      leave_reason_ = fmt::format("its share of the budget ({:.1f} s) is spent", *allowance_s_);
      return true;
    }
    if (covering_ || !local_rate_) return false;
    // What a fresh stretch gives per second per m³ it promises: learnt from the station views of
    // the stretches left so far, or of this one before any was left.
    const double per_worth = rate_samples_ > 0                          ? rate_per_worth_sum_ / rate_samples_
                             : cover_s_ > 0.0 && entry_worth_ > 0.0 ? cover_gain_ / cover_s_ / entry_worth_
                                                                     : 0.0;
    const std::optional<std::size_t> next = stretches_->next(*current_);
    if (!next || per_worth <= 0.0) return false;
    const double expected = stretches_->stretches()[*next].estimate.worth * per_worth;
    if (*local_rate_ < core.params().row.move_on_ratio * expected) {
      leave_reason_ = fmt::format("its rate {:.2e} m³/s fell below the next stretch's {:.2e}", *local_rate_, expected);
      return true;
    }
    return false;
  }

  std::optional<RowStretches> stretches_;  ///< made on the first step, from the sampling region
  std::vector<StretchWork> work_;
  std::optional<std::size_t> current_;  ///< the stretch in work
  std::optional<std::size_t> last_;     ///< the stretch left last
  double total_worth_ = 0.0;            ///< Σ worth over the stretches at the last update
  double used_s_ = 0.0;                 ///< plan duration of this planner's motions
  double in_stretch_s_ = 0.0;
  double entry_worth_ = 0.0;
  double cover_s_ = 0.0;
  double cover_gain_ = 0.0;
  bool covering_ = false;  ///< the last step was a station view
  std::optional<double> local_rate_;
  std::optional<double> allowance_s_;
  PacingInputs pacing_;      ///< the stretch in work's, at its entry
  bool need_known_ = false;  ///< its allowance counted the station views' cost
  double rate_per_worth_sum_ = 0.0;  ///< Σ over left stretches of their station views' gain / s / worth at entry
  int rate_samples_ = 0;
  StationCost station_cost_;  ///< over all stretches so far
  CombinedSteps combined_;  ///< Algorithm 1 within the stretch in work
  std::string leave_reason_;
};

}  // namespace

PlannerInfo rowPlanner() {
  return {"row",
          "a whole row: stretches along the rail in a sweep, each seen from its stations, then the combined planner "
          "within it until its rate falls below the next stretch's",
          {"global_planner", "move_to_see", "sweep", "row"}, true, [] { return std::make_unique<RowPlanner>(); }, true};
}

}  // namespace fruitcover::planning
