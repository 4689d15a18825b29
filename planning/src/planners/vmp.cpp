// vmp: the published row planner as a peer (issue 36), written from its paper's description
// (Zaenker et al., IROS 2023, "Graph-based view motion planning for fruit detection") and not
// from its code. A graph of sampled views — targets on ROI frontiers, occupied-space frontiers
// and unknown space in about 0.5 : 0.3 : 0.2, each view 0.3–0.6 m from its target looking at it,
// dropped when too like a view already in the graph — with edges to each view's k = 5 nearest;
// a best-first search from the camera whose paths accumulate the unknown cells their views would
// see (each counted once) and are ranked by that count over their cost; the first view of the
// best path is taken, and the graph searched again on the grown map. On a trolley it works the
// row in 1 m segments for 60 s each (of plan duration, or the budget's share when that is less),
// from one side and then the other. docs/row_planning.md says what was simplified.

#include "fruitcover/core/error.hpp"
#include "fruitcover/planning/planner_registry.hpp"
#include "fruitcover/planning/samplers.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <queue>

namespace fruitcover::planning {

void VmpPlannerParams::validate(const std::string& what) const {
  if (!(min_view_distance <= max_view_distance)) {
    throw InputError(fmt::format("{}: min_view_distance: expected at most max_view_distance ({}), got {}", what,
                                 max_view_distance, min_view_distance));
  }
  if (!(roi_share + occupied_share <= 1.0 + 1e-12)) {
    throw InputError(fmt::format("{}: roi_share + occupied_share: expected at most 1, got {}", what, roi_share + occupied_share));
  }
}

namespace {

/// A view's turn weighs as this much camera travel (m per rad) in an edge's cost: a wrist turn of
/// a radian takes about what 0.3 m of travel does at the UR5's joint speeds.
constexpr double kMetresPerRadian = 0.3;
/// Every motion's fixed part (s): accelerating and stopping, whatever the distance.
constexpr double kMotionOverheadS = 0.5;

std::uint64_t packed(const map::Key& k) {
  return std::uint64_t{k[0]} | (std::uint64_t{k[1]} << 16U) | (std::uint64_t{k[2]} << 32U);
}

/// How far apart two views are, as camera travel (m).
double viewDistance(const Pose& a, const Pose& b) {
  const double angle = Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
  return (a.translation() - b.translation()).norm() + kMetresPerRadian * angle;
}

/// One view of the graph.
struct GraphView {
  Pose pose;
  bool roi = false;                  ///< its target was on an ROI frontier
  std::vector<std::uint64_t> seen;   ///< unknown cells it would see on the map as it is (sorted)
};

/// Size of the union of two sorted sets, and the union.
std::vector<std::uint64_t> merged(const std::vector<std::uint64_t>& a, const std::vector<std::uint64_t>& b) {
  std::vector<std::uint64_t> out;
  out.reserve(a.size() + b.size());
  std::set_union(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  return out;
}

/// A path of the best-first search.
struct Path {
  std::vector<std::size_t> views;
  std::vector<std::uint64_t> seen;
  double cost_s = 0.0;
  double utility() const { return static_cast<double>(seen.size()) / std::max(cost_s, 1e-3); }
};

/// Where the trolley works: an x range of the row from one aisle.
struct Segment {
  double x_min = 0.0;
  double x_max = 0.0;
  int aisle = 0;
};

class VmpPlanner : public PlannerPolicy {
 public:
  PlannerStep step(PlannerCore& core, RobotInterface& robot, ObservationSource& cameras) override {
    if (segments_.empty()) begin(core, robot);
    PlannerStep out;
    out.camera = robot.cameraPose();
    for (;;) {
      if (!current_ || in_segment_s_ >= allowance_s_) {
        if (next_segment_ == segments_.size()) {
          // With budget left after the last segment, the segments are worked again (our
          // addition: VMP's run ends there); a pass without a motion ends the planner's work.
          if (!moved_in_pass_) break;
          next_segment_ = 0;
          moved_in_pass_ = false;
        }
        enter(core, next_segment_++);
      }
      if (viewStep(core, robot, cameras, out)) {
        moved_in_pass_ = true;
        return out;
      }
      spdlog::debug("vmp: segment {} left after {:.1f} s: {}", *current_, in_segment_s_, out.message);
      current_.reset();
    }
    out.message = "vmp: a pass over every segment found nothing to see: " + out.message;
    return out;
  }

 private:
  void begin(PlannerCore& core, const RobotInterface& robot) {
    const VmpPlannerParams& p = core.params().vmp;
    p.validate("vmp planner parameters");
    const Aabb& region = *core.params().global.sampling_region;
    const double length = std::max(0.0, region.max.x() - region.min.x());
    const auto count = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(length / p.segment_length - 1e-9)));
    const double step = length / static_cast<double>(count);
    const int aisles = robot.aisles();
    for (std::size_t i = 0; i < count; ++i) {
      const double lo = region.min.x() + step * static_cast<double>(i);
      std::vector<int> sides{robot.aisle()};
      if (aisles == 2 && p.flip_sides) sides = i % 2 == 0 ? std::vector<int>{robot.aisle(), 1 - robot.aisle()}
                                                          : std::vector<int>{1 - robot.aisle(), robot.aisle()};
      for (const int side : sides) segments_.push_back({lo, lo + step, side});
    }
    if (aisles == 2 && !p.flip_sides) {
      // Down one aisle, back up the other.
      for (std::size_t i = count; i-- > 0;) {
        const double lo = region.min.x() + step * static_cast<double>(i);
        segments_.push_back({lo, lo + step, 1 - robot.aisle()});
      }
    }
  }

