#pragma once
/// @file
/// Collision checking of the robot: link capsules against each other (self-collision) and against
/// an obstacle grid made of the scene's static structure and the *map's* occupied voxels — never
/// the true plant geometry, as with MoveIt's octomap in the paper.

#include "fruitcover/core/bit_grid.hpp"
#include "fruitcover/core/geometry.hpp"
#include "fruitcover/map/roi_map.hpp"
#include "fruitcover/robot/robot_model.hpp"
#include "fruitcover/scene/scene.hpp"

#include <array>
#include <cstdint>
#include <optional>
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

/// Distance from the segment [a, b] to the box (0 when they touch or overlap).
double segmentBoxDistance(const Vec3& a, const Vec3& b, const StaticBox& box);

/// True when the capsule touches or overlaps the box.
bool capsuleNearBox(const Capsule& capsule, const StaticBox& box);

/// What the robot must not touch: a few static boxes (floor, walls, ceiling, pole), tested exactly,
/// and the map's occupied voxels on a regular grid of cells. Capsules are tested against occupied
/// cell centres inflated by the cell's half diagonal, so the voxel test is conservative by at most
/// that much (1.7 cm at 2 cm cells). The boxes are kept exact because a pole rasterised into cells
/// and then inflated again is 3.5 cm fatter, enough to close the passage of the upper arm beside it.
class ObstacleGrid {
 public:
  ObstacleGrid() = default;
  ObstacleGrid(const Aabb& region, double cell_size);

  void addBox(const StaticBox& box);
  /// Marks the cells of every occupied voxel of `map` inside the region.
  void addOccupiedVoxels(const map::RoiMap& map);
  /// Brings the cells `box` touches up to date with `map`, where every voxel that changed since
  /// the cells were last filled from it lies in `box` (MapChangeLog::since): afterwards the grid
  /// is what clearVoxels() and addOccupiedVoxels(map) would make, at a cost bound by the box.
  void replaceOccupiedVoxels(const map::RoiMap& map, const Aabb& box);
  /// Forgets the map's voxels; the static boxes stay.
  void clearVoxels();
  /// Forgets the occupied cells `capsule` grown by `margin` touches (by the same inflated test as
  /// capsuleHits), so that afterwards it hits no cell; the static boxes stay. For the arm's own body: where the arm
  /// is, the map's occupied voxels are leaves it brushes or the arm itself, not obstacles that
  /// would leave it stuck with no valid start.
  void clearCellsTouching(const Capsule& capsule, double margin = 0.0);

  bool capsuleHits(const Capsule& capsule) const;
  /// True when `p` is inside a static box or an occupied cell.
  bool occupied(const Vec3& p) const;
  std::size_t occupiedCells() const;
  const std::vector<StaticBox>& boxes() const { return boxes_; }
  double cellSize() const { return cell_; }
  const Aabb& region() const { return region_; }

 private:
  static constexpr int kBlock = 8;  ///< cells per block edge of the coarse "anything here?" grid

  bool cellsHit(const Capsule& capsule, double inflate, const Eigen::Vector3i& first, const Eigen::Vector3i& last) const;
  void addOccupiedVoxelsIn(const map::RoiMap& map, const Aabb& box);

  Aabb region_;
  double cell_ = 0.02;
  BitGrid3 cells_;
  BitGrid3 blocks_;  ///< a block is set when any of its cells is
  std::vector<StaticBox> boxes_;
  std::vector<Pose> box_frames_;  ///< box-from-world of each box, precomputed for the hot test
};

/// Link capsules of the robot (sizes documented in docs/robot.md, from the UR data sheets) and the
/// self- and environment collision test.
class CollisionModel {
 public:
  /// Indices of the capsules.
  enum Link : int { kBase, kShoulder, kUpperArm, kForearm, kWrist1, kWrist2, kWrist3, kCamera, kBaseColumn, kLinks };

  explicit CollisionModel(const RobotModel& robot);

  /// World capsules of configuration c (the gantry column or the rail trolley only for a moving
  /// base).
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

/// How far around the arm's links map voxels stop being obstacles (m), see clearAroundArm.
inline constexpr double kFreeMarginAroundArm = 0.05;

/// Forgets the occupied cells within `margin` of the links of `model` at configuration `c`. The
/// arm is where it is: voxels its links overlap (a leaf it brushed on a motion planned while the
/// leaf was unknown, seen once the camera turned) would otherwise leave it with no valid start for
/// every later motion; the margin lets it back out of the foliage, not only stand still. Call it
/// after adding a map's voxels, with the arm's current configuration (simulated or real).
void clearAroundArm(ObstacleGrid& grid, const CollisionModel& model, const Configuration& c,
                    double margin = kFreeMarginAroundArm);

/// The fixed surroundings of a base: the pole under a static arm (REFERENCE §3).
std::vector<StaticBox> baseStructure(const RobotModel& robot);

/// The box the obstacle grid must cover: everything a link can reach (base travel ± 1.2 m).
Aabb planningRegion(const RobotModel& robot);

/// The static structure a planner may know without mapping: the collision boxes and planes of
/// every non-plant model (a plane becomes a 1 m thick slab below it; cylinders and spheres their
/// bounding boxes, which is conservative) and the base's pole. Plants and meshes are left out: the
/// planner learns them from the map, as MoveIt's octomap did in the paper.
std::vector<StaticBox> sceneStructure(const scene::Scene& scene, const RobotModel& robot);

/// An obstacle grid over `planningRegion(robot)` holding `sceneStructure`, ready for map voxels.
ObstacleGrid structureObstacles(const scene::Scene& scene, const RobotModel& robot, double cell_size = 0.02);

/// Where a rail runs along a row of plants: its start on the floor and its length.
struct RailLayout {
  Vec3 start = Vec3::Zero();
  double length = 0.0;
};

/// How far the rail runs beside the plants' −y side (m): the arm base then stands ~0.65 m from a
/// row's centre line, where the UR5's 0.85 m reach views both a plant's near and far side.
inline constexpr double kRailBesidePlants = 0.35;
/// How far the rail runs past the first and the last plant (m).
inline constexpr double kRailPastRow = 0.5;
/// The default height of the arm base above the rail (m): the trolley lifts it to the middle of
/// a tomato plant's fruit zone.
inline constexpr double kRailHeight = 0.4;

/// The rail along world x beside a scene's plants: kRailBesidePlants off their −y side, on the
/// floor (z = 0), from kRailPastRow before the first plant to kRailPastRow after the last
/// (`length`, when given, centred on the row instead). Throws InputError for a scene without
/// plants.
RailLayout railBesidePlants(const scene::Scene& scene, std::optional<double> length = std::nullopt);

/// The base a scene asks for, or `override_name` ("static" / "gantry" / "rail") when not empty;
/// a scene that names none gets the static pole. A rail runs beside the scene's plants
/// (railBesidePlants) with the arm base `rail_height` above it. Throws InputError for an unknown
/// name.
BaseConfig baseForScene(const scene::Scene& scene, const std::string& override_name,
                        double rail_height = kRailHeight);

}  // namespace fruitcover::robot
