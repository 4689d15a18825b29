// The fruit instances are put together per interaction group, and groups the camera did not
// change since the last call are looked up (issue 36: the evaluation after every motion of a long
// row). On a real trial's map — a row of generated plants, evaluated after every motion, so the
// group memo is warm — they must be exactly those put together over the whole map at once.

#include "fruitcover/fruits/fruit_map.hpp"
#include "fruitcover/scene/scenarios.hpp"
#include "fruitcover/sim/trial.hpp"

#include <gtest/gtest.h>

namespace fruitcover::sim {
namespace {

void expectSameInstances(const std::vector<fruits::FruitInstance>& grouped, const std::vector<fruits::FruitInstance>& whole) {
  ASSERT_EQ(grouped.size(), whole.size());
  for (std::size_t i = 0; i < grouped.size(); ++i) {
    const fruits::FruitInstance& a = grouped[i];
    const fruits::FruitInstance& b = whole[i];
    EXPECT_EQ(a.id, b.id) << "instance " << i;
    EXPECT_EQ(a.voxels, b.voxels) << "instance " << a.id;
    EXPECT_EQ(a.shape.center, b.shape.center) << "instance " << a.id;
    EXPECT_EQ(a.shape.rotation, b.shape.rotation) << "instance " << a.id;
    EXPECT_EQ(a.shape.axes, b.shape.axes) << "instance " << a.id;
    EXPECT_EQ(a.shape.epsilon1, b.shape.epsilon1) << "instance " << a.id;
    EXPECT_EQ(a.shape.epsilon2, b.shape.epsilon2) << "instance " << a.id;
    EXPECT_EQ(a.fit_rms, b.fit_rms) << "instance " << a.id;
    EXPECT_EQ(a.surface_seen, b.surface_seen) << "instance " << a.id;
    EXPECT_EQ(a.unseen_direction, b.unseen_direction) << "instance " << a.id;
  }
}

TEST(InstanceGroups, ARowTrialsInstancesAreThoseOfTheWholeMapAtOnce) {
  const scene::Scene scene = scene::builtInScenario("row-4");
  TrialConfig requested;
  requested.scene.scenario = "row-4";
  requested.trial.planner = "row";
  requested.trial.budget = 60.0;
  requested.trial.views = false;
  requested.trial.viewer = false;
  const TrialConfig config = resolveTrialConfig(scene, requested);
  fruits::FruitMap map(config.planner.map);
  const TrialResult result = runTrial(scene, config, {}, &map);
  ASSERT_GE(result.rows.size(), 8U);
  const std::vector<fruits::FruitInstance> grouped = map.fruitInstances();
  // The premise: a row's worth of fruit, some of it split off, merged or in several parts.
  ASSERT_GE(grouped.size(), 20U);
  EXPECT_GT(map.instanceTracker().createdInstances(), static_cast<int>(grouped.size()) / 2);
  expectSameInstances(grouped, map.instanceTracker().instancesWithoutGroups(map.roi().tree(), map.roi().roiVoxels(),
                                                                            map.params().shape_fit));
}

}  // namespace
}  // namespace fruitcover::sim
