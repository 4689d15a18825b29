#include "fruitcover/map/roi_map.hpp"

#include "fruitcover/core/config.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <limits>
#include <set>

namespace fruitcover::map {

MapParams MapParams::fromYaml(const YamlField& node) { return readCheckedParams<MapParams>(node); }

void MapParams::validate(const std::string& what) const {
  const auto check = [&](bool ok, const char* field, const std::string& expected) {
    if (!ok) {
      throw InputError(fmt::format("{}: {}: expected {}", what, field, expected));
    }
  };
  check(resolution > 0.0 && resolution <= 1.0, "resolution", "a number in (0, 1] m");
  check(prob_hit > 0.5 && prob_hit < 1.0, "prob_hit", "a probability in (0.5, 1)");
  check(prob_miss > 0.0 && prob_miss < 0.5, "prob_miss", "a probability in (0, 0.5)");
  check(clamp_min > 0.0 && clamp_min < 0.5 && clamp_max > 0.5 && clamp_max < 1.0, "clamp_min/clamp_max",
        "0 < clamp_min < 0.5 < clamp_max < 1");
  check(proximity_max_distance >= 0.0, "proximity_max_distance", "a distance ≥ 0");
  check(proximity_resolution > 0.0, "proximity_resolution", "a grid size > 0");
}

namespace {

std::unique_ptr<RoiOcTree> makeTree(const MapParams& p) {
  auto tree = std::make_unique<RoiOcTree>(p.resolution);
  tree->setProbHit(p.prob_hit);
  tree->setProbMiss(p.prob_miss);
  tree->setClampingThresMin(p.clamp_min);
  tree->setClampingThresMax(p.clamp_max);
  return tree;
}

// A leaf's voxel range [lo, lo + size) per axis from its (centre) key and depth.
std::pair<Key, unsigned> leafRange(const Key& key, unsigned depth, unsigned tree_depth) {
  const unsigned size = 1U << (tree_depth - depth);
  const unsigned half = size / 2;
  return {Key(static_cast<octomap::key_type>(key[0] - half), static_cast<octomap::key_type>(key[1] - half),
              static_cast<octomap::key_type>(key[2] - half)),
          size};
}

const int kNeighbours6[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};

Key offsetKey(const Key& k, int dx, int dy, int dz) {
  return Key(static_cast<octomap::key_type>(k[0] + dx), static_cast<octomap::key_type>(k[1] + dy),
             static_cast<octomap::key_type>(k[2] + dz));
}

bool keyLess(const Key& a, const Key& b) {
  return std::tie(a[2], a[1], a[0]) < std::tie(b[2], b[1], b[0]);
}

}  // namespace

void MapChangeLog::record(const Aabb& box) {
  changes_.emplace_back(++revision_, box);
  if (changes_.size() > kKept) changes_.pop_front();
}

void MapChangeLog::recordEverywhere() {
  everywhere_at_ = ++revision_;
  changes_.clear();
}

std::optional<Aabb> MapChangeLog::since(std::uint64_t revision) const {
  if (revision > revision_ || revision < everywhere_at_) return std::nullopt;
  if (revision == revision_) return Aabb{};
  if (changes_.empty() || changes_.front().first > revision + 1) return std::nullopt;
  Aabb box;
  for (const auto& [r, change] : changes_) {
    if (r > revision) box.extend(change);
  }
  return box;
}

namespace {

// Identities for RoiMap: a process-wide counter, the one shared state of the map library; it
// only makes identities unique and never affects a map's content.
std::uint64_t nextMapIdentity() {
  static std::atomic<std::uint64_t> next{1};
  return next.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace

std::optional<Aabb> MapChangeCursor::advance(const RoiMap& map) {
  const std::optional<Aabb> changed = map.identity_ == identity_ ? map.changes_.since(revision_) : std::nullopt;
  identity_ = map.identity_;
  revision_ = map.changes_.revision();
  return changed;
}

RoiMap::RoiMap(MapParams params)
    : params_(params),
      identity_(nextMapIdentity()),
      tree_(makeTree(params)),
      inserter_(std::make_unique<FrameInserter>()),
      known_(std::make_unique<KnownSpace>()) {
  params_.validate("map parameters");
}
RoiMap::~RoiMap() = default;
RoiMap::RoiMap(RoiMap&&) noexcept = default;
RoiMap& RoiMap::operator=(RoiMap&&) noexcept = default;

InsertStats RoiMap::insert(const LabelledScan& cloud) {
  if (!cloud.roi.empty() && cloud.roi.size() != cloud.points.size()) {
    throw InputError(fmt::format("map insert: {} points but {} ROI labels", cloud.points.size(), cloud.roi.size()));
  }
  // Every voxel a ray updates lies in the box of its origin and end point, grown by a voxel.
  Aabb touched;
  touched.extend(cloud.origin);
  for (const Eigen::Vector3f& p : cloud.points) {
    if (p.allFinite()) touched.extend(p.cast<double>());
  }
  touched.min -= Vec3::Constant(params_.resolution);
  touched.max += Vec3::Constant(params_.resolution);
  changes_.record(touched);
  std::vector<RoiTransition> transitions;
  InsertStats stats = inserter_->insert(*tree_, cloud.origin, cloud.points, cloud.roi, params_.roi, -1.0, &transitions, known_.get());
  const auto start = std::chrono::steady_clock::now();
  applyTransitions(transitions);
  stats.proximity_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

namespace {
// Proximity cells packed into one number; defined with the proximity field below.
Eigen::Vector3i unpackCell(std::uint64_t cell);
std::uint64_t packCell(const Eigen::Vector3i& c);
template <class Visit>
void forEachOffset(int reach, Visit&& visit);
}  // namespace

void RoiMap::applyTransitions(const std::vector<RoiTransition>& transitions) {
  std::vector<std::uint64_t> emptied;
  std::vector<std::uint64_t> new_cells;
  for (const RoiTransition& t : transitions) {
    const std::uint64_t cell = proximityCell(centerOf(t.key));
    if (t.now_roi) {
      roi_voxels_.insert(t.key);
      if (roi_cells_[cell]++ == 0) {
        new_cells.push_back(cell);
      }
    } else {
      roi_voxels_.erase(t.key);
      auto it = roi_cells_.find(cell);
      if (it != roi_cells_.end() && --it->second == 0) {
        roi_cells_.erase(it);
        emptied.push_back(cell);
      }
    }
  }
  if (!emptied.empty()) {
    // Distances cannot be raised incrementally: forget them within reach of each emptied cell and
    // add again every ROI cell whose reach overlaps there (within twice the reach). Outside, every
    // distance already is the minimum over those cells, so the field is the whole rebuild's, at a
    // cost bound by the emptied cells instead of by every ROI cell of a long row.
    const int reach = proximityReach();
    std::set<std::uint64_t> sources;
    for (const std::uint64_t cell : emptied) {
      const Eigen::Vector3i c = unpackCell(cell);
      forEachOffset(reach, [&](const Eigen::Vector3i& o) { proximity_.erase(packCell(c + o)); });
      forEachOffset(2 * reach, [&](const Eigen::Vector3i& o) {
        const std::uint64_t source = packCell(c + o);
        if (roi_cells_.count(source) > 0) sources.insert(source);
      });
    }
    for (const std::uint64_t cell : new_cells) sources.insert(cell);
    for (const std::uint64_t cell : sources) addToProximity(cell);
  } else {
    for (const std::uint64_t cell : new_cells) {
      addToProximity(cell);
    }
  }
}

void RoiMap::clear() {
  changes_.recordEverywhere();
  identity_ = nextMapIdentity();
  tree_->clear();
  known_->clear();
  roi_voxels_.clear();
  roi_cells_.clear();
  proximity_.clear();
}

void RoiMap::setVoxel(const Key& key, VoxelState new_state, bool roi) {
  changes_.recordEverywhere();  // deleting from a pruned node may change more than the voxel
  const bool was_roi = isRoi(key);
  if (new_state == VoxelState::Unknown) {
    tree_->deleteVoxel(key);
  } else {
    const bool occupied = new_state == VoxelState::Occupied;
    RoiOcTreeNode* node =
        tree_->setNodeValue(key, occupied ? tree_->getClampingThresMaxLog() : tree_->getClampingThresMinLog(), true);
    node->setRoiLogOdds(occupied && roi ? tree_->roiClampMax() : 0.0f);
    tree_->updateInnerOccupancy();
    tree_->prune();
  }
  known_->set(key, static_cast<std::uint8_t>(new_state));
  const bool now_roi = new_state == VoxelState::Occupied && roi;
  if (was_roi != now_roi) {
    applyTransitions({RoiTransition{key, now_roi}});
  }
}

bool RoiMap::keyOf(const Vec3& p, Key& key) const {
  return p.allFinite() && tree_->coordToKeyChecked(octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                                                   static_cast<float>(p.z())),
                                                   key);
}

Vec3 RoiMap::centerOf(const Key& key) const {
  // Per axis in double precision (the point3d overload rounds to float).
  return {tree_->keyToCoord(key[0]), tree_->keyToCoord(key[1]), tree_->keyToCoord(key[2])};
}

VoxelState RoiMap::state(const Key& key) const {
  const RoiOcTreeNode* node = tree_->search(key);
  if (node == nullptr) {
    return VoxelState::Unknown;
  }
  return tree_->isNodeOccupied(node) ? VoxelState::Occupied : VoxelState::Free;
}

VoxelState RoiMap::state(const Vec3& point) const {
  Key key;
  return keyOf(point, key) ? state(key) : VoxelState::Unknown;
}

bool RoiMap::isRoi(const Key& key) const { return roi_voxels_.count(key) > 0; }

std::vector<Key> RoiMap::roiFrontiers(const Aabb* box) const {
  KeySet seen;
  std::vector<Key> result;
  // The box first (grown by the voxel a neighbour is away): on a long row most ROI voxels are far.
  const Vec3 margin = Vec3::Constant(params_.resolution);
  const Aabb near = box != nullptr ? Aabb{box->min - margin, box->max + margin} : Aabb{};
  for (const Key& roi : roi_voxels_) {
    if (box != nullptr && !near.contains(centerOf(roi))) {
      continue;
    }
    for (const auto& d : kNeighbours6) {
      const Key n = offsetKey(roi, d[0], d[1], d[2]);
      if (!seen.insert(n).second || state(n) != VoxelState::Free) {
        continue;
      }
      if (box != nullptr && !box->contains(centerOf(n))) {
        continue;
      }
      const bool has_unknown = std::any_of(std::begin(kNeighbours6), std::end(kNeighbours6), [&](const int* e) {
        return state(offsetKey(n, e[0], e[1], e[2])) == VoxelState::Unknown;
      });
      if (has_unknown) {
        result.push_back(n);
      }
    }
  }
  std::sort(result.begin(), result.end(), keyLess);
  return result;
}

DenseRegion RoiMap::snapshot(const Aabb& box) const {
  DenseRegion region;
  Key lo;
  Key hi;
  const Vec3 margin = Vec3::Constant(params_.resolution);
  if (box.empty() || !keyOf(box.min - margin, lo) || !keyOf(box.max + margin, hi)) {
    return region;
  }
  region.min_key = lo;
  region.dims = Eigen::Vector3i(hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1);
  region.cells.assign(static_cast<std::size_t>(region.dims.prod()), 0);
  const unsigned depth_max = tree_->getTreeDepth();
  for (auto it = tree_->begin_leafs_bbx(lo, hi), end = tree_->end_leafs_bbx(); it != end; ++it) {
    const auto [leaf_lo, size] = leafRange(it.getKey(), it.getDepth(), depth_max);
    std::uint8_t value = static_cast<std::uint8_t>(tree_->isNodeOccupied(*it) ? VoxelState::Occupied : VoxelState::Free);
    if (value == static_cast<std::uint8_t>(VoxelState::Occupied) && it->roiLogOdds() > params_.roi.threshold) {
      value |= DenseRegion::kRoiBit;
    }
    int from[3];
    int to[3];
    for (int a = 0; a < 3; ++a) {
      from[a] = std::max(0, static_cast<int>(leaf_lo[a]) - static_cast<int>(lo[a]));
      to[a] = std::min(region.dims[a], static_cast<int>(leaf_lo[a]) + static_cast<int>(size) - static_cast<int>(lo[a]));
    }
    for (int z = from[2]; z < to[2]; ++z) {
      for (int y = from[1]; y < to[1]; ++y) {
        std::uint8_t* row = &region.cells[static_cast<std::size_t>(region.dims.x()) *
                                          (static_cast<std::size_t>(y) + static_cast<std::size_t>(region.dims.y()) * static_cast<std::size_t>(z))];
        std::memset(row + from[0], value, static_cast<std::size_t>(std::max(0, to[0] - from[0])));
      }
    }
  }
  return region;
}

std::size_t RoiMap::walkRay(const Vec3& origin, const Vec3& end,
                            const std::function<bool(const RayCell&)>& visit) const {
  const auto to_point = [](const Vec3& v) {
    return octomap::point3d(static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z()));
  };
  if (!origin.allFinite() || !end.allFinite()) {
    return 0;
  }
  std::size_t visited = 0;
  bool stopped = false;
  const auto step = [&](const Key& key) {
    if (stopped) {
      return;
    }
    RayCell cell{key, state(key), false};
    cell.roi = cell.state == VoxelState::Occupied && isRoi(key);
    ++visited;
    stopped = !visit(cell) || cell.state == VoxelState::Occupied;
  };
  if (!walkRayKeys(*tree_, to_point(origin), to_point(end), step)) {
    return 0;
  }
  Key end_key;
  if (!stopped && keyOf(end, end_key)) {
    step(end_key);
  }
  return visited;
}

std::vector<Key> RoiMap::generalFrontiers(const Aabb& box) const {
  const DenseRegion region = snapshot(box);
  std::vector<Key> result;
  const auto state_at = [&](int x, int y, int z) {
    return region.contains(x, y, z) ? static_cast<VoxelState>(region.at(x, y, z) & 0x0F) : VoxelState::Unknown;
  };
  // The outer layer is margin: only cells inside it are candidates.
  for (int z = 1; z + 1 < region.dims.z(); ++z) {
    for (int y = 1; y + 1 < region.dims.y(); ++y) {
      for (int x = 1; x + 1 < region.dims.x(); ++x) {
        if (state_at(x, y, z) != VoxelState::Free) {
          continue;
        }
        bool unknown = false;
        bool occupied = false;
        for (const auto& d : kNeighbours6) {
          const VoxelState s = state_at(x + d[0], y + d[1], z + d[2]);
          unknown = unknown || s == VoxelState::Unknown;
          occupied = occupied || s == VoxelState::Occupied;
        }
        if (unknown && occupied) {
          const Key key = offsetKey(region.min_key, x, y, z);
          if (box.contains(centerOf(key))) {
            result.push_back(key);
          }
        }
      }
    }
  }
  return result;
}

namespace {

Eigen::Vector3i unpackCell(std::uint64_t cell) {
  const auto axis = [](std::uint64_t v) { return static_cast<int>(static_cast<std::int64_t>(v & 0x1FFFFFULL) - (1LL << 20)); };
  return {axis(cell), axis(cell >> 21U), axis(cell >> 42U)};
}

std::uint64_t packCell(const Eigen::Vector3i& c) {
  const auto axis = [](int v) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(v) + (1LL << 20)) & 0x1FFFFFULL; };
  return axis(c.x()) | (axis(c.y()) << 21U) | (axis(c.z()) << 42U);
}

// Calls visit(offset) for every offset in the cube of half-width `reach` cells.
template <class Visit>
void forEachOffset(int reach, Visit&& visit) {
  for (int i = -reach; i <= reach; ++i) {
    for (int j = -reach; j <= reach; ++j) {
      for (int k = -reach; k <= reach; ++k) visit(Eigen::Vector3i(i, j, k));
    }
  }
}

}  // namespace

