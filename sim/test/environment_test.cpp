// The step-by-step environment: its planner steps are the trial's steps, chosen candidates and
// poses move the arm and pay the metric's gain as reward, and bad actions are named.

#include "fruitcover/core/error.hpp"
#include "fruitcover/sim/environment.hpp"
#include "fruitcover/sim/trial.hpp"

#include <gtest/gtest.h>

namespace fruitcover::sim {
namespace {

TrialConfig paperConfig(const std::string& planner, double budget) {
  TrialConfig config;
  config.scene.scenario = "paper-1";
  config.trial.planner = planner;
  config.trial.seed = 2;
  config.trial.budget = budget;
  return config;
}

TEST(CoverageEnvironment, PlannerStepsAreTheTrialsSteps) {
  const TrialConfig config = paperConfig("combined", 15.0);
  scene::MeshLibrary meshes;
  const scene::Scene scene = scene::loadScene(config.scene.request("test"), meshes);
  const TrialResult trial = runTrial(scene, resolveTrialConfig(scene, config));

  CoverageEnvironment env(config);
  std::vector<double> plan_durations;
  int idle = 0;
  while (!env.truncated() && idle < config.trial.max_idle_steps) {
    const EnvironmentStep step = env.stepPlanner();
    idle = step.moved ? 0 : idle + 1;
    if (step.moved) plan_durations.push_back(step.plan_duration_s);
  }
  ASSERT_EQ(plan_durations.size() + 1, trial.rows.size());
  for (std::size_t i = 0; i < plan_durations.size(); ++i) {
    EXPECT_EQ(plan_durations[i], trial.rows[i + 1].plan_duration_s) << "motion " << i + 1;  // the same arithmetic
  }
  EXPECT_EQ(env.metrics().covered_roi_volume, trial.rows.back().metrics.covered_roi_volume);
  EXPECT_EQ(env.metrics().detected_fruits, trial.rows.back().metrics.detected_fruits);
}

TEST(CoverageEnvironment, ACandidateMovesTheArmAndPaysTheMetricsGain) {
  CoverageEnvironment env(paperConfig("global", 120.0), "covered_roi_volume");
  const double before = env.metrics().covered_roi_volume;
  const std::vector<planning::Viewpoint> list = env.candidateList();
  ASSERT_FALSE(list.empty());
  const EnvironmentStep step = env.stepCandidate(0);
  ASSERT_TRUE(step.moved) << step.message;
  EXPECT_GT(step.motion_duration_s, 0.0);
  EXPECT_EQ(step.plan_duration_s, step.motion_duration_s);
  EXPECT_DOUBLE_EQ(step.reward, env.metrics().covered_roi_volume - before);
  EXPECT_LT((env.cameraPose().translation() - list[0].pose.translation()).norm(), 1e-6);
  // New state, new candidates.
  EXPECT_NE(env.candidateList().front().pose.translation(), list[0].pose.translation());
}

TEST(CoverageEnvironment, ResetReplaysTheEpisode) {
  CoverageEnvironment env(paperConfig("global", 120.0));
  const EnvironmentStep first = env.stepPlanner();
  const Pose camera = env.cameraPose();
  env.reset();
  EXPECT_EQ(env.planDuration(), 0.0);
  const EnvironmentStep again = env.stepPlanner();
  EXPECT_EQ(again.plan_duration_s, first.plan_duration_s);
  EXPECT_TRUE(env.cameraPose().isApprox(camera, 0.0));
  env.reset(99);  // another seed, another episode
  EXPECT_EQ(env.seed(), 99U);
}

TEST(CoverageEnvironment, BadActionsAndMetricsAreNamed) {
  EXPECT_THROW(CoverageEnvironment(paperConfig("global", 10.0), "happiness"), InputError);
  CoverageEnvironment env(paperConfig("global", 10.0));
  try {
    env.stepCandidate(100000);
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("candidate 100000"), std::string::npos) << e.what();
  }
  Pose far = Pose::Identity();
  far.translation() = Vec3(5.0, 5.0, 5.0);  // out of reach: refused, nothing changes
  const EnvironmentStep step = env.stepTo(far);
  EXPECT_FALSE(step.moved);
  EXPECT_FALSE(step.message.empty());
  EXPECT_EQ(step.plan_duration_s, 0.0);
  EXPECT_EQ(step.reward, 0.0);
}

}  // namespace
}  // namespace fruitcover::sim
