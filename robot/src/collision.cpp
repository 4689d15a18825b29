#include "fruitcover/robot/collision.hpp"

#include <algorithm>
#include <cmath>

namespace fruitcover::robot {

double pointSegmentDistance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

namespace {

// Distance from the segment [a, b] to the box [-half, half], both in the box's frame.
double localSegmentBoxDistance(const Vec3& a, const Vec3& b, const Vec3& half) {
  // The distance from a point moving along the segment to a convex box is a convex function of
  // the segment parameter, so a golden-section search finds its minimum; 40 steps narrow the
  // parameter to 1e-8 of the segment, far below a millimetre for links under a metre.
  const auto distance = [&](double t) {
    const Vec3 p = a + t * (b - a);
    return (p.cwiseAbs() - half).cwiseMax(0.0).norm();
  };
  constexpr double kInvPhi = 0.6180339887498949;
  double lo = 0.0;
  double hi = 1.0;
  double x1 = hi - kInvPhi * (hi - lo);
  double x2 = lo + kInvPhi * (hi - lo);
  double f1 = distance(x1);
  double f2 = distance(x2);
  for (int i = 0; i < 40 && f1 > 0.0 && f2 > 0.0; ++i) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - kInvPhi * (hi - lo);
      f1 = distance(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + kInvPhi * (hi - lo);
      f2 = distance(x2);
    }
  }
  return std::min({f1, f2, distance(0.0), distance(1.0)});
}

// True when the capsule (a, b, radius in the box frame) comes within `radius` of the box.
bool localCapsuleNearBox(const Vec3& a, const Vec3& b, double radius, const Vec3& half) {
  // Slab test first: a capsule entirely beyond one face (by more than its radius) misses, which
  // settles the walls, floor and ceiling at once.
  for (int i = 0; i < 3; ++i) {
    const double reach = half[i] + radius;
    if (std::min(a[i], b[i]) > reach || std::max(a[i], b[i]) < -reach) {
      return false;
    }
  }
  return localSegmentBoxDistance(a, b, half) < radius;
}

}  // namespace

double segmentBoxDistance(const Vec3& a, const Vec3& b, const StaticBox& box) {
  const Pose inverse = box.pose.inverse(Eigen::Isometry);
  return localSegmentBoxDistance(inverse * a, inverse * b, 0.5 * box.size);
}

bool capsuleNearBox(const Capsule& capsule, const StaticBox& box) {
  const Pose inverse = box.pose.inverse(Eigen::Isometry);
  return localCapsuleNearBox(inverse * capsule.a, inverse * capsule.b, capsule.radius, 0.5 * box.size);
}