std::uint64_t RoiMap::proximityCell(const Vec3& p) const {
  return packCell((p / params_.proximity_resolution).array().floor().cast<int>());
}

int RoiMap::proximityReach() const {
  return static_cast<int>(std::ceil(params_.proximity_max_distance / params_.proximity_resolution));
}

void RoiMap::addToProximity(std::uint64_t cell) {
  const double d_max = params_.proximity_max_distance;
  const double g = params_.proximity_resolution;
  const Eigen::Vector3i c = unpackCell(cell);
  const int reach = proximityReach();
  for (int i = -reach; i <= reach; ++i) {
    for (int j = -reach; j <= reach; ++j) {
      for (int k = -reach; k <= reach; ++k) {
        const double d = g * std::sqrt(static_cast<double>(i * i + j * j + k * k));
        if (d >= d_max) {
          continue;
        }
        const auto [it, inserted] = proximity_.emplace(packCell(c + Eigen::Vector3i(i, j, k)), static_cast<float>(d));
        if (!inserted) {
          it->second = std::min(it->second, static_cast<float>(d));
        }
      }
    }
  }
}

double RoiMap::proximityDistance(const Vec3& point) const {
  const auto it = proximity_.find(proximityCell(point));
  return it == proximity_.end() ? std::numeric_limits<double>::infinity() : static_cast<double>(it->second);
}

