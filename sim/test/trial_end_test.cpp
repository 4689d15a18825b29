// Trials that give up (issue 35): a trial must not end while reachable unseen space is left. On
// the authors' world14 (static pole), the global planner's seed-3 trial under the paper's rule
// stopped after 42 s of its budget with hundreds of ROI frontiers left, every remaining view
// costing more motion than it gained; with `persist` (the default) it runs to its budget.

#include "fruitcover/scene/scenarios.hpp"
#include "fruitcover/sim/trial.hpp"
#include "fruitcover/testsupport/shared_data.hpp"

#include <gtest/gtest.h>

namespace fruitcover::sim {
namespace {

TrialResult world14Trial(bool persist) {
  TrialConfig config;
  config.scene.scenario.clear();
  config.scene.world = testing::worldFile("world14").string();
  config.scene.model_paths = {testing::modelsDir().string()};
  config.robot.base = "static";
  config.trial.planner = "global";
  config.trial.seed = 3;
  config.trial.budget = 60.0;
  config.trial.views = false;
  config.trial.viewer = false;
  config.planner.global.persist = persist;
  if (!persist) config.planner.global.failed_goal_steps = 0;  // the paper's rule exactly
  scene::MeshLibrary meshes;
  const scene::Scene scene = scene::loadScene(config.scene.request("test"), meshes);
  return runTrial(scene, resolveTrialConfig(scene, config));
}

TEST(TrialEnd, PersistingPlannerRunsToItsBudgetWhereThePapersRuleGaveUp) {
  FRUITCOVER_REQUIRE_SHARED_DATA();
  const TrialResult paper = world14Trial(false);
  EXPECT_NE(paper.end_reason, "budget");  // the case this guards: it ended early
  EXPECT_LT(paper.rows.back().plan_duration_s, 60.0);
  EXPECT_NE(paper.end_reason.find("no candidate above utility 0"), std::string::npos) << paper.end_reason;

  const TrialResult persisting = world14Trial(true);
  EXPECT_EQ(persisting.end_reason, "budget");
  EXPECT_GE(persisting.rows.back().plan_duration_s, 60.0);
  EXPECT_GT(persisting.rows.size(), paper.rows.size());
  // More views of the same plants see at least as much of their fruit.
  EXPECT_GE(persisting.rows.back().metrics.covered_roi_volume, paper.rows.back().metrics.covered_roi_volume - 0.02);
}

}  // namespace
}  // namespace fruitcover::sim
