#include "fruitcover/robot/motion_planner.hpp"

#include "fruitcover/core/constants.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/util/RandomNumbers.h>

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <limits>
#include <cmath>
#include <numbers>

namespace fruitcover::robot {

namespace ob = ompl::base;
namespace og = ompl::geometric;

std::string toString(PlanFailure failure) {
  switch (failure) {
    case PlanFailure::None:
      return "ok";
    case PlanFailure::InvalidInput:
      return "invalid input";
    case PlanFailure::Unreachable:
      return "unreachable";
    case PlanFailure::StartInCollision:
      return "start in collision";
    case PlanFailure::GoalInCollision:
      return "in collision";
    case PlanFailure::TimedOut:
      return "timed out";
    case PlanFailure::Blocked:
      return "blocked";
  }
  return "unknown";
}

namespace {

// OMPL seeds every generator it creates from one process-wide sequence that can be seeded only
// before its first generator exists (ompl::RNG::setSeed warns and does nothing afterwards), so a
// second trial, episode or session in the same process would plan differently from the first.
// Every generator a query uses is therefore seeded locally instead (OMPL's per-object
// setLocalSeed), from the planner's own seed and the query's number since it was seeded: the
// same seed gives the same motions whatever ran before, and no state is shared between planners.
std::uint_fast32_t querySeed(std::uint64_t seed, std::uint64_t query) {
  std::uint64_t x = seed + 0x9E3779B97F4A7C15ULL * (query + 1);
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;  // splitmix64 finaliser
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  x ^= x >> 31;
  return static_cast<std::uint_fast32_t>(x & 0xFFFFFFFFULL) | 1U;
}

// The generators of one RRTConnect query, each seeded from the query's seed.
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint_fast32_t seed) : RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

class SeededRrtConnect : public og::RRTConnect {
 public:
  SeededRrtConnect(const ob::SpaceInformationPtr& si, std::uint_fast32_t seed) : RRTConnect(si) {
    rng_.setLocalSeed(seed ^ 0x5bd1e995U);
    // Linear nearest neighbours: GNAT's pivot selection draws from an unseeded generator, and the
    // trees of these queries stay small (hundreds of states).
    setNearestNeighbors<ompl::NearestNeighborsLinear>();
  }
};

class SeededSimplifier : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, std::uint_fast32_t seed) : PathSimplifier(si) {
    rng_.setLocalSeed(seed ^ 0x27d4eb2fU);
  }
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Trajectory

Trajectory::Profile Trajectory::makeProfile(double max_rate, double max_accel) {
  Profile p;
  p.accel = max_accel;
  if (max_rate * max_rate / max_accel >= 1.0) {
    p.ramp = std::sqrt(1.0 / max_accel);  // triangle: never reaches the rate limit
    p.peak = max_accel * p.ramp;
    p.duration = 2.0 * p.ramp;
  } else {
    p.ramp = max_rate / max_accel;
    p.peak = max_rate;
    p.duration = 1.0 / max_rate + max_rate / max_accel;
  }
  return p;
}

void Trajectory::evaluate(const Profile& p, double t, double& s, double& ds, double& dds) {
  t = std::clamp(t, 0.0, p.duration);
  if (t <= p.ramp) {
    s = 0.5 * p.accel * t * t;
    ds = p.accel * t;
    dds = p.accel;
  } else if (t <= p.duration - p.ramp) {
    s = 0.5 * p.accel * p.ramp * p.ramp + p.peak * (t - p.ramp);
    ds = p.peak;
    dds = 0.0;
  } else {
    const double left = p.duration - t;
    s = 1.0 - 0.5 * p.accel * left * left;
    ds = p.accel * left;
    dds = -p.accel;
  }
}

