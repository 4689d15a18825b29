#pragma once
/// @file
/// Collision checking of the robot: link capsules against each other (self-collision) and against
/// an obstacle grid made of the scene's static structure and the *map's* occupied voxels — never
/// the true plant geometry, as with MoveIt's octomap in the paper.

#include "fruitcover/core/bit_grid.hpp"
#include "fruitcover/core/geometry.hpp"
#include "fruitcover/map/roi_map.hpp"
#include "fruitcover/robot/robot_model.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace fruitcover::robot {

/// A segment with a radius.
struct Capsule {
  Vec3 a = Vec3::Zero();
  Vec3 b = Vec3::Zero();
  double radius = 0.0;
};

/// Closest distance between segments [p0, p1] and [q0, q1] (Ericson, Real-Time Collision
/// Detection, §5.1.9). Hand-written: a few lines, called millions of times in planning.
double segmentDistance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1);
/// Distance from a point to a segment.
double pointSegmentDistance(const Vec3& p, const Vec3& a, const Vec3& b);

/// A static box (floor, wall, pole) in the world.
struct StaticBox {
  Pose pose = Pose::Identity();
  Vec3 size = Vec3::Zero();
};

/// Occupied cells around the robot on a regular grid. A cell is occupied when a static box or a
/// map voxel overlaps it; capsules are tested against occupied cell centres inflated by the cell's
/// half diagonal, so the test is conservative by at most that much (1.7 cm at 2 cm cells).
class ObstacleGrid {
 public:
  ObstacleGrid() = default;
  ObstacleGrid(const Aabb& region, double cell_size);

  void addBox(const StaticBox& box);
  /// Marks the cells of every occupied voxel of `map` inside the region.
  void addOccupiedVoxels(const map::RoiMap& map);
  void clear();

  bool capsuleHits(const Capsule& capsule) const;
  bool occupied(const Vec3& p) const;
  std::size_t occupiedCells() const;
  double cellSize() const { return cell_; }
  const Aabb& region() const { return region_; }

 private:
  Aabb region_;
  double cell_ = 0.02;
  BitGrid3 cells_;
};

/// Link capsules of the robot (sizes documented in docs/robot.md, from the UR data sheets) and the
/// self- and environment collision test.
class CollisionModel {
 public:
  /// Indices of the capsules.
  enum Link : int { kBase, kShoulder, kUpperArm, kForearm, kWrist1, kWrist2, kWrist3, kCamera, kGantryColumn, kLinks };

  explicit CollisionModel(const RobotModel& robot);

  /// World capsules of configuration c (the gantry column only for the gantry).
  std::vector<Capsule> capsules(const Configuration& c) const;
  /// Non-adjacent links in contact.
  bool selfCollision(const std::vector<Capsule>& capsules) const;
  /// Any moving link against the obstacles (the fixed base is left out: it stands on its pole).
  bool environmentCollision(const std::vector<Capsule>& capsules, const ObstacleGrid& obstacles) const;
  /// Both tests, for configuration c.
  bool inCollision(const Configuration& c, const ObstacleGrid& obstacles) const;

  const RobotModel& robot() const { return robot_; }

 private:
  RobotModel robot_;
  std::vector<std::pair<int, int>> self_pairs_;
};

/// The fixed surroundings of a base: the pole under a static arm (REFERENCE §3).
std::vector<StaticBox> baseStructure(const RobotModel& robot);

/// The box the obstacle grid must cover: everything a link can reach (base travel ± 1.2 m).
Aabb planningRegion(const RobotModel& robot);

}  // namespace fruitcover::robot