  /// Starts segment `index` with a new graph and its time: VMP's segment_time, or the budget
  /// left's share over the segments left in this pass when that is less.
  void enter(const PlannerCore& core, std::size_t index) {
    current_ = index;
    in_segment_s_ = 0.0;
    graph_.clear();
    allowance_s_ = core.params().vmp.segment_time;
    if (const auto budget = core.planBudget()) {
      const double left = static_cast<double>(segments_.size() - index);
      allowance_s_ = std::min(allowance_s_, std::max(0.0, *budget - used_s_) / left);
    }
  }

  /// The segment's window: its x range over the region, a view's distance of margin along x.
  Aabb window(const PlannerCore& core) const {
    Aabb box = *core.params().global.sampling_region;
    box.min.x() = segments_[*current_].x_min;
    box.max.x() = segments_[*current_].x_max;
    return box;
  }

  /// The unknown cells a view would see: its rays over the image up to gain_range, each up to
  /// the first occupied cell.
  std::vector<std::uint64_t> seenFrom(const PlannerCore& core, const Pose& view) const {
    const VmpPlannerParams& p = core.params().vmp;
    const sensor::CameraIntrinsics& camera = core.camera();
    std::vector<std::uint64_t> seen;
    for (int j = 0; j < p.gain_rays_y; ++j) {
      for (int i = 0; i < p.gain_rays_x; ++i) {
        const double u = (i + 0.5) * camera.width / p.gain_rays_x - 0.5;
        const double v = (j + 0.5) * camera.height / p.gain_rays_y - 0.5;
        const Vec3 end = view * (camera.rayDirection(u, v) * p.gain_range);
        core.map().walkRay(view.translation(), end, [&](const map::RoiMap::RayCell& cell) {
          if (cell.state == map::VoxelState::Unknown) seen.push_back(packed(cell.key));
          return true;
        });
      }
    }
    std::sort(seen.begin(), seen.end());
    seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
    return seen;
  }

  /// Targets in the window: ROI frontiers, occupied-space frontiers and unknown cells in the
  /// shares asked for (a kind with none gives its draws to unknown space).
  Vec3 drawTarget(const PlannerCore& core, Rng& rng, const std::vector<map::Key>& roi, const std::vector<map::Key>& occupied,
                  const Aabb& box, bool& is_roi) const {
    const VmpPlannerParams& p = core.params().vmp;
    const double draw = rng.uniform();
    is_roi = false;
    if (draw < p.roi_share && !roi.empty()) {
      is_roi = true;
      return core.map().centerOf(roi[rng.uniformIndex(roi.size())]);
    }
    if (draw < p.roi_share + p.occupied_share && !occupied.empty()) {
      return core.map().centerOf(occupied[rng.uniformIndex(occupied.size())]);
    }
    for (int attempt = 0; attempt < 20; ++attempt) {
      const Vec3 point = rng.uniform3(box.min, box.max);
      if (core.map().state(point) == map::VoxelState::Unknown) return point;
    }
    return rng.uniform3(box.min, box.max);
  }