namespace {

// Largest normalised rate and acceleration (of s ∈ [0, 1]) that keep every joint within limits
// when joint i moves by `delta[i]` over the whole profile.
std::pair<double, double> normalisedLimits(const Eigen::VectorXd& delta, const Eigen::VectorXd& v,
                                           const Eigen::VectorXd& a) {
  double rate = std::numeric_limits<double>::infinity();
  double accel = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < delta.size(); ++i) {
    const double d = std::abs(delta[i]);
    if (d > 1e-15) {
      rate = std::min(rate, v[i] / d);
      accel = std::min(accel, a[i] / d);
    }
  }
  return {rate, accel};
}

}  // namespace

Trajectory Trajectory::throughWaypoints(const std::vector<Configuration>& waypoints, const Eigen::VectorXd& v,
                                        const Eigen::VectorXd& a) {
  Trajectory t;
  t.waypoints_ = waypoints;
  for (std::size_t k = 0; k + 1 < waypoints.size(); ++k) {
    const auto [rate, accel] = normalisedLimits(waypoints[k + 1] - waypoints[k], v, a);
    t.profiles_.push_back(std::isfinite(rate) ? makeProfile(rate, accel) : Profile{});
  }
  return t;
}

Trajectory Trajectory::alongPath(const std::vector<Configuration>& path, const Eigen::VectorXd& v,
                                 const Eigen::VectorXd& a) {
  Trajectory t;
  t.waypoints_ = path;
  t.arc_.push_back(0.0);
  Eigen::VectorXd max_slope = Eigen::VectorXd::Zero(v.size());  // max |dq_i / dσ| along the path
  for (std::size_t k = 0; k + 1 < path.size(); ++k) {
    const Eigen::VectorXd d = path[k + 1] - path[k];
    const double length = d.norm();
    t.arc_.push_back(t.arc_.back() + length);
    if (length > 1e-15) {
      max_slope = max_slope.cwiseMax(d.cwiseAbs() / length);
    }
  }
  const double total = t.arc_.back();
  if (total > 1e-15) {
    // Scale to s = σ / total: joint i moves by at most max_slope_i · total per unit of s.
    const auto [rate, accel] = normalisedLimits(max_slope * total, v, a);
    t.profiles_.push_back(makeProfile(rate, accel));
  } else {
    t.profiles_.push_back(Profile{});
  }
  return t;
}

double Trajectory::duration() const {
  double d = 0.0;
  for (const Profile& p : profiles_) {
    d += p.duration;
  }
  return d;
}

double Trajectory::jointLength() const {
  double length = 0.0;
  for (std::size_t k = 0; k + 1 < waypoints_.size(); ++k) {
    length += (waypoints_[k + 1] - waypoints_[k]).cwiseAbs().sum();
  }
  return length;
}

std::size_t Trajectory::pieceAt(double& t) const {
  for (std::size_t k = 0; k < profiles_.size(); ++k) {
    if (t <= profiles_[k].duration || k + 1 == profiles_.size()) {
      return k;
    }
    t -= profiles_[k].duration;
  }
  return 0;
}


namespace {

// Position, velocity and acceleration on the arc-length parameterised path at σ with rates.
void onPath(const std::vector<Configuration>& w, const std::vector<double>& arc, double sigma, double dsigma,
            double ddsigma, Configuration* q, Configuration* dq, Configuration* ddq) {
  std::size_t k = 0;
  while (k + 2 < arc.size() && sigma > arc[k + 1]) {
    ++k;
  }
  const double length = arc[k + 1] - arc[k];
  const Configuration slope = length > 1e-15 ? Configuration((w[k + 1] - w[k]) / length) : Configuration(Configuration::Zero(w[k].size()));
  if (q != nullptr) {
    *q = w[k] + slope * std::clamp(sigma - arc[k], 0.0, length);
  }
  if (dq != nullptr) {
    *dq = slope * dsigma;
  }
  if (ddq != nullptr) {
    *ddq = slope * ddsigma;
  }
}

}  // namespace