double segmentDistance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  const Vec3 d1 = p1 - p0;
  const Vec3 d2 = q1 - q0;
  const Vec3 r = p0 - q0;
  const double a = d1.squaredNorm();
  const double e = d2.squaredNorm();
  const double f = d2.dot(r);
  constexpr double kEps = 1e-14;
  double s = 0.0;
  double t = 0.0;
  if (a <= kEps && e <= kEps) {
    return r.norm();
  }
  if (a <= kEps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kEps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;
      s = denom > kEps ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

ObstacleGrid::ObstacleGrid(const Aabb& region, double cell_size)
    : region_(region),
      cell_(cell_size),
      cells_((region.size() / cell_size).array().ceil().cast<int>().max(1).matrix()),
      blocks_(((cells_.dims().array() + kBlock - 1) / kBlock).matrix()) {}

void ObstacleGrid::clearVoxels() {
  cells_.clear();
  blocks_.clear();
}

void ObstacleGrid::clearCellsTouching(const Capsule& capsule, double margin) {
  // Blocks stay marked: a marked block without cells only costs the cell scan, never a miss.
  const double inflate = capsule.radius + margin + 0.5 * std::sqrt(3.0) * cell_;
  const Vec3 lo_p = capsule.a.cwiseMin(capsule.b) - Vec3::Constant(inflate) - region_.min;
  const Vec3 hi_p = capsule.a.cwiseMax(capsule.b) + Vec3::Constant(inflate) - region_.min;
  const Eigen::Vector3i lo = floorToCell(lo_p / cell_).cwiseMax(0);
  const Eigen::Vector3i hi = floorToCell(hi_p / cell_).cwiseMin(cells_.dims() - Eigen::Vector3i::Ones());
  for (int z = lo.z(); z <= hi.z(); ++z) {
    for (int y = lo.y(); y <= hi.y(); ++y) {
      for (int x = lo.x(); x <= hi.x(); ++x) {
        if (cells_.test(x, y, z) &&
            pointSegmentDistance(region_.min + (Vec3(x, y, z) + Vec3::Constant(0.5)) * cell_, capsule.a, capsule.b) < inflate) {
          cells_.reset(x, y, z);
        }
      }
    }
  }
}


void ObstacleGrid::addBox(const StaticBox& box) {
  boxes_.push_back(box);
  box_frames_.push_back(box.pose.inverse(Eigen::Isometry));
}

void ObstacleGrid::addOccupiedVoxels(const map::RoiMap& m) { addOccupiedVoxelsIn(m, region_); }

void ObstacleGrid::replaceOccupiedVoxels(const map::RoiMap& m, const Aabb& box) {
  if (box.empty()) return;
  // The cells `box` touches are recomputed from the leaves that overlap them: a voxel sets only
  // cells it overlaps, so no leaf outside their span can set one, and cells outside keep their
  // leaves (unchanged by the promise of `box`).
  const Eigen::Vector3i lo = floorToCell((box.min - region_.min) / cell_).cwiseMax(0);
  const Eigen::Vector3i hi = floorToCell((box.max - region_.min) / cell_).cwiseMin(cells_.dims() - Eigen::Vector3i::Ones());
  if ((hi.array() < lo.array()).any()) return;
  for (int z = lo.z(); z <= hi.z(); ++z) {
    for (int y = lo.y(); y <= hi.y(); ++y) {
      for (int x = lo.x(); x <= hi.x(); ++x) {
        cells_.reset(x, y, z);  // blocks stay marked, as clearCellsTouching explains
      }
    }
  }
  const Aabb span{region_.min + lo.cast<double>() * cell_, region_.min + (hi + Eigen::Vector3i::Ones()).cast<double>() * cell_};
  addOccupiedVoxelsIn(m, span);
}

void ObstacleGrid::addOccupiedVoxelsIn(const map::RoiMap& m, const Aabb& box) {
  const map::RoiOcTree& tree = m.tree();
  map::Key lo;
  map::Key hi;
  if (!m.keyOf(box.min, lo) || !m.keyOf(box.max, hi)) {
    return;
  }
  const double res = tree.getResolution();
  for (auto it = tree.begin_leafs_bbx(lo, hi), end = tree.end_leafs_bbx(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) {
      continue;
    }
    const double half = 0.5 * it.getSize();
    const Vec3 centre(it.getX(), it.getY(), it.getZ());
    const Eigen::Vector3i a = floorToCell((centre - Vec3::Constant(half - 0.25 * res) - region_.min) / cell_);
    const Eigen::Vector3i b = floorToCell((centre + Vec3::Constant(half - 0.25 * res) - region_.min) / cell_);
    for (int z = a.z(); z <= b.z(); ++z) {
      for (int y = a.y(); y <= b.y(); ++y) {
        for (int x = a.x(); x <= b.x(); ++x) {
          if (cells_.inside(x, y, z)) {
            cells_.set(x, y, z);
            blocks_.set(x / kBlock, y / kBlock, z / kBlock);
          }
        }
      }
    }
  }
}

bool ObstacleGrid::occupied(const Vec3& p) const {
  for (const StaticBox& box : boxes_) {
    if (segmentBoxDistance(p, p, box) == 0.0) {
      return true;
    }
  }
  const Eigen::Vector3i c = floorToCell((p - region_.min) / cell_);
  return cells_.test(c.x(), c.y(), c.z());
}

std::size_t ObstacleGrid::occupiedCells() const { return cells_.count(); }

bool ObstacleGrid::capsuleHits(const Capsule& capsule) const {
  for (std::size_t i = 0; i < boxes_.size(); ++i) {
    if (localCapsuleNearBox(box_frames_[i] * capsule.a, box_frames_[i] * capsule.b, capsule.radius, 0.5 * boxes_[i].size)) {
      return true;
    }
  }
  // Blocks of kBlock³ cells first: most of the region around the arm is empty.
  const double inflate = capsule.radius + 0.5 * std::sqrt(3.0) * cell_;
  const double block_size = kBlock * cell_;
  const double block_inflate = inflate + 0.5 * std::sqrt(3.0) * block_size;
  const Vec3 lo_p = capsule.a.cwiseMin(capsule.b) - Vec3::Constant(inflate) - region_.min;
  const Vec3 hi_p = capsule.a.cwiseMax(capsule.b) + Vec3::Constant(inflate) - region_.min;
  const Eigen::Vector3i lo = floorToCell(lo_p / cell_).cwiseMax(0);
  const Eigen::Vector3i hi = floorToCell(hi_p / cell_).cwiseMin(cells_.dims() - Eigen::Vector3i::Ones());
  for (int bz = lo.z() / kBlock; bz <= hi.z() / kBlock; ++bz) {
    for (int by = lo.y() / kBlock; by <= hi.y() / kBlock; ++by) {
      for (int bx = lo.x() / kBlock; bx <= hi.x() / kBlock; ++bx) {
        if (!blocks_.test(bx, by, bz) ||
            pointSegmentDistance(region_.min + (Vec3(bx, by, bz) + Vec3::Constant(0.5)) * block_size, capsule.a,
                                 capsule.b) >= block_inflate) {
          continue;
        }
        const Eigen::Vector3i first = lo.cwiseMax(Eigen::Vector3i(bx, by, bz) * kBlock);
        const Eigen::Vector3i last = hi.cwiseMin(Eigen::Vector3i(bx, by, bz) * kBlock + Eigen::Vector3i::Constant(kBlock - 1));
        if (cellsHit(capsule, inflate, first, last)) {
          return true;
        }
      }
    }
  }
  return false;
}

bool ObstacleGrid::cellsHit(const Capsule& capsule, double inflate, const Eigen::Vector3i& first,
                            const Eigen::Vector3i& last) const {
  for (int z = first.z(); z <= last.z(); ++z) {
    for (int y = first.y(); y <= last.y(); ++y) {
      for (int x = first.x(); x <= last.x(); ++x) {
        if (cells_.test(x, y, z) &&
            pointSegmentDistance(region_.min + (Vec3(x, y, z) + Vec3::Constant(0.5)) * cell_, capsule.a, capsule.b) <
                inflate) {
          return true;
        }
      }
    }
  }
  return false;
}

CollisionModel::CollisionModel(const RobotModel& robot) : robot_(robot) {
  // Pairs that can touch: links two or more joints apart. Neighbours share a joint housing.
  self_pairs_ = {{kBase, kForearm},      {kBase, kWrist1},     {kBase, kWrist2},    {kBase, kWrist3},
                 {kBase, kCamera},       {kShoulder, kWrist1}, {kShoulder, kWrist2}, {kShoulder, kWrist3},
                 {kShoulder, kCamera},   {kUpperArm, kWrist2}, {kUpperArm, kWrist3}, {kUpperArm, kCamera},
                 {kForearm, kCamera}};
  if (robot_.hasMovingBase()) {
    for (const int link : {kForearm, kWrist1, kWrist2, kWrist3, kCamera}) {
      self_pairs_.emplace_back(kBaseColumn, link);
    }
  }
}

std::vector<Capsule> CollisionModel::capsules(const Configuration& c) const {
  const Pose base = robot_.worldFromArmBase(c);
  const std::array<Pose, 6> f = robot_.arm().frames(robot_.armJoints(c));
  const auto world = [&](int i, const Vec3& local) { return Vec3(base * (f[static_cast<std::size_t>(i)] * local)); };
  const UrParams& p = robot_.arm().params();
  const double shoulder_offset = p.shoulder_offset;
  const double forearm_offset = shoulder_offset - p.elbow_offset;
  std::vector<Capsule> caps(kLinks);
  caps[kBase] = {base * Vec3(0, 0, 0.0), base * Vec3(0, 0, p.d1), 0.075};
  caps[kShoulder] = {world(0, Vec3(0, 0, 0)), world(0, Vec3(0, 0, shoulder_offset)), 0.065};
  caps[kUpperArm] = {world(1, Vec3(-p.a2, 0, shoulder_offset)), world(1, Vec3(0, 0, shoulder_offset)), 0.055};
  caps[kForearm] = {world(2, Vec3(-p.a3, 0, forearm_offset)), world(2, Vec3(0, 0, forearm_offset)), 0.045};
  caps[kWrist1] = {world(2, Vec3(0, 0, forearm_offset)), world(3, Vec3(0, 0, 0)), 0.045};
  caps[kWrist2] = {world(3, Vec3(0, 0, 0)), world(4, Vec3(0, 0, 0)), 0.045};
  caps[kWrist3] = {world(4, Vec3(0, 0, 0)), world(5, Vec3(0, 0, 0)), 0.045};
  // RGB-D camera and camera array on the flange: about 6 cm deep, 8 cm across.
  caps[kCamera] = {world(5, Vec3(0, 0, 0.015)), world(5, Vec3(0, 0, 0.065)), 0.045};
  if (robot_.hasGantry()) {
    caps[kBaseColumn] = {base * Vec3(0, 0, -0.05), base * Vec3(0, 0, -1.6), 0.06};  // base z points down
  } else if (robot_.hasMovingBase()) {
    // The rail trolley: a 20 cm wide column under the arm, down to 5 cm above the floor (it rides
    // on the rail's pipes there; lower, it would touch the floor it stands over).
    const Vec3 top = base * Vec3(0, 0, -0.05);
    caps[kBaseColumn] = {top, Vec3(top.x(), top.y(), std::min(top.z(), 0.15)), 0.1};
  } else {
    caps.resize(kBaseColumn);
  }
  return caps;
}

bool CollisionModel::selfCollision(const std::vector<Capsule>& caps) const {
  for (const auto& [i, j] : self_pairs_) {
    const Capsule& a = caps[static_cast<std::size_t>(i)];
    const Capsule& b = caps[static_cast<std::size_t>(j)];
    if (segmentDistance(a.a, a.b, b.a, b.b) < a.radius + b.radius) {
      return true;
    }
  }
  return false;
}

bool CollisionModel::environmentCollision(const std::vector<Capsule>& caps, const ObstacleGrid& obstacles) const {
  // A static base stands on its pole; a moving base is checked too.
  const std::size_t first = robot_.base().baseAxes() > 0 ? kBase : kShoulder;
  for (std::size_t i = first; i < caps.size(); ++i) {
    if (obstacles.capsuleHits(caps[i])) {
      return true;
    }
  }
  return false;
}

bool CollisionModel::inCollision(const Configuration& c, const ObstacleGrid& obstacles) const {
  const std::vector<Capsule> caps = capsules(c);
  return selfCollision(caps) || environmentCollision(caps, obstacles);
}

std::vector<StaticBox> baseStructure(const RobotModel& robot) {
  std::vector<StaticBox> boxes;
  if (robot.base().type == BaseType::StaticPole) {
    const Vec3 top = robot.base().world_from_base_link.translation();
    const Vec3 size = robot.base().pole_size;
    // The pole stands on the floor and ends 1 cm below the arm base.
    boxes.push_back({poseFromXyzRpy(top.x(), top.y(), 0.5 * (top.z() - 0.01), 0, 0, 0), Vec3(size.x(), size.y(), top.z() - 0.01)});
  }
  return boxes;
}

Aabb planningRegion(const RobotModel& robot) {
  Configuration lo = robot.base().start;
  Configuration hi = robot.base().start;
  lo.head(robot.base().baseAxes()) = robot.base().travelLower();
  hi.head(robot.base().baseAxes()) = robot.base().travelUpper();
  Aabb region;
  region.extend(robot.worldFromArmBase(lo).translation() - Vec3::Constant(1.2));
  region.extend(robot.worldFromArmBase(hi).translation() + Vec3::Constant(1.2));
  region.min.z() = std::max(region.min.z(), -0.1);
  return region;
}

std::vector<StaticBox> sceneStructure(const scene::Scene& scene, const RobotModel& robot) {
  std::vector<StaticBox> boxes;
  for (const scene::Model& model : scene.models) {
    if (model.is_plant) {
      continue;
    }
    for (const scene::Element& e : model.collisions) {
      const Pose pose = model.world_from_model * e.model_from_element;
      const scene::Shape& shape = e.shape;
      switch (shape.kind) {
        case scene::ShapeKind::Box:
          boxes.push_back({pose, shape.size});
          break;
        case scene::ShapeKind::Cylinder:
          boxes.push_back({pose, Vec3(2 * shape.radius, 2 * shape.radius, shape.length)});
          break;
        case scene::ShapeKind::Sphere:
          boxes.push_back({pose, Vec3::Constant(2 * shape.radius)});
          break;
        case scene::ShapeKind::Plane: {
          // A slab under the plane, as wide as the plane (SDF's 0 × 0 means unbounded).
          const Vec3 n = shape.normal.normalized();
          const Eigen::Quaterniond turn = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), n);
          Pose slab = pose;
          slab.rotate(turn);
          slab.translate(Vec3(0, 0, -0.5));
          const double wx = shape.size.x() > 0 ? shape.size.x() : 1000.0;
          const double wy = shape.size.y() > 0 ? shape.size.y() : 1000.0;
          boxes.push_back({slab, Vec3(wx, wy, 1.0)});
          break;
        }
        case scene::ShapeKind::Mesh:
          break;
      }
    }
  }
  const std::vector<StaticBox> base = baseStructure(robot);
  boxes.insert(boxes.end(), base.begin(), base.end());
  return boxes;
}