double RoiMap::proximityWeight(const Vec3& point) const {
  const double d_max = params_.proximity_max_distance;
  const double d = proximityDistance(point);
  return d < d_max ? 0.5 + 0.5 * (d_max - d) / d_max : 0.5;
}

ProximityGrid RoiMap::proximityGrid() const {
  ProximityGrid grid;
  grid.cell_size = params_.proximity_resolution;
  if (proximity_.empty()) {
    return grid;
  }
  Eigen::Vector3i lo = Eigen::Vector3i::Constant(std::numeric_limits<int>::max());
  Eigen::Vector3i hi = Eigen::Vector3i::Constant(std::numeric_limits<int>::min());
  for (const auto& [cell, d] : proximity_) {
    const Eigen::Vector3i c = unpackCell(cell);
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  grid.min_cell = lo;
  grid.dims = hi - lo + Eigen::Vector3i::Ones();
  grid.weights.assign(static_cast<std::size_t>(grid.dims.prod()), 0.5);
  const double d_max = params_.proximity_max_distance;
  for (const auto& [cell, d] : proximity_) {
    const Eigen::Vector3i c = unpackCell(cell) - lo;
    const double distance = static_cast<double>(d);
    grid.weights[static_cast<std::size_t>(c.x()) +
                 static_cast<std::size_t>(grid.dims.x()) *
                     (static_cast<std::size_t>(c.y()) + static_cast<std::size_t>(grid.dims.y()) * static_cast<std::size_t>(c.z()))] =
        distance < d_max ? 0.5 + 0.5 * (d_max - distance) / d_max : 0.5;
  }
  return grid;
}

std::vector<RoiCluster> RoiMap::clusters(std::size_t min_voxels) const {
  std::vector<Key> keys(roi_voxels_.begin(), roi_voxels_.end());
  std::sort(keys.begin(), keys.end(), keyLess);
  KeySet visited;
  std::vector<RoiCluster> result;
  const double half = 0.5 * params_.resolution;
  for (const Key& seed : keys) {
    if (!visited.insert(seed).second) {
      continue;
    }
    RoiCluster cluster;
    std::deque<Key> queue{seed};
    while (!queue.empty()) {
      const Key k = queue.front();
      queue.pop_front();
      cluster.voxels.push_back(k);
      for (int dz = -1; dz <= 1; ++dz) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const Key n = offsetKey(k, dx, dy, dz);
            if ((dx != 0 || dy != 0 || dz != 0) && roi_voxels_.count(n) > 0 && visited.insert(n).second) {
              queue.push_back(n);
            }
          }
        }
      }
    }
    if (cluster.voxels.size() < min_voxels) {
      continue;
    }
    std::sort(cluster.voxels.begin(), cluster.voxels.end(), keyLess);
    Vec3 sum = Vec3::Zero();
    for (const Key& k : cluster.voxels) {
      const Vec3 c = centerOf(k);
      sum += c;
      cluster.box.extend(c - Vec3::Constant(half));
      cluster.box.extend(c + Vec3::Constant(half));
    }
    cluster.center = sum / static_cast<double>(cluster.voxels.size());
    result.push_back(std::move(cluster));
  }
  std::stable_sort(result.begin(), result.end(),
                   [](const RoiCluster& a, const RoiCluster& b) { return a.voxels.size() > b.voxels.size(); });
  return result;
}

