#include "fruitcover/core/constants.hpp"
#include "fruitcover/core/rng.hpp"
#include "fruitcover/map/roi_map.hpp"
#include "fruitcover/robot/collision.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/scene/scenarios.hpp"

#include "fruitcover/core/error.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace fruitcover::robot {
namespace {

TEST(Collision, SegmentBoxDistanceClosedForms) {
  const StaticBox unit{Pose::Identity(), Vec3(2, 2, 2)};  // [-1, 1]³
  // Parallel to a face, 0.5 above it.
  EXPECT_NEAR(segmentBoxDistance(Vec3(-3, 0, 1.5), Vec3(3, 0, 1.5), unit), 0.5, 1e-9);
  // Through the box.
  EXPECT_EQ(segmentBoxDistance(Vec3(-3, 0, 0), Vec3(3, 0.2, 0.1), unit), 0.0);
  // A point off a corner.
  EXPECT_NEAR(segmentBoxDistance(Vec3(2, 2, 2), Vec3(2, 2, 2), unit), std::sqrt(3.0), 1e-12);
  // Passing an edge diagonally: nearest point (1.5, 1.5, 0) to the edge x = y = 1.
  EXPECT_NEAR(segmentBoxDistance(Vec3(3, 0, 0), Vec3(0, 3, 0), unit), std::sqrt(2.0) * 0.5, 1e-9);
  // A turned and moved box: the same segment in the box frame gives the same distance.
  const Pose pose = poseFromXyzRpy(0.3, -0.2, 1.0, 0.4, -0.7, 1.1);
  const StaticBox turned{pose, Vec3(2, 2, 2)};
  EXPECT_NEAR(segmentBoxDistance(pose * Vec3(-3, 0, 1.5), pose * Vec3(3, 0, 1.5), turned), 0.5, 1e-9);
  // The slab pre-test and the search agree at the radius.
  EXPECT_TRUE(capsuleNearBox({Vec3(-3, 0, 1.5), Vec3(3, 0, 1.5), 0.51}, unit));
  EXPECT_FALSE(capsuleNearBox({Vec3(-3, 0, 1.5), Vec3(3, 0, 1.5), 0.49}, unit));
}

// The block-accelerated grid test gives exactly the answer of testing every occupied cell.
TEST(Collision, GridTestMatchesEveryCell) {
  const Aabb region{Vec3(-0.5, -0.5, 0.0), Vec3(0.5, 0.5, 1.0)};
  ObstacleGrid grid(region, 0.02);
  map::RoiMap m;
  Rng rng(5);
  std::vector<Vec3> occupied;
  for (int i = 0; i < 60; ++i) {
    const Vec3 p = rng.uniform3(Vec3(-0.45, -0.45, 0.05), Vec3(0.45, 0.45, 0.95));
    map::Key key;
    ASSERT_TRUE(m.keyOf(p, key));
    m.setVoxel(key, map::VoxelState::Occupied);
    occupied.push_back(p);
  }
  grid.addOccupiedVoxels(m);
  ASSERT_GT(grid.occupiedCells(), 0U);
  const double half_diagonal = 0.5 * std::sqrt(3.0) * grid.cellSize();
  int hits = 0;
  for (int n = 0; n < 400; ++n) {
    const Vec3 a = rng.uniform3(Vec3(-0.5, -0.5, 0), Vec3(0.5, 0.5, 1));
    const Vec3 b = rng.uniform3(Vec3(-0.5, -0.5, 0), Vec3(0.5, 0.5, 1));
    const Capsule c{a, b, rng.uniform(0.01, 0.08)};
    bool expected = false;
    const Eigen::Vector3i dims = ((region.size()) / grid.cellSize()).array().ceil().cast<int>();
    for (int z = 0; z < dims.z() && !expected; ++z) {
      for (int y = 0; y < dims.y() && !expected; ++y) {
        for (int x = 0; x < dims.x() && !expected; ++x) {
          const Vec3 centre = region.min + (Vec3(x, y, z) + Vec3::Constant(0.5)) * grid.cellSize();
          expected = grid.occupied(centre) && pointSegmentDistance(centre, c.a, c.b) < c.radius + half_diagonal;
        }
      }
    }
    EXPECT_EQ(grid.capsuleHits(c), expected) << "capsule " << n;
    hits += expected ? 1 : 0;
  }
  EXPECT_GT(hits, 20);   // both outcomes are exercised
  EXPECT_LT(hits, 380);
}

// Updating the grid only where the map's change log says it changed gives exactly the grid of
// a rebuild from the whole map, scan after scan: scans that carve free space through earlier
// hits (voxels turning free) and add new hits, from origins around the region.
TEST(Collision, UpdatingWhereTheMapChangedEqualsARebuild) {
  const Aabb region{Vec3(-0.6, -0.6, 0.0), Vec3(0.6, 0.6, 1.0)};
  map::RoiMap m;
  ObstacleGrid incremental(region, 0.02);
  Rng rng(11);
  std::uint64_t revision = m.changes().revision();
  std::size_t cells_after_hits = 0;
  LabelledScan scan;
  std::vector<Eigen::Vector3f> blob;
  for (int scan_index = 0; scan_index < 16; ++scan_index) {
    if (scan_index % 4 == 0) {
      // A new blob of hits from a new origin ...
      scan = LabelledScan{};
      scan.origin = rng.uniform3(Vec3(-0.5, -0.5, 0.1), Vec3(0.5, 0.5, 0.9));
      const Vec3 hit_centre = rng.uniform3(Vec3(-0.3, -0.3, 0.2), Vec3(0.3, 0.3, 0.8));
      for (int i = 0; i < 1500; ++i) {
        scan.points.push_back((hit_centre + rng.uniform3(Vec3::Constant(-0.1), Vec3::Constant(0.1))).cast<float>());
      }
      blob = scan.points;
    } else {
      // ... then three scans whose rays pass through it to points far behind (a hit turns free
      // after three misses; the new hits are out of the region).
      const Eigen::Vector3f o = scan.origin.cast<float>();
      for (std::size_t i = 0; i < scan.points.size(); ++i) {
        scan.points[i] = blob[i] + 2.0f * (blob[i] - o).normalized();
      }
    }
    m.insert(scan);
    const std::optional<Aabb> changed = m.changes().since(revision);
    ASSERT_TRUE(changed.has_value());
    EXPECT_TRUE(changed->contains(scan.origin));
    incremental.replaceOccupiedVoxels(m, *changed);
    revision = m.changes().revision();

    ObstacleGrid rebuilt(region, 0.02);
    rebuilt.addOccupiedVoxels(m);
    ASSERT_EQ(incremental.occupiedCells(), rebuilt.occupiedCells()) << "after scan " << scan_index;
    if (scan_index % 4 == 3) {
      EXPECT_LT(rebuilt.occupiedCells(), cells_after_hits) << "the blob turned free";
    }
    if (scan_index % 4 == 0) {
      ASSERT_GT(rebuilt.occupiedCells(), 0U);
      cells_after_hits = rebuilt.occupiedCells();
    }
    const Eigen::Vector3i dims = (region.size() / 0.02).array().ceil().cast<int>();
    for (int z = 0; z < dims.z(); ++z) {
      for (int y = 0; y < dims.y(); ++y) {
        for (int x = 0; x < dims.x(); ++x) {
          const Vec3 centre = region.min + (Vec3(x, y, z) + Vec3::Constant(0.5)) * 0.02;
          ASSERT_EQ(incremental.occupied(centre), rebuilt.occupied(centre)) << "after scan " << scan_index;
        }
      }
    }
  }
}

// Clearing the cells a capsule touches leaves it free and every cell out of its reach as it was.
TEST(Collision, ClearingCellsTouchingACapsuleFreesExactlyThoseCells) {
  const Aabb region{Vec3(-0.5, -0.5, 0.0), Vec3(0.5, 0.5, 1.0)};
  ObstacleGrid grid(region, 0.02);
  map::RoiMap m;
  for (double x = -0.3; x <= 0.3; x += 0.01) {
    map::Key key;
    ASSERT_TRUE(m.keyOf(Vec3(x, 0.0, 0.5), key));  // a 60 cm bar of occupied voxels along x
    m.setVoxel(key, map::VoxelState::Occupied);
  }
  grid.addOccupiedVoxels(m);
  grid.addBox(StaticBox{poseFromXyzRpy(0, 0, 0.05, 0, 0, 0), Vec3(1.0, 1.0, 0.1)});  // floor
  const std::size_t before = grid.occupiedCells();
  const Capsule arm{Vec3(0.0, -0.2, 0.5), Vec3(0.0, 0.2, 0.5), 0.04};  // crosses the bar at x = 0
  ASSERT_TRUE(grid.capsuleHits(arm));
  grid.clearCellsTouching(arm);
  EXPECT_FALSE(grid.capsuleHits(arm));
  EXPECT_LT(grid.occupiedCells(), before);
  EXPECT_GT(grid.occupiedCells(), before / 2);      // the bar's ends stay
  EXPECT_TRUE(grid.occupied(Vec3(0.25, 0.0, 0.5)));
  EXPECT_TRUE(grid.capsuleHits(Capsule{Vec3(0.2, -0.2, 0.5), Vec3(0.2, 0.2, 0.5), 0.04}));
  EXPECT_TRUE(grid.capsuleHits(Capsule{Vec3(0.0, -0.2, 0.08), Vec3(0.0, 0.2, 0.08), 0.04}));  // boxes are kept
}

// The reason for BaseConfig::shoulder_lift_max: with the upper arm along the pole (or the gantry
// column), every posture collides, so postures beyond cannot be reached from the start.
TEST(Collision, UpperArmAlongThePoleAlwaysCollides) {
  Rng rng(9);
  for (const char* base : {"static", "gantry", "rail"}) {
    const BaseConfig config = BaseConfig::byName(base, "base");
    const RobotModel robot(UrParams::ur5(), config);
    EXPECT_DOUBLE_EQ(robot.upperLimits()[robot.dof() - 5], kPi / 2) << base;
    ObstacleGrid grid(planningRegion(robot), 0.02);
    for (const StaticBox& b : baseStructure(robot)) {
      grid.addBox(b);
    }
    const CollisionModel model(robot);
    for (int n = 0; n < 2000; ++n) {
      Configuration c = robot.base().start;
      for (int i = robot.dof() - 6; i < robot.dof(); ++i) {
        c[i] = rng.uniform(-kPi, kPi);
      }
      c[robot.dof() - 5] = kPi / 2;
      ASSERT_TRUE(model.inCollision(c, grid)) << base << ": " << c.transpose();
    }
  }
}

// A row scene gets a rail beside its plants (kRailBesidePlants off their −y side, kRailPastRow past
// each end), the arm kRailHeight above it; its start posture is free of the structure and sees
// the row.
TEST(Collision, RowScenesGetARailBesideThePlants) {
  const scene::Scene row = scene::builtInScenario("row-12");
  const Aabb plants = row.plantBounds();
  const RailLayout rail = railBesidePlants(row);
  EXPECT_NEAR(rail.start.x(), plants.min.x() - kRailPastRow, 1e-12);
  EXPECT_NEAR(rail.length, plants.max.x() - plants.min.x() + 2 * kRailPastRow, 1e-12);
  EXPECT_NEAR(rail.start.y(), plants.min.y() - kRailBesidePlants, 1e-12);
  EXPECT_EQ(railBesidePlants(row, 3.0).length, 3.0);
  const RobotModel robot(UrParams::ur5(), baseForScene(row, ""));
  EXPECT_EQ(robot.base().type, BaseType::Rail);
  EXPECT_NEAR(robot.worldFromArmBase(robot.base().start).translation().z(), kRailHeight, 1e-12);
  const CollisionModel model(robot);
  EXPECT_FALSE(model.inCollision(robot.base().start, structureObstacles(row, robot)));
  const Pose camera = robot.cameraPose(robot.base().start);
  EXPECT_GT(camera.linear().col(0).y(), 0.5) << "the start view faces the row (+y)";
  EXPECT_EQ(baseForScene(row, "gantry").type, BaseType::CeilingGantry);
}

// The planner knows the structure (floor, walls, pole, ground planes) but never the plants.
TEST(Collision, SceneStructureLeavesPlantsToTheMap) {
  scene::Scene s = scene::builtInScenario("paper-1");
  scene::Model ground;
  ground.name = "ground_plane";
  scene::Element plane;
  plane.shape.kind = scene::ShapeKind::Plane;
  plane.shape.size = Vec3(100, 100, 0);
  ground.collisions.push_back(plane);
  s.models.push_back(ground);
  const RobotModel robot(UrParams::ur5(), baseForScene(s, ""));
  EXPECT_EQ(robot.base().type, BaseType::StaticPole);
  const ObstacleGrid grid = structureObstacles(s, robot);
  EXPECT_TRUE(grid.occupied(Vec3(0.3, 0.3, -0.2)));   // under the ground plane
  EXPECT_FALSE(grid.occupied(Vec3(0.3, 0.3, 0.02)));  // above floor box and plane
  EXPECT_TRUE(grid.occupied(Vec3(0.0, 0.0, 0.5)));    // in the pole
  for (const scene::Fruit& fruit : scene::extractGroundTruth(s).fruits) {
    EXPECT_FALSE(grid.occupied(fruit.center)) << fruit.id;
  }
  EXPECT_EQ(baseForScene(s, "gantry").type, BaseType::CeilingGantry);
  EXPECT_THROW(baseForScene(s, "tripod"), InputError);
}

}  // namespace
}  // namespace fruitcover::robot