ObstacleGrid structureObstacles(const scene::Scene& scene, const RobotModel& robot, double cell_size) {
  ObstacleGrid grid(planningRegion(robot), cell_size);
  for (const StaticBox& box : sceneStructure(scene, robot)) {
    grid.addBox(box);
  }
  return grid;
}

void clearAroundArm(ObstacleGrid& grid, const CollisionModel& model, const Configuration& c, double margin) {
  for (const Capsule& capsule : model.capsules(c)) {
    grid.clearCellsTouching(capsule, margin);
  }
}

RailLayout railBesidePlants(const scene::Scene& scene, std::optional<double> length) {
  const Aabb plants = scene.plantBounds();
  if (plants.empty()) {
    throw InputError(fmt::format("{}: a rail runs beside the plants, and the scene has none", scene.source));
  }
  const double row_length = plants.max.x() - plants.min.x();
  RailLayout rail;
  rail.length = length.value_or(row_length + 2.0 * kRailPastRow);
  const double centre = 0.5 * (plants.min.x() + plants.max.x());
  rail.start = Vec3(centre - 0.5 * rail.length, plants.min.y() - kRailBesidePlants, 0.0);
  return rail;
}

BaseConfig baseForScene(const scene::Scene& scene, const std::string& override_name, double rail_height) {
  const std::string name = !override_name.empty()                        ? override_name
                           : scene.base == scene::BaseKind::CeilingGantry ? "gantry"
                           : scene.base == scene::BaseKind::Rail          ? "rail"
                                                                           : "static";
  if (name == "rail") {
    const RailLayout rail = railBesidePlants(scene);
    return BaseConfig::rail(rail.start + Vec3(0, 0, rail_height), rail.length);
  }
  return BaseConfig::byName(name, "--base");
}

}  // namespace fruitcover::robot