MapCounts RoiMap::counts() const {
  MapCounts c;
  const unsigned depth_max = tree_->getTreeDepth();
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    const std::size_t side = std::size_t{1} << (depth_max - it.getDepth());
    const std::size_t voxels = side * side * side;
    c.known_voxels += voxels;
    if (tree_->isNodeOccupied(*it)) {
      c.occupied_voxels += voxels;
    }
  }
  c.roi_voxels = roi_voxels_.size();
  c.tree_nodes = tree_->size();
  return c;
}

void RoiMap::save(const std::filesystem::path& path) const { tree_->writeFile(path); }

void RoiMap::rebuildDerived() {
  roi_voxels_.clear();
  roi_cells_.clear();
  proximity_.clear();
  known_->clear();
  const unsigned depth_max = tree_->getTreeDepth();
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    const bool occupied = tree_->isNodeOccupied(*it);
    const auto [lo, size] = leafRange(it.getKey(), it.getDepth(), depth_max);
    for (unsigned z = 0; z < size; ++z) {
      for (unsigned y = 0; y < size; ++y) {
        for (unsigned x = 0; x < size; ++x) {
          known_->set(offsetKey(lo, static_cast<int>(x), static_cast<int>(y), static_cast<int>(z)), occupied ? 2 : 1);
        }
      }
    }
    if (!occupied || it->roiLogOdds() <= params_.roi.threshold) {
      continue;
    }
    for (unsigned z = 0; z < size; ++z) {
      for (unsigned y = 0; y < size; ++y) {
        for (unsigned x = 0; x < size; ++x) {
          roi_voxels_.insert(offsetKey(lo, static_cast<int>(x), static_cast<int>(y), static_cast<int>(z)));
        }
      }
    }
  }
  for (const Key& k : roi_voxels_) {
    ++roi_cells_[proximityCell(centerOf(k))];
  }
  for (const auto& [cell, count] : roi_cells_) {
    addToProximity(cell);
  }
}