void Trajectory::sample(double t, Configuration* q, Configuration* dq, Configuration* ddq) const {
  if (waypoints_.size() < 2) {
    const Configuration rest = waypoints_.empty() ? Configuration() : waypoints_.front();
    if (q != nullptr) {
      *q = rest;
    }
    for (Configuration* zero : {dq, ddq}) {
      if (zero != nullptr) {
        *zero = Configuration::Zero(rest.size());
      }
    }
    return;
  }
  double local = t;
  const std::size_t k = pieceAt(local);
  double s = 0.0;
  double ds = 0.0;
  double dds = 0.0;
  evaluate(profiles_[k], local, s, ds, dds);
  if (!arc_.empty()) {
    const double length = arc_.back();
    onPath(waypoints_, arc_, s * length, ds * length, dds * length, q, dq, ddq);
    return;
  }
  const Configuration delta = waypoints_[k + 1] - waypoints_[k];
  if (q != nullptr) {
    *q = waypoints_[k] + s * delta;
  }
  if (dq != nullptr) {
    *dq = ds * delta;
  }
  if (ddq != nullptr) {
    *ddq = dds * delta;
  }
}

Configuration Trajectory::position(double t) const {
  Configuration q;
  sample(t, &q, nullptr, nullptr);
  return q;
}

Configuration Trajectory::velocity(double t) const {
  Configuration dq;
  sample(t, nullptr, &dq, nullptr);
  return dq;
}

Configuration Trajectory::acceleration(double t) const {
  Configuration ddq;
  sample(t, nullptr, nullptr, &ddq);
  return ddq;
}

// ---------------------------------------------------------------------------------------------
// Planner

namespace {

Configuration fromState(const ob::State* state, int dof) {
  const auto* v = state->as<ob::RealVectorStateSpace::StateType>();
  Configuration c(dof);
  for (int i = 0; i < dof; ++i) {
    c[i] = v->values[i];
  }
  return c;
}

void toState(const Configuration& c, ob::State* state) {
  auto* v = state->as<ob::RealVectorStateSpace::StateType>();
  for (Eigen::Index i = 0; i < c.size(); ++i) {
    v->values[i] = c[i];
  }
}

// Checks straight joint-space motions densely enough that the camera moves ≤ camera_step
// between two checks: Σ |Δq_i| · lever_i bounds the camera displacement.
class CameraStepMotionValidator : public ob::MotionValidator {
 public:
  CameraStepMotionValidator(const ob::SpaceInformationPtr& si, const MotionPlanner& planner, int dof)
      : ob::MotionValidator(si), planner_(planner), dof_(dof) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = planner_.motionValid(fromState(s1, dof_), fromState(s2, dof_));
    ok ? ++valid_ : ++invalid_;
    return ok;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last_valid) const override {
    // Bisection-free fallback: report the start as the last valid state when the motion fails.
    if (checkMotion(s1, s2)) {
      return true;
    }
    if (last_valid.first != nullptr) {
      si_->copyState(last_valid.first, s1);
    }
    last_valid.second = 0.0;
    return false;
  }

 private:
  const MotionPlanner& planner_;
  int dof_;
};

}  // namespace

struct MotionPlanner::Ompl {
  std::shared_ptr<ob::RealVectorStateSpace> space;
};

MotionPlanner::MotionPlanner(const RobotModel& robot, PlannerSettings settings, std::uint64_t seed)
    : robot_(robot), settings_(settings), collision_(robot), ompl_(std::make_unique<Ompl>()), seed_(seed) {
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  ompl_->space = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(robot_.dof()));
  ob::RealVectorBounds bounds(static_cast<unsigned>(robot_.dof()));
  const Eigen::VectorXd lo = robot_.lowerLimits();
  const Eigen::VectorXd hi = robot_.upperLimits();
  for (int i = 0; i < robot_.dof(); ++i) {
    bounds.setLow(static_cast<unsigned>(i), lo[i]);
    bounds.setHigh(static_cast<unsigned>(i), hi[i]);
  }
  ompl_->space->setBounds(bounds);
}