  /// Samples views into the graph, drops the ones seeing nothing any more and keeps the best
  /// max_nodes.
  void grow(PlannerCore& core, const RobotInterface& robot) {
    const VmpPlannerParams& p = core.params().vmp;
    const Aabb box = window(core);
    for (GraphView& v : graph_) v.seen = seenFrom(core, v.pose);
    std::erase_if(graph_, [](const GraphView& v) { return v.seen.empty(); });
    const std::vector<map::Key> roi = core.map().roiFrontiers(&box);
    const std::vector<map::Key> occupied = core.map().generalFrontiers(box);
    Rng& rng = core.rng();
    const int aisle = segments_[*current_].aisle;
    for (int s = 0; s < p.samples_per_step; ++s) {
      bool is_roi = false;
      const Vec3 target = drawTarget(core, rng, roi, occupied, box, is_roi);
      const Vec3 eye = target + rng.uniform(p.min_view_distance, p.max_view_distance) * randomDirection(rng);
      if (core.map().state(eye) == map::VoxelState::Occupied || !robot.inWorkspace(eye)) continue;
      const Pose pose = uprightView(eye, target);
      // The segment's side: from the aisle it is worked from (a view of the other aisle is the
      // other side's segment's).
      const bool here = robot.transferSeconds(pose) <= 0.0;
      if ((aisle == robot.aisle()) != here) continue;
      const bool similar = std::any_of(graph_.begin(), graph_.end(), [&](const GraphView& v) {
        return (v.pose.translation() - eye).norm() < p.similar_distance &&
               Eigen::AngleAxisd(v.pose.linear().transpose() * pose.linear()).angle() < p.similar_angle;
      });
      if (similar || !robot.reachable(pose)) continue;
      GraphView view{pose, is_roi, seenFrom(core, pose)};
      if (!view.seen.empty()) graph_.push_back(std::move(view));
    }
    if (graph_.size() > static_cast<std::size_t>(p.max_nodes)) {
      std::stable_sort(graph_.begin(), graph_.end(), [](const GraphView& a, const GraphView& b) { return a.seen.size() > b.seen.size(); });
      graph_.resize(static_cast<std::size_t>(p.max_nodes));
    }
  }

  /// Estimated plan duration of a motion between two camera poses, from the motions made so far.
  double motionSeconds(const Pose& from, const Pose& to) const {
    return kMotionOverheadS + seconds_per_metre_ * viewDistance(from, to);
  }

  /// The k views nearest `from` (not in `exclude`).
  std::vector<std::size_t> nearest(const Pose& from, int k, const std::vector<std::size_t>& exclude) const {
    std::vector<std::pair<double, std::size_t>> by_distance;
    for (std::size_t i = 0; i < graph_.size(); ++i) {
      if (std::find(exclude.begin(), exclude.end(), i) != exclude.end()) continue;
      by_distance.emplace_back(viewDistance(from, graph_[i].pose), i);
    }
    const auto n = std::min<std::size_t>(static_cast<std::size_t>(k), by_distance.size());
    std::partial_sort(by_distance.begin(), by_distance.begin() + static_cast<std::ptrdiff_t>(n), by_distance.end());
    std::vector<std::size_t> out;
    for (std::size_t i = 0; i < n; ++i) out.push_back(by_distance[i].second);
    return out;
  }

