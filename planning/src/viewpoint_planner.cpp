#include "fruitcover/planning/viewpoint_planner.hpp"

#include "fruitcover/core/error.hpp"
#include "fruitcover/perception/labelled_cloud.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <exception>
#include <limits>

namespace fruitcover::planning {

PlannerKind parsePlannerKind(const std::string& text, const std::string& what) {
  if (text == "combined") {
    return PlannerKind::Combined;
  }
  if (text == "global") {
    return PlannerKind::Global;
  }
  if (text == "random") {
    return PlannerKind::Random;
  }
  if (text == "m2s") {
    return PlannerKind::MoveToSee;
  }
  throw InputError(fmt::format("{}: expected combined, global, random or m2s, got '{}'", what, text));
}

std::string toString(PlannerKind kind) {
  switch (kind) {
    case PlannerKind::Combined:
      return "combined";
    case PlannerKind::Global:
      return "global";
    case PlannerKind::Random:
      return "random";
    case PlannerKind::MoveToSee:
      return "m2s";
  }
  return "unknown";
}

ViewpointPlanner::ViewpointPlanner(PlannerParams params, const sensor::CameraIntrinsics& camera,
                                   sensor::CameraArray layout, std::uint64_t seed)
    : params_(std::move(params)),
      camera_(camera),
      layout_(layout),
      map_(params_.map),
      global_(params_.global, camera, Rng(seed).fork(1).nextU64()),
      detector_(perception::RoiDetectorParams::globalPlanner()),
      rng_(Rng(seed).fork(2)) {}

void ViewpointPlanner::integrate(RobotInterface& robot, ObservationSource& cameras) {
  last_ = cameras.observe();
  map_.insert(perception::makeLabelledCloud(last_.frame, detector_.mask(last_.frame.color), map_.resolution()));
  robot.updateObstacles(map_);
}

void ViewpointPlanner::start(RobotInterface& robot, ObservationSource& cameras) { integrate(robot, cameras); }

bool ViewpointPlanner::tryMoveToSee(RobotInterface& robot, ObservationSource& cameras, PlannerStep& out) {
  if (!last_.array) {
    out.message = "no camera-array images";
    return false;
  }
  const MoveToSeeEstimate e = estimateMoveToSee(*last_.array, &last_.frame, layout_, params_.move_to_see);
  out.m2s_delta = e.delta;
  if (e.has_target) {
    spdlog::debug("3DMTS: objectives {:.5f} | {:.5f} {:.5f} {:.5f} {:.5f} {:.5f} {:.5f} {:.5f} {:.5f}, gradient (body) {:.3f} {:.3f} {:.3f}, delta {:.3f}",
                  e.objectives[4], e.objectives[0], e.objectives[1], e.objectives[2], e.objectives[3], e.objectives[5],
                  e.objectives[6], e.objectives[7], e.objectives[8], e.gradient.x(), e.gradient.y(), e.gradient.z(), e.delta);
  }
  if (!e.has_target || !(e.delta > params_.move_to_see.threshold)) {
    out.message = e.has_target ? fmt::format("3DMTS delta {:.3f} at or below the threshold", e.delta) : e.reason;
    return false;
  }
  const Pose goal = moveToSeeStep(robot.cameraPose(), e, params_.move_to_see.step_length, params_.move_to_see.step_mode);
  MotionResult motion;
  try {
    motion = robot.moveStraight(goal);
  } catch (const std::exception& ex) {
    motion.failure = fmt::format("robot error: {}", ex.what());
  }
  out.motion = motion;
  if (!motion.ok) {
    out.message = fmt::format("3DMTS step refused: {}", motion.failure);
    return false;  // "the robot cannot move in the specified direction": global planning instead
  }
  out.moved = true;
  out.kind = ViewpointKind::MoveToSee;
  out.m2s_area_before = e.objectives[sensor::kArrayCenter];
  out.message = fmt::format("3DMTS step (delta {:.3f}, move {} of {})", e.delta, m2s_moves_ + 1, params_.move_to_see.max_moves);
  integrate(robot, cameras);
  if (last_.array) {
    const MoveToSeeEstimate after = estimateMoveToSee(*last_.array, nullptr, layout_, params_.move_to_see);
    out.m2s_area_after = after.objectives[sensor::kArrayCenter];
  }
  out.camera = robot.cameraPose();
  return true;
}

PlannerStep ViewpointPlanner::globalStep(RobotInterface& robot, ObservationSource& cameras, bool exploration_only) {
  PlannerStep out;
  StepReport report;
  if (exploration_only) {
    GlobalPlannerParams p = global_.params();
    p.roi_utility_threshold = std::numeric_limits<double>::infinity();  // never the ROI list
    GlobalPlanner exploration(p, camera_, rng_.nextU64());
    report = exploration.step(map_, robot);
  } else {
    report = global_.step(map_, robot);
  }
  out.motion = report.motion;
  out.message = report.message;
  if (report.outcome == StepOutcome::Moved) {
    out.moved = true;
    out.kind = report.chosen->kind;
    integrate(robot, cameras);
  }
  out.camera = robot.cameraPose();
  return out;
}

PlannerStep ViewpointPlanner::randomStep(RobotInterface& robot, ObservationSource& cameras) {
  PlannerStep out;
  out.kind = ViewpointKind::Random;
  const Aabb& region = params_.global.sampling_region;
  const SamplingParams& s = params_.global.sampling;
  for (int attempt = 0; attempt < params_.random_attempts; ++attempt) {
    const Vec3 target(rng_.uniform(region.min.x(), region.max.x()), rng_.uniform(region.min.y(), region.max.y()),
                      rng_.uniform(region.min.z(), region.max.z()));
    const Vec3 direction = randomDirection(rng_);
    const Vec3 eye = target + rng_.uniform(s.min_distance, s.max_distance) * direction;
    map::Key key;
    if (!map_.keyOf(eye, key) || map_.knownSpace().get(key) == static_cast<std::uint8_t>(map::VoxelState::Occupied) ||
        !robot.inWorkspace(eye)) {
      continue;
    }
    const Pose pose = uprightView(eye, target);
    if (!robot.reachable(pose)) {
      continue;
    }
    MotionResult motion;
    try {
      motion = robot.moveTo(pose);
    } catch (const std::exception& ex) {
      motion.failure = fmt::format("robot error: {}", ex.what());
    }
    out.motion = motion;
    if (motion.ok) {
      out.moved = true;
      out.message = fmt::format("random viewpoint after {} draw(s)", attempt + 1);
      integrate(robot, cameras);
      out.camera = robot.cameraPose();
      return out;
    }
  }
  out.message = fmt::format("no random viewpoint reached in {} draws", params_.random_attempts);
  out.camera = robot.cameraPose();
  return out;
}

PlannerStep ViewpointPlanner::step(RobotInterface& robot, ObservationSource& cameras) {
  switch (params_.kind) {
    case PlannerKind::Global:
      return globalStep(robot, cameras, false);
    case PlannerKind::Random:
      return randomStep(robot, cameras);
    case PlannerKind::MoveToSee: {
      PlannerStep out;
      if (tryMoveToSee(robot, cameras, out)) {
        return out;
      }
      PlannerStep global = globalStep(robot, cameras, true);
      global.m2s_delta = out.m2s_delta;
      return global;
    }
    case PlannerKind::Combined:
      break;
  }
  // Algorithm 1: ask 3DMTS while the move count is below the maximum; if delta exceeds the
  // threshold, move and continue; else reset the count and plan globally.
  PlannerStep out;
  if (m2s_moves_ < params_.move_to_see.max_moves && tryMoveToSee(robot, cameras, out)) {
    ++m2s_moves_;
    return out;
  }
  m2s_moves_ = 0;
  PlannerStep global = globalStep(robot, cameras, false);
  global.m2s_delta = out.m2s_delta;
  return global;
}

}  // namespace fruitcover::planning