MotionPlanner::~MotionPlanner() = default;

void MotionPlanner::reseed(std::uint64_t seed) {
  seed_ = seed;
  queries_.store(0);
}

bool MotionPlanner::valid(const Configuration& c) const {
  return robot_.withinLimits(c) && !collision_.inCollision(c, obstacles_ != nullptr ? *obstacles_ : empty_obstacles_);
}

bool MotionPlanner::motionValid(const Configuration& a, const Configuration& b) const {
  // Lever arms: the camera moves at most cameraLeverArm() per radian of an arm joint; prismatic
  // joints move it one to one.
  const int axes = robot_.base().baseAxes();
  const double lever = robot_.cameraLeverArm();
  double bound = 0.0;
  for (int i = 0; i < robot_.dof(); ++i) {
    bound += std::abs(b[i] - a[i]) * (i < axes ? 1.0 : lever);
  }
  const int steps = std::max(1, static_cast<int>(std::ceil(bound / settings_.camera_step)));
  for (int k = 1; k <= steps; ++k) {
    if (!valid(a + (b - a) * (static_cast<double>(k) / steps))) {
      return false;
    }
  }
  return true;
}

MotionPlan MotionPlanner::planToConfiguration(const Configuration& start, const Configuration& goal) const {
  MotionPlan plan;
  if (start.size() != robot_.dof() || goal.size() != robot_.dof() || !start.allFinite() || !goal.allFinite()) {
    plan.failure = PlanFailure::InvalidInput;
    plan.message = fmt::format("configurations must have {} finite values", robot_.dof());
    return plan;
  }
  if (!valid(start)) {
    plan.failure = PlanFailure::StartInCollision;
    plan.message = "the start configuration is in collision or outside the limits";
    return plan;
  }
  if (!valid(goal)) {
    plan.failure = PlanFailure::GoalInCollision;
    plan.message = "the goal configuration is in collision or outside the limits";
    return plan;
  }
  return planToAnyOf(start, {goal});
}

MotionPlan MotionPlanner::planToAnyOf(const Configuration& start, const std::vector<Configuration>& goals) const {
  MotionPlan plan;
  const auto begin = std::chrono::steady_clock::now();
  // Straight joint-space motions first, nearest goal first: most viewpoint changes need no search.
  for (const Configuration& goal : goals) {
    if (motionValid(start, goal)) {
      plan.trajectory = Trajectory::throughWaypoints({start, goal}, maxVelocity(), maxAcceleration());
      plan.planning_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
      return plan;
    }
  }
  const std::uint_fast32_t query_seed = querySeed(seed_, queries_.fetch_add(1));
  ompl_->space->setStateSamplerAllocator([query_seed](const ob::StateSpace* space) -> ob::StateSamplerPtr {
    return std::make_shared<SeededSampler>(space, query_seed);
  });
  og::SimpleSetup setup(ompl_->space);
  const int dof = robot_.dof();
  setup.setStateValidityChecker([this, dof](const ob::State* s) { return valid(fromState(s, dof)); });
  const ob::SpaceInformationPtr si = setup.getSpaceInformation();
  si->setMotionValidator(std::make_shared<CameraStepMotionValidator>(si, *this, dof));
  auto rrt = std::make_shared<SeededRrtConnect>(si, query_seed);
  rrt->setRange(settings_.rrt_range);
  setup.setPlanner(rrt);
  ob::ScopedState<> start_state(ompl_->space);
  toState(start, start_state.get());
  setup.setStartState(start_state);
  auto goal_states = std::make_shared<ob::GoalStates>(si);
  for (const Configuration& g : goals) {
    ob::ScopedState<> s(ompl_->space);
    toState(g, s.get());
    goal_states->addState(s);
  }
  setup.setGoal(goal_states);
  const ob::PlannerStatus status = setup.solve(settings_.time_limit);
  if (status != ob::PlannerStatus::EXACT_SOLUTION) {
    plan.failure = PlanFailure::TimedOut;
    plan.message = fmt::format("no path within {} s", settings_.time_limit);
    plan.planning_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    return plan;
  }
  // Shortcutting with a fixed number of attempts (not a time budget), so results do not depend on
  // the machine's speed.
  og::PathGeometric& path = setup.getSolutionPath();
  SeededSimplifier simplifier(si, query_seed);
  simplifier.reduceVertices(path);
  simplifier.shortcutPath(path);
  std::vector<Configuration> waypoints;
  for (std::size_t i = 0; i < path.getStateCount(); ++i) {
    waypoints.push_back(fromState(path.getState(i), dof));
  }
  plan.trajectory = Trajectory::throughWaypoints(waypoints, maxVelocity(), maxAcceleration());
  plan.planning_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  return plan;
}

