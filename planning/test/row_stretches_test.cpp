// The row planner's stretch bookkeeping (issue 36): how a row is cut, what the map says is left in
// each stretch, and the sweep order that never drives back past done work unless it pays.

#include "fruitcover/core/error.hpp"
#include "fruitcover/planning/row_stretches.hpp"
#include "test_scenes.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fruitcover::planning {
namespace {

constexpr double kVoxel = 1e-6;  // m³ of a 1 cm voxel

// A small row: 40 cm along x, 10 cm deep, 10 cm high; 10 cm stretches, so each window is a
// whole number of 1 cm voxels.
const Aabb kSmallRow{Vec3(0.0, 0.0, 0.0), Vec3(0.4, 0.1, 0.1)};

RowStretchParams tenCentimetres() {
  RowStretchParams params;
  params.stretch_length = 0.1;
  return params;
}

// Every voxel whose centre lies in `box` set to `state`.
void fill(map::RoiMap& map, const Aabb& box, map::VoxelState state) {
  for (double z = box.min.z() + 0.005; z < box.max.z(); z += 0.01) {
    for (double y = box.min.y() + 0.005; y < box.max.y(); y += 0.01) {
      for (double x = box.min.x() + 0.005; x < box.max.x(); x += 0.01) {
        map::Key key;
        ASSERT_TRUE(map.keyOf(Vec3(x, y, z), key));
        map.setVoxel(key, state);
      }
    }
  }
}

TEST(RowStretches, CutsTheRowIntoEqualStretchesSweptDownOneAisleAndBackTheOther) {
  const RowStretches one(Aabb{Vec3(0.0, 0.5, 0.0), Vec3(5.9, 1.1, 1.2)}, 1);
  ASSERT_EQ(one.stretches().size(), 6U);  // 5.9 m in stretches of about 1 m: six of 0.983 m
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_NEAR(one.stretches()[k].x_max - one.stretches()[k].x_min, 5.9 / 6.0, 1e-12);
    EXPECT_EQ(one.stretches()[k].window.min.y(), 0.5);  // one aisle sees the whole depth
    EXPECT_EQ(one.stretches()[k].window.max.y(), 1.1);
  }
  EXPECT_EQ(one.stretches().back().x_max, 5.9);

  const RowStretches both(Aabb{Vec3(0.0, 0.5, 0.0), Vec3(5.9, 1.1, 1.2)}, 2);
  ASSERT_EQ(both.stretches().size(), 12U);
  double volume = 0.0;
  for (std::size_t k = 0; k < 12; ++k) {
    const Stretch& s = both.stretches()[k];
    EXPECT_EQ(s.aisle, k < 6 ? 0 : 1);
    EXPECT_EQ(s.state, StretchState::Unseen);
    volume += s.window.volume();
    // Each aisle sees the half of the row nearer to it.
    EXPECT_NEAR(s.aisle == 0 ? s.window.max.y() : s.window.min.y(), 0.8, 1e-12);
  }
  EXPECT_NEAR(volume, 5.9 * 0.6 * 1.2, 1e-9);
  // Down the first aisle in +x, back up the second in −x: the sweep turns at the row's far end.
  EXPECT_LT(both.stretches()[0].x_min, both.stretches()[5].x_min);
  EXPECT_EQ(both.stretches()[6].x_max, 5.9);
  EXPECT_EQ(both.stretches()[11].x_min, 0.0);
  EXPECT_EQ(both.stretchAt(0, 2.5), 2U);
  EXPECT_EQ(both.stretchAt(1, 2.5), 9U);
  EXPECT_EQ(both.stretchAt(1, -3.0), 11U);  // clamped to the row
  EXPECT_EQ(both.stretchAt(0, 99.0), 5U);
}