  /// Best-first search over the graph from the camera: the path with the most unknown cells seen
  /// per second of estimated plan duration.
  std::optional<Path> search(const PlannerCore& core, const RobotInterface& robot) const {
    const VmpPlannerParams& p = core.params().vmp;
    const Pose camera = robot.cameraPose();
    const auto worse = [](const Path& a, const Path& b) { return a.utility() < b.utility(); };
    std::priority_queue<Path, std::vector<Path>, decltype(worse)> open(worse);
    for (const std::size_t i : nearest(camera, p.neighbours, {})) {
      open.push({{i}, graph_[i].seen, motionSeconds(camera, graph_[i].pose) + robot.transferSeconds(graph_[i].pose)});
    }
    std::optional<Path> best;
    for (int expanded = 0; expanded < p.max_expansions && !open.empty(); ++expanded) {
      Path path = open.top();
      open.pop();
      if (!best || path.utility() > best->utility()) best = path;
      if (static_cast<int>(path.views.size()) >= p.max_path_views) continue;
      const Pose& last = graph_[path.views.back()].pose;
      for (const std::size_t i : nearest(last, p.neighbours, path.views)) {
        Path longer = path;
        longer.views.push_back(i);
        longer.seen = merged(path.seen, graph_[i].seen);
        longer.cost_s += motionSeconds(last, graph_[i].pose);
        open.push(std::move(longer));
      }
    }
    return best;
  }

  /// One view of the segment: grow the graph, search it, take the best path's first view (the
  /// next best path's when a motion is refused). False when nothing in the segment is left.
  bool viewStep(PlannerCore& core, RobotInterface& robot, ObservationSource& cameras, PlannerStep& out) {
    for (int attempt = 0; attempt < 3; ++attempt) {
      const std::optional<Path> best = [&] {
        const ScopedPhase sampling(core.phaseTimes(), Phase::Sampling);
        grow(core, robot);
        return search(core, robot);
      }();
      if (!best) {
        out.message = "no view in the segment sees anything unknown";
        return false;
      }
      const std::size_t first = best->views.front();
      const GraphView view = graph_[first];
      graph_.erase(graph_.begin() + static_cast<std::ptrdiff_t>(first));
      const Pose from = robot.cameraPose();
      const MotionResult motion = core.moveAndObserve(robot, cameras, view.pose);
      out.motion = motion;
      if (!motion.ok) continue;
      const double moved = std::max(viewDistance(from, view.pose), 0.05);
      const double arm_s = std::max(0.0, motion.duration_s - motion.transfer_s - kMotionOverheadS);
      seconds_per_metre_ = 0.8 * seconds_per_metre_ + 0.2 * (arm_s / moved);  // learnt from the motions made
      used_s_ += motion.duration_s;
      in_segment_s_ += motion.duration_s;
      out.moved = true;
      out.kind = view.roi ? ViewpointKind::Roi : ViewpointKind::Exploration;
      out.message = fmt::format("vmp: segment {} ({:.2f}–{:.2f} m, aisle {}): view {} of a {}-view path ({} unknown cells, "
                                "utility {:.0f}/s), graph {} views",
                                *current_, segments_[*current_].x_min, segments_[*current_].x_max,
                                segments_[*current_].aisle, 1, best->views.size(), best->seen.size(), best->utility(),
                                graph_.size());
      out.camera = robot.cameraPose();
      return true;
    }
    out.message = "the best paths' first views could not be reached";
    return false;
  }

  std::vector<Segment> segments_;       ///< in working order, made on the first step
  std::size_t next_segment_ = 0;
  std::optional<std::size_t> current_;  ///< the segment in work
  double allowance_s_ = 0.0;
  double in_segment_s_ = 0.0;
  double used_s_ = 0.0;
  bool moved_in_pass_ = false;          ///< a motion was made in this pass over the segments
  double seconds_per_metre_ = 2.0;      ///< the motions' estimated plan duration per metre of view distance
  std::vector<GraphView> graph_;        ///< the segment's view graph
};

}  // namespace

PlannerInfo vmpPlanner() {
  return {"vmp",
          "the published row planner (VMP, Zaenker et al. 2023) from its paper: a view graph per 1 m segment, best-first "
          "search of unknown cells seen per second",
          {"global_planner", "vmp"},
          false,
          [] { return std::make_unique<VmpPlanner>(); },
          true};
}

}  // namespace fruitcover::planning