std::size_t RoiMap::memoryBytes() const { return tree_->memoryUsage() + known_->memoryBytes(); }

RoiMap RoiMap::load(const std::filesystem::path& path, MapParams params) {
  std::unique_ptr<RoiOcTree> tree = RoiOcTree::readFile(path);
  params.resolution = tree->getResolution();
  RoiMap map(params);
  // Keep the file's values, with this map's update parameters.
  tree->setProbHit(params.prob_hit);
  tree->setProbMiss(params.prob_miss);
  tree->setClampingThresMin(params.clamp_min);
  tree->setClampingThresMax(params.clamp_max);
  map.tree_ = std::move(tree);
  map.changes_.recordEverywhere();
  map.rebuildDerived();
  return map;
}

void RoiMap::exportBinaryOcTree(const std::filesystem::path& path) const { tree_->writeBinaryOcTree(path); }

std::vector<OccupiedVoxel> RoiMap::occupiedVoxels() const {
  std::vector<OccupiedVoxel> voxels;
  const unsigned depth_max = tree_->getTreeDepth();
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) {
      continue;
    }
    const bool roi = it->roiLogOdds() > params_.roi.threshold;
    const auto [lo, size] = leafRange(it.getKey(), it.getDepth(), depth_max);
    for (unsigned z = 0; z < size; ++z) {
      for (unsigned y = 0; y < size; ++y) {
        for (unsigned x = 0; x < size; ++x) {
          const Key key = offsetKey(lo, static_cast<int>(x), static_cast<int>(y), static_cast<int>(z));
          voxels.push_back({key, centerOf(key), roi});
        }
      }
    }
  }
  return voxels;
}

}  // namespace fruitcover::map