TEST(RowStretches, EstimatesCountTheUnknownVoxelsAndRoiFrontiersOfEachWindow) {
  RowStretches stretches(kSmallRow, 2, tenCentimetres());
  ASSERT_EQ(stretches.stretches().size(), 8U);
  map::RoiMap map;
  stretches.update(map);
  for (const Stretch& s : stretches.stretches()) {
    EXPECT_NEAR(s.estimate.unknown_volume, 500 * kVoxel, 1e-15);  // 10 × 5 × 10 voxels, none known
    EXPECT_NEAR(s.estimate.window_volume, 500 * kVoxel, 1e-15);
    EXPECT_EQ(s.estimate.roi_frontiers, 0U);
  }
  // The first stretch seen through: nothing left there; its neighbours keep all of theirs.
  fill(map, stretches.stretches()[0].window, map::VoxelState::Free);
  // A fruit voxel in the second stretch with one free voxel beside it and unknown beyond: one
  // ROI frontier, worth roi_frontier_weight unknown voxels.
  map::Key fruit;
  map::Key beside;
  ASSERT_TRUE(map.keyOf(Vec3(0.155, 0.025, 0.055), fruit));
  ASSERT_TRUE(map.keyOf(Vec3(0.165, 0.025, 0.055), beside));
  map.setVoxel(fruit, map::VoxelState::Occupied, true);
  map.setVoxel(beside, map::VoxelState::Free);
  stretches.update(map);
  const Stretch& seen = stretches.stretches()[0];
  EXPECT_EQ(seen.estimate.unknown_volume, 0.0);
  EXPECT_EQ(seen.estimate.worth, 0.0);
  const Stretch& with_fruit = stretches.stretches()[1];
  EXPECT_EQ(with_fruit.estimate.roi_frontiers, 1U);
  EXPECT_NEAR(with_fruit.estimate.unknown_volume, 498 * kVoxel, 1e-15);
  EXPECT_NEAR(with_fruit.estimate.worth, (498 + 50) * kVoxel, 1e-15);
  // The other aisle's stretch over the same x sees the other half: untouched.
  EXPECT_NEAR(stretches.stretches()[7].estimate.unknown_volume, 500 * kVoxel, 1e-15);
}

// Updates after each view redo only the stretches the map changed in, and give what a fresh
// bookkeeping computes from the whole map.
TEST(RowStretches, IncrementalUpdatesMatchAFreshEstimate) {
  const scene::Scene scene = scene::builtInScenario("paper-1");
  const sensor::Renderer renderer(scene, scene::extractGroundTruth(scene));
  const perception::ScanBuilder scans(perception::RoiDetectorParams::globalPlanner(), 0.01);
  const Aabb plants{Vec3(-0.5, 0.35, 0.0), Vec3(0.5, 0.8, 0.8)};
  RowStretchParams params;
  params.stretch_length = 0.25;
  RowStretches followed(plants, 1, params);
  fruits::FruitMap map;
  followed.update(map.roi());
  for (const Vec3& eye : {Vec3(0.2, 0.0, 0.7), Vec3(-0.3, 0.05, 0.6), Vec3(0.6, 0.1, 0.6)}) {
    map.insert(scans.build(renderer.renderRgbd(lookAtPose(eye, Vec3(0.0, 0.56, 0.4))).frame));
    followed.update(map.roi());
  }
  RowStretches fresh(plants, 1, params);
  fresh.update(map.roi());
  ASSERT_EQ(followed.stretches().size(), 4U);
  double known = 0.0;
  for (std::size_t k = 0; k < 4; ++k) {
    const StretchEstimate& a = followed.stretches()[k].estimate;
    const StretchEstimate& b = fresh.stretches()[k].estimate;
    EXPECT_EQ(a.unknown_volume, b.unknown_volume) << "stretch " << k;
    EXPECT_EQ(a.roi_frontiers, b.roi_frontiers) << "stretch " << k;
    EXPECT_EQ(a.worth, b.worth) << "stretch " << k;
    known += a.window_volume - a.unknown_volume;
  }
  EXPECT_GT(known, 0.01) << "three views see part of the plants";
}