void MotionPlanner::appendWindings(const Configuration& c, std::vector<Configuration>& out) const {
  // Joint space is an interval per joint, not a circle: a goal at q₁ can only be reached by turning
  // through the values between start and goal, while q₁ ± 2π turns the other way round, which is
  // often the only way past the pole or the plant row. The base and the two wrist joints that
  // swing the camera get both windings; the flange joint turns a round camera and needs none.
  const int arm = robot_.dof() - 6;
  std::vector<Configuration> variants{c};
  for (const int joint : {arm + 0, arm + 3, arm + 4}) {
    const std::size_t n = variants.size();
    for (std::size_t k = 0; k < n; ++k) {
      for (const double turn : {-2.0 * kPi, 2.0 * kPi}) {
        Configuration v = variants[k];
        v[joint] += turn;
        if (v[joint] >= robot_.lowerLimits()[joint] && v[joint] <= robot_.upperLimits()[joint]) {
          variants.push_back(v);
        }
      }
    }
  }
  out.insert(out.end(), variants.begin(), variants.end());
}

MotionPlan MotionPlanner::planToCamera(const Configuration& start, const Pose& camera) const {
  MotionPlan plan;
  if (!isValidPose(camera, 1e-6) || start.size() != robot_.dof() || !start.allFinite()) {
    plan.failure = PlanFailure::InvalidInput;
    plan.message = "the camera pose is not a rigid transform or the start is malformed";
    return plan;
  }
  const std::vector<Configuration> solutions = robot_.inverseCamera(camera, start);
  if (solutions.empty()) {
    plan.failure = PlanFailure::Unreachable;
    plan.message = fmt::format("no arm configuration puts the camera at {}", formatVec(camera.translation(), 3));
    return plan;
  }
  // Valid goals nearest the start first; RRTConnect is given them all at once.
  std::vector<Configuration> candidates;
  for (const Configuration& s : solutions) {
    appendWindings(s, candidates);
  }
  const auto cost = [&](const Configuration& c) { return (c - start).cwiseAbs().sum(); };
  std::stable_sort(candidates.begin(), candidates.end(),
                   [&](const Configuration& a, const Configuration& b) { return cost(a) < cost(b); });
  std::vector<Configuration> goals;
  for (const Configuration& c : candidates) {
    if (goals.size() < settings_.max_goal_candidates && valid(c)) {
      goals.push_back(c);
    }
  }
  if (goals.empty()) {
    plan.failure = PlanFailure::GoalInCollision;
    plan.message = "every arm configuration for this camera pose is in collision";
    return plan;
  }
  if (!valid(start)) {
    plan.failure = PlanFailure::StartInCollision;
    plan.message = "the start configuration is in collision or outside the limits";
    return plan;
  }
  return planToAnyOf(start, goals);
}

MotionPlan MotionPlanner::straightCameraMove(const Configuration& start, const Pose& camera) const {
  if (!isValidPose(camera, 1e-6) || start.size() != robot_.dof() || !start.allFinite()) {
    MotionPlan plan;
    plan.failure = PlanFailure::InvalidInput;
    plan.message = "the camera pose is not a rigid transform or the start is malformed";
    return plan;
  }
  const auto begin = std::chrono::steady_clock::now();
  const Pose from = robot_.cameraPose(start);
  const Eigen::Quaterniond q0(from.linear());
  const Eigen::Quaterniond q1(camera.linear());
  const double angle = q0.angularDistance(q1);
  const double distance = (camera.translation() - from.translation()).norm() + 0.1 * angle;
  const int steps = std::max(1, static_cast<int>(std::ceil(distance / settings_.straight_step)));
  std::vector<Configuration> path{start};
  bool ok = valid(start);
  for (int k = 1; k <= steps && ok; ++k) {
    const double t = static_cast<double>(k) / steps;
    Pose pose = Pose::Identity();
    pose.linear() = q0.slerp(t, q1).toRotationMatrix();
    pose.translation() = from.translation() + t * (camera.translation() - from.translation());
    const std::vector<Configuration> ik = robot_.inverseCamera(pose, path.back());
    // The same IK branch all along: a jump of more than 0.25 rad means a branch switch.
    ok = !ik.empty() && (ik.front() - path.back()).cwiseAbs().maxCoeff() < 0.25 && motionValid(path.back(), ik.front());
    if (ok) {
      path.push_back(ik.front());
    }
  }
  if (ok) {
    MotionPlan plan;
    plan.trajectory = Trajectory::alongPath(path, maxVelocity(), maxAcceleration());
    plan.planning_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    return plan;
  }
  return planToCamera(start, camera);
}

namespace {

MotionPlan refused(PlanFailure failure, std::string message) {
  MotionPlan plan;
  plan.failure = failure;
  plan.message = std::move(message);
  return plan;
}

}  // namespace

std::vector<Configuration> MotionPlanner::servoSeeds(const Configuration& start, const Pose& camera) const {
  // inverseCamera tries the seed's base position first and sorts its solutions by their distance
  // from the seed: the first is the nearest. A moving base may carry the arm's posture along the
  // camera's translation instead (its axes accelerate at 1 m/s² as the arm's joints at 1 rad/s²,
  // and a 5 cm step is 0.05 m on them against 0.1–0.2 rad on the shoulder and elbow).
  std::vector<Configuration> seeds{start};
  if (!robot_.hasMovingBase()) return seeds;
  Configuration carried = start;
  const Vec3 shift = camera.translation() - robot_.cameraPose(start).translation();
  if (robot_.hasGantry()) {
    carried.head<3>() += shift;
  } else {
    carried[0] += shift.x();  // the rail runs along x
  }
  const int axes = robot_.base().baseAxes();
  carried.head(axes) = carried.head(axes).cwiseMax(robot_.lowerLimits().head(axes)).cwiseMin(robot_.upperLimits().head(axes));
  seeds.push_back(carried);
  return seeds;
}