TEST(RowStretches, SweepGoesAheadAndDrivesBackOnlyWhenItPays) {
  RowStretches stretches(kSmallRow, 2, tenCentimetres());
  map::RoiMap map;
  stretches.update(map);
  // All equal: straight on, and from the first aisle's end to the second aisle's first stretch.
  EXPECT_EQ(stretches.next(0), 1U);
  EXPECT_EQ(stretches.next(3), 4U);
  stretches.start(1);
  EXPECT_EQ(stretches.inWork(), 1U);
  stretches.start(2);  // moving on leaves the one before done
  EXPECT_EQ(stretches.stretches()[1].state, StretchState::Done);
  EXPECT_EQ(stretches.inWork(), 2U);
  // A done stretch ahead is skipped.
  stretches.finish(3);
  EXPECT_EQ(stretches.next(2), 4U);

  // Little left ahead (stretch 4 mostly seen), much left behind (stretch 0, never worked on):
  // going back pays once it promises revisit_ratio times as much.
  Aabb mostly = stretches.stretches()[4].window;
  mostly.max.z() = 0.09;  // all but the top layer: 50 of 500 voxels left
  fill(map, mostly, map::VoxelState::Free);
  stretches.update(map);
  EXPECT_NEAR(stretches.stretches()[4].estimate.unknown_volume, 50 * kVoxel, 1e-15);
  EXPECT_EQ(stretches.next(2), 0U) << "500 voxels behind against 50 ahead";
  RowStretchParams reluctant = tenCentimetres();
  reluctant.revisit_ratio = 20.0;
  RowStretches reluctant_stretches(kSmallRow, 2, reluctant);
  reluctant_stretches.finish(3);
  reluctant_stretches.update(map);
  EXPECT_EQ(reluctant_stretches.next(2), 4U) << "500 against 50 is not 20 times as much";

  // Nothing ahead: back along the row, the nearest first of those that promise enough (at least
  // 1 / revisit_ratio of the best), not the best one far away.
  RowStretches back(kSmallRow, 1, tenCentimetres());
  map::RoiMap seen;
  Aabb first = back.stretches()[0].window;
  first.max.z() = 0.09;  // stretch 0: its top layer left, a tenth: too little against the best
  fill(seen, first, map::VoxelState::Free);
  Aabb second = back.stretches()[1].window;
  second.max.z() = 0.05;  // stretch 1: its upper half left
  fill(seen, second, map::VoxelState::Free);
  back.update(seen);
  const std::size_t last = back.stretches().size() - 1;
  for (std::size_t k = 0; k <= last; ++k) back.finish(k);
  // Stretches 2 … last−1 promise all their volume: the nearest behind the last is last−1.
  EXPECT_EQ(back.next(last), last - 1);
  // From stretch 2: stretch 1 (a half ≥ the best's third) is as near as stretch 3 and comes first.
  EXPECT_EQ(back.next(2), 1U);
  // From stretch 1: stretch 0 (a tenth < a third) is passed over for stretch 2.
  EXPECT_EQ(back.next(1), 2U);

  // Nothing left anywhere: no next stretch.
  fill(map, kSmallRow, map::VoxelState::Free);
  stretches.update(map);
  EXPECT_FALSE(stretches.next(0).has_value());
}

// Two aisles: a stretch of the other aisle behind the sweep is not gone back for ahead of one in
// this aisle (it would cost a change of aisle too), and a given-up stretch is never returned.
TEST(RowStretches, NoDrivingBackAcrossAislesAndGivenUpStretchesStayGivenUp) {
  RowStretches stretches(kSmallRow, 2, tenCentimetres());
  map::RoiMap map;
  // Stretch 6 (the second aisle's third) mostly seen: 50 of 500 voxels left.
  Aabb mostly = stretches.stretches()[6].window;
  mostly.max.z() = 0.09;
  fill(map, mostly, map::VoxelState::Free);
  stretches.update(map);
  for (std::size_t k = 0; k <= 5; ++k) stretches.finish(k);
  // Stretches 0–3 (the first aisle, behind) promise ten times as much as 6, yet from 5 the sweep
  // goes on in its aisle; stretch 4 (this aisle, behind) does pay the revisit.
  EXPECT_EQ(stretches.next(5), 4U);
  stretches.giveUp(4);
  EXPECT_EQ(stretches.next(5), 6U);
  EXPECT_EQ(stretches.stretches()[4].state, StretchState::GivenUp);
  EXPECT_EQ(toString(StretchState::GivenUp), "given up");
  // Nothing ahead: a pass back, over the given-up one, to the nearest that promises enough (5;
  // 6 promises a tenth of the best) in this aisle before any in the other.
  for (std::size_t k = 6; k < stretches.stretches().size(); ++k) stretches.finish(k);
  EXPECT_EQ(stretches.next(7), 5U);
  stretches.giveUp(5);
  EXPECT_EQ(stretches.next(7), 3U) << "this aisle has nothing left that promises enough";
  // From stretch 4 (the second aisle's first), its own aisle's 7 comes before the first aisle's 3,
  // nearer in the sweep but a change of aisle away.
  EXPECT_EQ(stretches.next(4), 7U);
}

TEST(RowStretches, BadParametersAndRowsAreRefused) {
  RowStretchParams zero;
  zero.stretch_length = 0.0;
  try {
    RowStretches(kSmallRow, 1, zero);
    FAIL() << "a zero stretch length was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("stretch_length: expected a length > 0 m"), std::string::npos) << e.what();
  }
  RowStretchParams nan_length;
  nan_length.stretch_length = std::nan("");
  EXPECT_THROW(RowStretches(kSmallRow, 1, nan_length), InputError);
  RowStretchParams eager;
  eager.revisit_ratio = 0.5;
  EXPECT_THROW(RowStretches(kSmallRow, 1, eager), InputError);
  EXPECT_THROW(RowStretches(kSmallRow, 3), InputError);
  EXPECT_THROW(RowStretches(Aabb{}, 1), InputError);
  EXPECT_EQ(toString(StretchState::InWork), "in work");
}

}  // namespace
}  // namespace fruitcover::planning