MotionPlan MotionPlanner::servoCameraMove(const Configuration& start, const Pose& camera, double max_joint_step) const {
  if (!isValidPose(camera, 1e-6) || start.size() != robot_.dof() || !start.allFinite() || !(max_joint_step > 0.0)) {
    return refused(PlanFailure::InvalidInput,
                   "the camera pose is not a rigid transform, the start is malformed or the joint step is not positive");
  }
  const auto begin = std::chrono::steady_clock::now();
  std::vector<std::pair<double, Configuration>> steps;  // (duration, goal) within the step limit, quickest first
  double nearest_jump = std::numeric_limits<double>::infinity();
  for (const Configuration& seed : servoSeeds(start, camera)) {
    const std::vector<Configuration> ik = robot_.inverseCamera(camera, seed);
    if (ik.empty()) continue;
    const double jump = (ik.front() - start).cwiseAbs().maxCoeff();
    nearest_jump = std::min(nearest_jump, jump);
    if (jump > max_joint_step) continue;
    steps.emplace_back(Trajectory::throughWaypoints({start, ik.front()}, maxVelocity(), maxAcceleration()).duration(), ik.front());
  }
  if (steps.empty()) {
    return refused(PlanFailure::Unreachable,
                   std::isfinite(nearest_jump)
                       ? fmt::format("the nearest arm configuration is {:.2f} from the arm's on one joint (at most {:.2f} "
                                     "for a servo step)",
                                     nearest_jump, max_joint_step)
                       : fmt::format("no arm configuration puts the camera at {}", formatVec(camera.translation(), 3)));
  }
  if (!valid(start)) return refused(PlanFailure::StartInCollision, "the start configuration is in collision or outside the limits");
  std::stable_sort(steps.begin(), steps.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  const auto clear = std::find_if(steps.begin(), steps.end(), [&](const auto& step) { return motionValid(start, step.second); });
  if (clear == steps.end()) return refused(PlanFailure::Blocked, "the servo step's joint-space segment collides");
  MotionPlan plan;
  plan.trajectory = Trajectory::throughWaypoints({start, clear->second}, maxVelocity(), maxAcceleration());
  plan.planning_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  return plan;
}

Trajectory MotionPlanner::timedLike(const Trajectory& like, const std::vector<Configuration>& waypoints) const {
  return like.followsPath() ? Trajectory::alongPath(waypoints, maxVelocity(), maxAcceleration())
                            : Trajectory::throughWaypoints(waypoints, maxVelocity(), maxAcceleration());
}

MotionPlan MotionPlanner::retrace(const Trajectory& came_by, const Configuration& here) const {
  const auto begin = std::chrono::steady_clock::now();
  if (came_by.empty() || here.size() != robot_.dof() || !here.allFinite() || came_by.waypoints().front().size() != robot_.dof()) {
    return refused(PlanFailure::InvalidInput, "nothing to retrace, or configurations of the wrong size");
  }
  // A real arm stops within its controller's goal tolerance (hundredths of a radian); farther
  // off, the arm did not come this way.
  constexpr double kArrivalTolerance = 0.05;
  if ((here - came_by.waypoints().back()).cwiseAbs().maxCoeff() > kArrivalTolerance) {
    return refused(PlanFailure::InvalidInput, "the arm is not where that motion ended");
  }
  if (!valid(here)) {
    return refused(PlanFailure::StartInCollision, "the arm's configuration is in collision or outside the limits");
  }
  // Backwards, from where the arm is rather than where the trajectory ended.
  std::vector<Configuration> back(came_by.waypoints().rbegin(), came_by.waypoints().rend());
  back.front() = here;
  MotionPlan plan;
  for (std::size_t k = 0; k + 1 < back.size() && plan.ok(); ++k) {
    if (!motionValid(back[k], back[k + 1])) {
      plan = refused(PlanFailure::Blocked,
                     fmt::format("the way back is in collision after {} of its {} segment(s)", k, back.size() - 1));
    }
  }
  if (plan.ok()) plan.trajectory = timedLike(came_by, back);
  plan.planning_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  return plan;
}

double MotionPlanner::armDuration(const Trajectory& trajectory) const {
  const int axes = robot_.base().baseAxes();
  if (trajectory.empty() || axes == 0) return trajectory.duration();
  std::vector<Configuration> held = trajectory.waypoints();
  for (Configuration& q : held) q.head(axes) = held.front().head(axes);
  // Timed as the trajectory was: a profile per segment bounded by its slowest joint, so holding
  // joints never makes it longer.
  return std::min(timedLike(trajectory, held).duration(), trajectory.duration());
}

}  // namespace fruitcover::robot
