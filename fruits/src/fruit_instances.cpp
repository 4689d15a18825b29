#include "fruitcover/fruits/fruit_instances.hpp"

#include <Eigen/Eigenvalues>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <cstdint>
#include <deque>
#include <mutex>
#include <numeric>
#include <set>
#include <tuple>
#include <unordered_set>

namespace fruitcover::fruits {
namespace {

using Key = octomap::OcTreeKey;
using KeyHash = octomap::OcTreeKey::KeyHash;

bool instanceKeyLess(const Key& a, const Key& b) {
  return std::tie(a[2], a[1], a[0]) < std::tie(b[2], b[1], b[0]);
}

template <class Visit>
void forEachInstanceNeighbour(const Key& key, Visit&& visit) {
  for (int dz = -1; dz <= 1; ++dz) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        visit(Key(static_cast<octomap::key_type>(key[0] + dx), static_cast<octomap::key_type>(key[1] + dy),
                  static_cast<octomap::key_type>(key[2] + dz)));
      }
    }
  }
}

/// The 26-neighbours of each of `keys` (sorted by instanceKeyLess, no repeats) among `keys`, as
/// indices in forEachInstanceNeighbour's order: those of key i are neighbours[first[i]] up to
/// neighbours[first[i + 1]].
struct NeighbourTable {
  std::vector<std::uint32_t> first;
  std::vector<std::uint32_t> neighbours;
};

// Instances are put together after every motion over every ROI voxel's neighbours, and a row
// holds a million of them. The keys are sorted by (z, y, x), so each (z, y) row is a run, and a
// key's neighbours in a nearby row are found by a pointer that moves along that row with x, not
// by 26 hash lookups.
NeighbourTable neighbourTableOf(const std::vector<Key>& keys) {
  const std::size_t count = keys.size();
  const auto rowOf = [](const Key& k) { return (std::uint32_t{k[2]} << 16) | k[1]; };
  std::vector<std::uint32_t> row_begin;  // the first index of each row, and count at the end
  std::unordered_map<std::uint32_t, std::uint32_t> row_index;
  for (std::size_t i = 0; i < count; ++i) {
    if (i == 0 || rowOf(keys[i]) != rowOf(keys[i - 1])) {
      row_index.emplace(rowOf(keys[i]), static_cast<std::uint32_t>(row_begin.size()));
      row_begin.push_back(static_cast<std::uint32_t>(i));
    }
  }
  row_begin.push_back(static_cast<std::uint32_t>(count));
  NeighbourTable table;
  table.first.assign(count + 1, 0);
  table.neighbours.reserve(8 * count);
  for (std::size_t r = 0; r + 1 < row_begin.size(); ++r) {
    const Key& head = keys[row_begin[r]];
    // The nine rows around this one in (dz, dy) order, each with its moving pointer.
    std::array<std::uint32_t, 9> pointer{};
    std::array<std::uint32_t, 9> end{};
    for (int dz = -1, n = 0; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy, ++n) {
        const Key other(head[0], static_cast<octomap::key_type>(head[1] + dy), static_cast<octomap::key_type>(head[2] + dz));
        const auto it = row_index.find(rowOf(other));
        pointer[static_cast<std::size_t>(n)] = it == row_index.end() ? 0 : row_begin[it->second];
        end[static_cast<std::size_t>(n)] = it == row_index.end() ? 0 : row_begin[it->second + 1];
      }
    }
    for (std::uint32_t i = row_begin[r]; i < row_begin[r + 1]; ++i) {
      const int x = keys[i][0];
      for (std::size_t n = 0; n < 9; ++n) {
        std::uint32_t& p = pointer[n];
        while (p < end[n] && keys[p][0] < x - 1) ++p;
        for (std::uint32_t q = p; q < end[n] && keys[q][0] <= x + 1; ++q) {
          if (q != i) table.neighbours.push_back(q);
        }
      }
      table.first[i + 1] = static_cast<std::uint32_t>(table.neighbours.size());
    }
  }
  return table;
}

// The direction from the known free space beside `members` into them (unit; zero when no face
// neighbour is known free). The cameras saw these voxels from their free side, so a fruit's centre
// lies the other way: a stand-in for the view direction where no segment recorded one.
Vec3 inwardFromFreeSpace(const map::RoiOcTree& tree, const std::vector<Key>& members) {
  static constexpr std::array<std::array<int, 3>, 6> kFaces{{{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}}};
  Vec3 outward = Vec3::Zero();
  for (const Key& key : members) {
    for (const auto& d : kFaces) {
      const Key n(static_cast<octomap::key_type>(key[0] + d[0]), static_cast<octomap::key_type>(key[1] + d[1]),
                  static_cast<octomap::key_type>(key[2] + d[2]));
      const map::RoiOcTreeNode* node = tree.search(n);
      if (node != nullptr && !tree.isNodeOccupied(node)) outward += Vec3(d[0], d[1], d[2]);
    }
  }
  return outward.norm() > 0.0 ? Vec3(-outward.normalized()) : Vec3::Zero();
}

constexpr std::size_t kMinShapePoints = 6;  // fitSuperellipsoid's least

// The direction of the points' largest variance and their mean.
std::pair<Vec3, Vec3> widestSpread(const std::vector<Vec3>& points) {
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : points) mean += p;
  mean /= static_cast<double>(std::max<std::size_t>(points.size(), 1));
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const Vec3& p : points) covariance += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  return {solver.eigenvectors().col(2), mean};  // eigenvalues ascending
}

int findInstanceRoot(std::vector<int>& parent, int id) {
  while (parent[static_cast<std::size_t>(id)] != id) {
    parent[static_cast<std::size_t>(id)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(id)])];
    id = parent[static_cast<std::size_t>(id)];
  }
  return id;
}

// Joins the sets of `a` and `b`; the lower root stays the root, so every set's root is its lowest id.
void uniteInstanceRoots(std::vector<int>& parent, int a, int b) {
  const int ra = findInstanceRoot(parent, a);
  const int rb = findInstanceRoot(parent, b);
  parent[static_cast<std::size_t>(std::max(ra, rb))] = std::min(ra, rb);
}

// Points every id straight at its root.
void flattenInstanceRoots(std::vector<int>& parent) {
  for (std::size_t id = 0; id < parent.size(); ++id) parent[id] = findInstanceRoot(parent, static_cast<int>(id));
}

// Directions spread evenly over the sphere (a Fibonacci lattice), for surface sampling.
const std::vector<Vec3>& instanceSurfaceDirections() {
  static const std::vector<Vec3> directions = [] {
    constexpr int kCount = 256;
    std::vector<Vec3> out;
    out.reserve(kCount);
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < kCount; ++i) {
      const double z = 1.0 - (2.0 * i + 1.0) / kCount;
      const double r = std::sqrt(1.0 - z * z);
      out.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
    }
    return out;
  }();
  return directions;
}

// Runs `fit(i)` for i in [0, n) side by side. Isolated: the caller (RoiMap::fruitInstances)
// holds its cache's lock, and a thread waiting here must not pick up an outer task that asks
// for the instances again and would wait on that lock.
template <class Fit>
void fitEach(std::size_t n, const Fit& fit) {
  tbb::this_task_arena::isolate([&] { tbb::parallel_for(std::size_t{0}, n, fit); });
}

}  // namespace

struct FruitInstanceTracker::FitMemo {
  struct Entry {
    std::vector<Vec3> points;
    Vec3 view;
    std::array<double, 9> params;
    ShapeFitResult result;
  };
  using Table = std::unordered_map<std::uint64_t, std::vector<Entry>>;
  std::mutex mutex;
  /// Fits used in this generation and in the one before. A generation ends when it holds
  /// kGenerationPoints points, not with every call: the fits of a group looked up whole
  /// (GroupMemo) are not asked for while it stays unchanged, and are wanted again when it changes.
  Table current;
  Table previous;
  std::size_t current_points = 0;
  static constexpr std::size_t kGenerationPoints = 1'000'000;  // ~50 MB of points and fits at most
  void add(std::uint64_t key, Entry entry) {
    current_points += entry.points.size();
    current[key].push_back(std::move(entry));
  }
  void startCall() {
    if (current_points < kGenerationPoints) return;
    previous = std::move(current);
    current.clear();
    current_points = 0;
  }

  static std::array<double, 9> paramsOf(const ShapeFitParams& p) {
    return {p.axis_prior, p.exponent_prior, p.size_prior, p.typical_axis, p.min_axis,
            p.max_axis,   static_cast<double>(p.max_evaluations), p.robust_scale, 0.0};
  }
  // FNV-1a over the inputs' bytes (values, not padding: doubles only).
  static std::uint64_t hashOf(const std::vector<Vec3>& points, const Vec3& view, const std::array<double, 9>& params) {
    std::uint64_t h = 1469598103934665603ULL;
    const auto mix = [&h](double v) {
      std::uint64_t bits = 0;
      std::memcpy(&bits, &v, sizeof bits);
      h = (h ^ bits) * 1099511628211ULL;
    };
    for (const Vec3& p : points) { mix(p.x()); mix(p.y()); mix(p.z()); }
    mix(view.x()); mix(view.y()); mix(view.z());
    for (const double v : params) mix(v);
    return h;
  }
  static const Entry* find(const Table& table, std::uint64_t key, const std::vector<Vec3>& points, const Vec3& view,
                           const std::array<double, 9>& params) {
    const auto it = table.find(key);
    if (it == table.end()) return nullptr;
    for (const Entry& e : it->second) {
      if (e.params == params && e.view == view && e.points == points) return &e;
    }
    return nullptr;
  }
};

struct FruitInstanceTracker::GroupMemo {
  /// Everything resolveGroup reads of a group, in the group's order.
  struct Input {
    std::vector<int> labels;
    std::vector<std::vector<Key>> members;
    std::vector<std::vector<Vec3>> points;
    std::vector<Vec3> view_sums;
    std::vector<std::pair<int, int>> separate;  ///< label pairs of the group seen apart
    std::array<double, 9> params{};
    std::uint64_t hash = 0;
  };
  using Table = std::unordered_map<std::uint64_t, std::vector<std::pair<Input, std::shared_ptr<const GroupResult>>>>;
  std::mutex mutex;
  Table current;   ///< groups used since instances() last started
  Table previous;  ///< groups the call before used

  /// A group's input as the call sees it: the candidates by reference (a call looks up every
  /// group of a row, nearly all found, so their voxels and points are not copied to be looked up).
  struct Probe {
    const std::vector<Candidate>* candidates = nullptr;
    const std::vector<std::size_t>* group = nullptr;
    std::vector<std::pair<int, int>> separate;
    std::array<double, 9> params{};
    std::uint64_t hash = 0;
  };
  static Probe probeOf(const std::vector<Candidate>& candidates, const std::vector<std::size_t>& group,
                       const SeparateVotes& separate, const ShapeFitParams& fit) {
    Probe probe;
    probe.candidates = &candidates;
    probe.group = &group;
    std::uint64_t h = 1469598103934665603ULL;  // FNV-1a over the values
    const auto mix = [&h](std::uint64_t bits) { h = (h ^ bits) * 1099511628211ULL; };
    const auto mixDouble = [&mix](double v) {
      std::uint64_t bits = 0;
      std::memcpy(&bits, &v, sizeof bits);
      mix(bits);
    };
    std::vector<int> labels;
    for (const std::size_t i : group) {
      const Candidate& c = candidates[i];
      labels.push_back(c.label);
      mix(static_cast<std::uint64_t>(c.label));
      for (const Key& k : c.members) mix((std::uint64_t{k[0]} << 32) | (std::uint64_t{k[1]} << 16) | k[2]);
      for (const Vec3& p : c.points) { mixDouble(p.x()); mixDouble(p.y()); mixDouble(p.z()); }
      mixDouble(c.view_sum.x()); mixDouble(c.view_sum.y()); mixDouble(c.view_sum.z());
    }
    std::sort(labels.begin(), labels.end());
    labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
    for (std::size_t a = 0; a < labels.size(); ++a) {
      for (std::size_t b = a + 1; b < labels.size(); ++b) {
        if (labels[a] != 0 && separate.count({labels[a], labels[b]}) > 0) {
          probe.separate.emplace_back(labels[a], labels[b]);
          mix((static_cast<std::uint64_t>(labels[a]) << 32) | static_cast<std::uint32_t>(labels[b]));
        }
      }
    }
    probe.params = FitMemo::paramsOf(fit);
    for (const double v : probe.params) mixDouble(v);
    probe.hash = h;
    return probe;
  }
  static bool matches(const Input& stored, const Probe& probe) {
    const std::vector<std::size_t>& group = *probe.group;
    if (stored.hash != probe.hash || stored.labels.size() != group.size() || stored.params != probe.params ||
        stored.separate != probe.separate) {
      return false;
    }
    for (std::size_t k = 0; k < group.size(); ++k) {
      const Candidate& c = (*probe.candidates)[group[k]];
      if (stored.labels[k] != c.label || stored.view_sums[k] != c.view_sum || stored.members[k] != c.members ||
          stored.points[k] != c.points) {
        return false;
      }
    }
    return true;
  }
  /// The input a missed group is stored under (its candidates' values copied).
  static Input inputOf(const Probe& probe) {
    Input in;
    for (const std::size_t i : *probe.group) {
      const Candidate& c = (*probe.candidates)[i];
      in.labels.push_back(c.label);
      in.members.push_back(c.members);
      in.points.push_back(c.points);
      in.view_sums.push_back(c.view_sum);
    }
    in.separate = probe.separate;
    in.params = probe.params;
    in.hash = probe.hash;
    return in;
  }
  /// The stored result of the group, or null. What the previous call stored is moved over to this
  /// call's table (the previous table is dropped when the next call starts).
  std::shared_ptr<const GroupResult> lookUp(const Probe& probe) {
    const std::lock_guard lock(mutex);
    if (const auto it = current.find(probe.hash); it != current.end()) {
      for (const auto& [stored, result] : it->second) {
        if (matches(stored, probe)) return result;
      }
    }
    const auto it = previous.find(probe.hash);
    if (it == previous.end()) return nullptr;
    for (auto& entry : it->second) {
      if (!matches(entry.first, probe)) continue;
      const std::shared_ptr<const GroupResult> found = entry.second;
      current[probe.hash].emplace_back(std::move(entry.first), found);
      entry.first = Input{};  // moved over: never matches again
      return found;
    }
    return nullptr;
  }
  void store(Input in, std::shared_ptr<const GroupResult> result) {
    const std::lock_guard lock(mutex);
    const std::uint64_t hash = in.hash;
    current[hash].emplace_back(std::move(in), std::move(result));
  }
};

FruitInstanceTracker::FruitInstanceTracker(InstanceParams params)
    : params_(params), memo_(std::make_shared<FitMemo>()), group_memo_(std::make_shared<GroupMemo>()) {}

std::vector<std::vector<std::size_t>> FruitInstanceTracker::interactionGroups(const std::vector<Candidate>& candidates,
                                                                              double resolution) const {
  // Two candidates act on each other only within two voxels (mergeExplainedParts, refineTouching)
  // or with their points' boxes within fragment_gap (mergeFragments, whose merged boxes grow to
  // the hull of what merged): boxes of voxel keys further apart than `margin` along some axis
  // never do, and groups are joined until their hulls are that far apart.
  const int margin = std::max(2, static_cast<int>(std::ceil(params_.fragment_gap / resolution)) + 2);
  struct KeyBox {
    std::array<int, 3> lo{}, hi{};
    void extend(const KeyBox& o) {
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], o.lo[a]), hi[a] = std::max(hi[a], o.hi[a]);
    }
  };
  const auto near = [margin](const KeyBox& a, const KeyBox& b) {
    for (int k = 0; k < 3; ++k) {
      if (b.lo[k] - a.hi[k] > margin || a.lo[k] - b.hi[k] > margin) return false;
    }
    return true;
  };
  const std::size_t n = candidates.size();
  std::vector<KeyBox> boxes(n);
  for (std::size_t i = 0; i < n; ++i) {
    KeyBox& box = boxes[i];
    box.lo = {INT32_MAX, INT32_MAX, INT32_MAX};
    box.hi = {INT32_MIN, INT32_MIN, INT32_MIN};
    for (const Key& k : candidates[i].members) {
      for (int a = 0; a < 3; ++a) box.lo[a] = std::min<int>(box.lo[a], k[a]), box.hi[a] = std::max<int>(box.hi[a], k[a]);
    }
  }
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  for (bool joined = true; joined;) {
    joined = false;
    std::vector<std::size_t> roots;
    std::vector<KeyBox> hulls(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto r = static_cast<std::size_t>(findInstanceRoot(parent, static_cast<int>(i)));
      if (r == i) {
        roots.push_back(i);
        hulls[i] = boxes[i];
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      const auto r = static_cast<std::size_t>(findInstanceRoot(parent, static_cast<int>(i)));
      if (r != i) hulls[r].extend(boxes[i]);
    }
    // Sweep along x: a hull meets only those whose x range comes within the margin.
    std::sort(roots.begin(), roots.end(), [&](std::size_t a, std::size_t b) { return hulls[a].lo[0] < hulls[b].lo[0]; });
    std::vector<std::size_t> active;
    for (const std::size_t r : roots) {
      std::erase_if(active, [&](std::size_t a) { return hulls[a].hi[0] + margin < hulls[r].lo[0]; });
      for (const std::size_t a : active) {
        if (!near(hulls[a], hulls[r])) continue;
        const int ra = findInstanceRoot(parent, static_cast<int>(a));
        const int rr = findInstanceRoot(parent, static_cast<int>(r));
        if (ra != rr) {
          parent[static_cast<std::size_t>(std::max(ra, rr))] = std::min(ra, rr);
          joined = true;
        }
      }
      active.push_back(r);
    }
  }
  std::vector<std::vector<std::size_t>> groups;
  std::vector<int> group_of_root(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const auto r = static_cast<std::size_t>(findInstanceRoot(parent, static_cast<int>(i)));
    if (group_of_root[r] < 0) {
      group_of_root[r] = static_cast<int>(groups.size());
      groups.emplace_back();
    }
    groups[static_cast<std::size_t>(group_of_root[r])].push_back(i);
  }
  return groups;
}

void FruitInstanceTracker::clear() {
  voxels_.clear();
  pair_votes_.clear();
  evidence_.clear();
  next_id_ = 1;
  first_roots_.clear();
  touch_counts_.clear();
  changed_voxels_.clear();
}

std::vector<int> FruitInstanceTracker::firstRoots() const {
  std::vector<int> parent(static_cast<std::size_t>(next_id_));
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& [pair, votes] : pair_votes_) {
    if (votes.first > votes.second) uniteInstanceRoots(parent, pair.first, pair.second);
  }
  flattenInstanceRoots(parent);
  return parent;
}

std::vector<int> FruitInstanceTracker::rootsWithTouching(std::vector<int> parent, const TouchCounts& touching) const {
  // Instances whose voxels touch and that were never seen apart more often than together (a
  // fruit first seen from two sides that no frame has yet shown whole) are one.
  if (touching.empty()) return parent;
  std::map<std::pair<int, int>, std::pair<int, int>> votes_between;
  for (const auto& [pair, votes] : pair_votes_) {
    const int a = parent[static_cast<std::size_t>(pair.first)];
    const int b = parent[static_cast<std::size_t>(pair.second)];
    if (a == b) continue;
    auto& total = votes_between[std::minmax(a, b)];
    total.first += votes.first;
    total.second += votes.second;
  }
  for (const auto& [pair, count] : touching) {
    const auto it = votes_between.find(pair);
    if (it == votes_between.end() || it->second.first >= it->second.second) uniteInstanceRoots(parent, pair.first, pair.second);
  }
  flattenInstanceRoots(parent);
  return parent;
}

template <class LabelOf>
FruitInstanceTracker::TouchCounts FruitInstanceTracker::countTouching(LabelOf&& label) const {
  TouchCounts touching;
  for (const auto& [key, record] : voxels_) {
    const int own = label(record);
    if (own == 0) continue;
    forEachInstanceNeighbour(key, [&](const Key& n) {
      const auto it = voxels_.find(n);
      if (it == voxels_.end()) return;
      const int other = label(it->second);
      if (other != 0 && other != own) ++touching[std::minmax(own, other)];
    });
  }
  return touching;
}

std::vector<int> FruitInstanceTracker::mergedRoots() const {
  // insert() leaves first_roots_, the labels and touch_counts_ up to date (refreshLabels).
  return rootsWithTouching(first_roots_.size() == static_cast<std::size_t>(next_id_) ? first_roots_ : firstRoots(),
                           touch_counts_);
}

bool FruitInstanceTracker::bookkeepingMatchesARecount() const {
  const std::vector<int> first = firstRoots();
  // Before the first segmented scan nothing has been kept (every label is 0), as mergedRoots assumes.
  if (first_roots_.size() == static_cast<std::size_t>(next_id_) && first != first_roots_) return false;
  for (const auto& [key, record] : voxels_) {
    if (record.label != labelOf(record, first)) return false;
  }
  return touch_counts_ == countTouching([&](const VoxelRecord& r) { return labelOf(r, first); });
}

void FruitInstanceTracker::refreshLabels() {
  std::vector<int> first = firstRoots();
  // Labels depend on the roots of the ids a voxel votes for; ids created since the last refresh
  // have votes only in changed voxels. So while older ids keep their roots, only those change.
  const bool older_roots_kept = std::equal(first_roots_.begin(), first_roots_.end(), first.begin());
  first_roots_ = std::move(first);
  if (!older_roots_kept) {
    for (auto& [key, record] : voxels_) record.label = labelOf(record, first_roots_);
    touch_counts_ = countTouching([](const VoxelRecord& r) { return r.label; });
    changed_voxels_.clear();
    return;
  }
  const auto untouch = [this](int a, int b, std::int64_t by) {
    if (a == 0 || b == 0 || a == b) return;
    const auto it = touch_counts_.emplace(std::minmax(a, b), 0).first;
    it->second += by;
    if (it->second == 0) touch_counts_.erase(it);
  };
  std::sort(changed_voxels_.begin(), changed_voxels_.end(), instanceKeyLess);
  changed_voxels_.erase(std::unique(changed_voxels_.begin(), changed_voxels_.end()), changed_voxels_.end());
  for (const Key& key : changed_voxels_) {
    VoxelRecord& record = voxels_.at(key);
    const int old_label = record.label;
    const int new_label = labelOf(record, first_roots_);
    if (new_label == old_label) continue;
    forEachInstanceNeighbour(key, [&](const Key& n) {
      const auto it = voxels_.find(n);
      if (it == voxels_.end()) return;
      // Each touching pair is counted from both of its voxels.
      untouch(old_label, it->second.label, -2);
      untouch(new_label, it->second.label, 2);
    });
    record.label = new_label;
  }
  changed_voxels_.clear();
}

int FruitInstanceTracker::labelOf(const VoxelRecord& record, const std::vector<int>& root) const {
  int best = 0;
  std::uint32_t best_votes = 0;
  for (std::size_t i = 0; i < record.votes.size(); ++i) {
    const int r = root[static_cast<std::size_t>(record.votes[i].first)];
    std::uint32_t total = 0;
    for (const auto& [id, votes] : record.votes) {
      if (root[static_cast<std::size_t>(id)] == r) total += votes;
    }
    if (total > best_votes || (total == best_votes && r < best)) {
      best = r;
      best_votes = total;
    }
  }
  return best;
}

void FruitInstanceTracker::insert(const map::RoiOcTree& tree, const LabelledScan& scan) {
  if (scan.roi.size() != scan.points.size()) return;
  const bool segmented = scan.segment.size() == scan.points.size();
  std::map<std::uint16_t, std::vector<Key>> segments;
  std::map<std::uint16_t, Eigen::Vector3d> segment_sum;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    if (scan.roi[i] == 0) continue;
    Key key;
    const Eigen::Vector3f& p = scan.points[i];
    if (!p.allFinite() || !tree.coordToKeyChecked(octomap::point3d(p.x(), p.y(), p.z()), key)) continue;
    VoxelRecord& record = voxels_[key];
    record.point_sum += p.cast<double>();
    ++record.points;
    if (segmented && scan.segment[i] != 0) {
      segments[scan.segment[i]].push_back(key);
      auto [it, inserted] = segment_sum.emplace(scan.segment[i], Eigen::Vector3d::Zero());
      it->second += p.cast<double>();
    }
  }
  if (segments.empty()) return;
  const std::vector<int> root = mergedRoots();

  // Each segment's votes over the instances its voxels hold.
  struct Choice {
    std::uint16_t segment = 0;
    std::vector<std::pair<int, std::uint32_t>> counts;  // by votes, descending
    std::uint32_t labelled = 0;
    int instance = 0;
    std::uint32_t votes = 0;
    std::vector<int> same;  // other instances this segment covers
    std::size_t size = 0;
    bool known() const { return labelled > 0; }
  };
  std::vector<Choice> choices;
  for (auto& [segment, keys] : segments) {
    std::sort(keys.begin(), keys.end(), instanceKeyLess);
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    if (static_cast<int>(keys.size()) < params_.min_segment_voxels) continue;
    // Every vote of the segment's voxels counts, not only each voxel's winner: an instance split
    // off in an earlier frame is then found again while its voxels still lean the old way.
    std::map<int, std::uint32_t> tally;
    std::size_t labelled_keys = 0;
    for (const Key& key : keys) {
      const VoxelRecord& record = voxels_.at(key);
      labelled_keys += record.votes.empty() ? 0 : 1;
      for (const auto& [id, votes] : record.votes) tally[root[static_cast<std::size_t>(id)]] += votes;
    }
    Choice choice;
    choice.segment = segment;
    choice.size = keys.size();
    choice.counts.assign(tally.begin(), tally.end());
    std::stable_sort(choice.counts.begin(), choice.counts.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
    for (const auto& [id, n] : choice.counts) choice.labelled += n;
    if (static_cast<double>(labelled_keys) < params_.labelled_share * static_cast<double>(keys.size())) {
      choice.labelled = 0;  // mostly new voxels: a new fruit, or one seen from a new side
      choice.counts.clear();
    }
    if (choice.known() && choice.counts.front().second >= params_.assign_share * choice.labelled) {
      choice.instance = choice.counts.front().first;
      choice.votes = choice.counts.front().second;
      for (std::size_t k = 1; k < choice.counts.size(); ++k) {
        if (choice.counts[k].second >= params_.overlap_share * choice.labelled) choice.same.push_back(choice.counts[k].first);
      }
    }
    choices.push_back(std::move(choice));
  }
  // Two segments of one frame are two fruits: a contested instance goes to the segment whose
  // votes are most purely for it (then the one with more); the other takes its next instance not
  // taken in this frame, else a new one.
  const auto purity = [](const Choice& c) { return c.labelled > 0 ? static_cast<double>(c.votes) / c.labelled : 0.0; };
  std::stable_sort(choices.begin(), choices.end(), [&](const Choice& a, const Choice& b) {
    if (purity(a) != purity(b)) return purity(a) > purity(b);
    return a.votes > b.votes;
  });
  std::unordered_set<int> taken;
  for (Choice& choice : choices) {
    if (choice.instance != 0 && taken.insert(choice.instance).second) continue;
    choice.instance = 0;
    choice.same.clear();
    for (const auto& [id, n] : choice.counts) {
      if (n >= params_.overlap_share * choice.labelled && !taken.count(id)) {
        choice.instance = id;
        break;
      }
    }
    if (choice.instance == 0) {
      choice.instance = next_id_++;
      evidence_.emplace_back();
    }
    taken.insert(choice.instance);
  }
  // An overlapped instance that another segment of this frame took is not the same fruit: this
  // segment's voxels that still lean to it (an earlier frame's merged segment) are claimed.
  for (Choice& choice : choices) {
    std::erase_if(choice.same, [&](int other) { return taken.count(other) > 0; });
  }
  for (std::size_t i = 0; i < choices.size(); ++i) {
    for (const int other : choices[i].same) ++pair_votes_[std::minmax(choices[i].instance, other)].first;
    for (std::size_t j = i + 1; j < choices.size(); ++j) {
      ++pair_votes_[std::minmax(choices[i].instance, choices[j].instance)].second;
    }
  }
  refreshLabels();
  const std::vector<int> new_root = mergedRoots();
  for (const Choice& choice : choices) {
    const std::vector<Key>& keys = segments.at(choice.segment);
    for (const Key& key : keys) {
      VoxelRecord& record = voxels_.at(key);
      // A voxel of an instance this segment merely overlaps keeps voting for its own.
      int target = choice.instance;
      const int current = labelOf(record, new_root);
      if (std::find(choice.same.begin(), choice.same.end(), current) != choice.same.end()) target = current;
      auto it = std::find_if(record.votes.begin(), record.votes.end(), [&](const auto& v) { return v.first == target; });
      if (it == record.votes.end()) {
        record.votes.emplace_back(target, 1);
      } else {
        ++it->second;
      }
      changed_voxels_.push_back(key);
    }
    const Eigen::Vector3d mean = segment_sum.at(choice.segment) / static_cast<double>(keys.size());
    const Eigen::Vector3d view = mean - scan.origin;
    if (view.norm() > 1e-9) evidence_[static_cast<std::size_t>(choice.instance - 1)].view_sum += view.normalized();
  }
  refreshLabels();
}

std::vector<FruitInstance> FruitInstanceTracker::instances(const map::RoiOcTree& tree, const octomap::KeySet& roi_voxels,
                                                           const ShapeFitParams& fit) const {
  return putTogether(tree, roi_voxels, fit, true);
}

std::vector<FruitInstance> FruitInstanceTracker::instancesWithoutGroups(const map::RoiOcTree& tree,
                                                                        const octomap::KeySet& roi_voxels,
                                                                        const ShapeFitParams& fit) const {
  return putTogether(tree, roi_voxels, fit, false);
}

std::vector<FruitInstance> FruitInstanceTracker::putTogether(const map::RoiOcTree& tree, const octomap::KeySet& roi_voxels,
                                                             const ShapeFitParams& fit, bool grouped) const {
  {
    const std::lock_guard lock(memo_->mutex);
    memo_->startCall();
  }
  if (grouped) {
    const std::lock_guard lock(group_memo_->mutex);
    group_memo_->previous = std::move(group_memo_->current);
    group_memo_->current.clear();
  }
  std::vector<Key> keys(roi_voxels.begin(), roi_voxels.end());
  std::sort(keys.begin(), keys.end(), instanceKeyLess);
  const std::vector<int> root = mergedRoots();
  const auto [parts, part_label] = labelledParts(keys, root);
  std::vector<std::size_t> order(parts.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (part_label[a] != part_label[b]) return part_label[a] < part_label[b];
    return parts[a].size() > parts[b].size();
  });
  const double resolution = tree.getResolution();
  // Each root's view directions, summed over its ids in ascending order.
  std::vector<Vec3> view_sum_of_root(static_cast<std::size_t>(next_id_), Vec3::Zero());
  for (int k = 1; k < next_id_; ++k) {
    view_sum_of_root[static_cast<std::size_t>(root[static_cast<std::size_t>(k)])] += evidence_[static_cast<std::size_t>(k - 1)].view_sum;
  }
  std::vector<Candidate> candidates;
  int extra_id = next_id_;
  int previous_label = -1;
  for (const std::size_t p : order) {
    const int l = part_label[p];
    const bool first_part = l != 0 && l != previous_label;
    previous_label = l;
    Candidate c;
    c.id = first_part ? l : extra_id++;
    c.label = l;
    c.members = parts[p];
    for (const Key& key : c.members) c.points.push_back(observedPoint(tree, key));
    if (first_part) c.view_sum = view_sum_of_root[static_cast<std::size_t>(l)];
    // A part no segment's evidence came with (a later part of an instance, or voxels no segment
    // reached) still has a seen side: the one its free neighbours lie on.
    if (c.view_sum.norm() <= 1e-9) c.view_sum = inwardFromFreeSpace(tree, c.members);
    candidates.push_back(std::move(c));
  }
  const SeparateVotes separate = separateVotesByRoots(root);
  std::vector<std::vector<std::size_t>> groups;
  if (grouped) {
    groups = interactionGroups(candidates, resolution);
  } else {
    groups.emplace_back(candidates.size());
    std::iota(groups.front().begin(), groups.front().end(), std::size_t{0});
  }
  // Each group is looked up by its exact input, else put together; the groups are independent,
  // so the misses run side by side, each into its own slot.
  std::vector<std::shared_ptr<const GroupResult>> results(groups.size());
  std::vector<GroupMemo::Probe> probes(groups.size());
  std::vector<std::size_t> misses;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    if (!grouped) {
      misses.push_back(g);
      continue;
    }
    probes[g] = GroupMemo::probeOf(candidates, groups[g], separate, fit);
    results[g] = group_memo_->lookUp(probes[g]);
    if (results[g] == nullptr) misses.push_back(g);
  }
  const auto localCandidates = [&](std::size_t g) {
    std::vector<Candidate> local;
    local.reserve(groups[g].size());
    for (const std::size_t i : groups[g]) local.push_back(candidates[i]);
    return local;
  };
  tbb::this_task_arena::isolate([&] {
    tbb::parallel_for(std::size_t{0}, misses.size(), [&](std::size_t m) {
      const std::size_t g = misses[m];
      results[g] = std::make_shared<const GroupResult>(resolveGroup(localCandidates(g), separate, tree, fit));
    });
  });
  if (grouped) {
    for (const std::size_t g : misses) group_memo_->store(GroupMemo::inputOf(probes[g]), results[g]);
  }
  // Ids as the whole map would give them: a part keeps its candidate's; the halves of splits are
  // numbered on from the parts' extra ids in the order of the candidates split.
  std::vector<std::tuple<std::size_t, std::size_t, std::size_t>> splits;  // (global candidate, group, k)
  for (std::size_t g = 0; g < groups.size(); ++g) {
    for (std::size_t k = 0; k < results[g]->split_from.size(); ++k) splits.emplace_back(groups[g][results[g]->split_from[k]], g, k);
  }
  std::sort(splits.begin(), splits.end());
  std::vector<std::vector<int>> split_ids(groups.size());
  for (std::size_t g = 0; g < groups.size(); ++g) split_ids[g].resize(results[g]->split_from.size());
  for (const auto& [global, g, k] : splits) split_ids[g][k] = extra_id++;
  std::vector<FruitInstance> out;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const std::size_t n = groups[g].size();
    for (FruitInstance instance : results[g]->instances) {
      const auto local = static_cast<std::size_t>(instance.id);
      instance.id = local < n ? candidates[groups[g][local]].id : split_ids[g][local - n];
      out.push_back(std::move(instance));
    }
  }
  std::sort(out.begin(), out.end(), [](const FruitInstance& a, const FruitInstance& b) { return a.id < b.id; });
  return out;
}

FruitInstanceTracker::LabelledParts FruitInstanceTracker::labelledParts(const std::vector<Key>& keys,
                                                                       const std::vector<int>& root) const {
  const std::size_t roi_count = keys.size();
  const NeighbourTable table = neighbourTableOf(keys);
  std::vector<int> label(roi_count, 0);
  std::deque<std::uint32_t> frontier;
  for (std::size_t i = 0; i < roi_count; ++i) {
    const auto it = voxels_.find(keys[i]);
    label[i] = it == voxels_.end() ? 0 : labelOf(it->second, root);
    if (label[i] != 0) frontier.push_back(static_cast<std::uint32_t>(i));
  }
  // Unlabelled ROI voxels join the instance of the labelled region they touch (breadth first,
  // so each takes its nearest labelled voxel's instance; keys in sorted order break ties).
  while (!frontier.empty()) {
    const std::uint32_t i = frontier.front();
    frontier.pop_front();
    for (std::uint32_t e = table.first[i]; e < table.first[i + 1]; ++e) {
      const std::uint32_t j = table.neighbours[e];
      if (label[j] == 0) {
        label[j] = label[i];
        frontier.push_back(j);
      }
    }
  }
  // Parts: 26-connected components of equal label; voxels never reached by a segment form their
  // own instances, and the parts of one instance after the largest get ids of their own.
  std::vector<int> part(roi_count, -1);
  LabelledParts result;
  for (std::size_t seed = 0; seed < roi_count; ++seed) {
    if (part[seed] >= 0) continue;
    const int l = label[seed];
    const int id = static_cast<int>(result.parts.size());
    std::vector<std::uint32_t> members{static_cast<std::uint32_t>(seed)};
    part[seed] = id;
    for (std::size_t m = 0; m < members.size(); ++m) {
      const std::uint32_t i = members[m];
      for (std::uint32_t e = table.first[i]; e < table.first[i + 1]; ++e) {
        const std::uint32_t j = table.neighbours[e];
        if (label[j] == l && part[j] < 0) {
          part[j] = id;
          members.push_back(j);
        }
      }
    }
    // Indices follow the keys' sorted order, so sorted indices are sorted keys.
    std::sort(members.begin(), members.end());
    std::vector<Key> member_keys;
    member_keys.reserve(members.size());
    for (const std::uint32_t i : members) member_keys.push_back(keys[i]);
    result.parts.push_back(std::move(member_keys));
    result.labels.push_back(l);
  }
  return result;
}

FruitInstanceTracker::GroupResult FruitInstanceTracker::resolveGroup(std::vector<Candidate> candidates,
                                                                     const SeparateVotes& separate,
                                                                     const map::RoiOcTree& tree,
                                                                     const ShapeFitParams& fit) const {
  const double resolution = tree.getResolution();
  const std::size_t n = candidates.size();
  for (std::size_t i = 0; i < n; ++i) candidates[i].id = static_cast<int>(i);
  // The fits are independent (each reads only its own candidate and the thread-safe memo), so
  // they run side by side; each lands in its own candidate, so the result never depends on the
  // order the threads finish in.
  fitEach(candidates.size(), [&](std::size_t i) { candidates[i].fit = fitCandidate(candidates[i], fit); });
  mergeExplainedParts(candidates, resolution, fit);
  mergeFragments(candidates, separate, resolution, fit);
  int split_id = static_cast<int>(n);
  splitElongated(candidates, split_id, resolution, fit);
  // A split may leave a half that is a piece of the neighbouring fruit, cut off with the pair.
  mergeExplainedParts(candidates, resolution, fit);
  refineTouching(candidates, resolution, fit);
  GroupResult result;
  for (std::size_t i = n; i < candidates.size(); ++i) result.split_from.push_back(static_cast<std::size_t>(candidates[i].split_from));
  for (const Candidate& c : candidates) {
    if (c.merged_into >= 0 || static_cast<int>(c.members.size()) < params_.min_voxels) continue;
    FruitInstance instance = makeInstance(tree, c);
    if (instance.surface_seen >= params_.min_surface_seen) result.instances.push_back(std::move(instance));
  }
  return result;
}

Vec3 FruitInstanceTracker::observedPoint(const map::RoiOcTree& tree, const Key& key) const {
  const auto it = voxels_.find(key);
  if (it != voxels_.end() && it->second.points > 0) return it->second.point_sum / it->second.points;
  const octomap::point3d c = tree.keyToCoord(key);
  return Vec3(c.x(), c.y(), c.z());
}

ShapeFitResult FruitInstanceTracker::fitCandidate(const Candidate& c, const ShapeFitParams& fit) const {
  const Vec3 view = c.view_sum.norm() > 1e-9 ? Vec3(c.view_sum.normalized()) : Vec3::Zero();
  const std::array<double, 9> params = FitMemo::paramsOf(fit);
  const std::uint64_t key = FitMemo::hashOf(c.points, view, params);
  {
    const std::lock_guard lock(memo_->mutex);
    if (const FitMemo::Entry* hit = FitMemo::find(memo_->current, key, c.points, view, params)) return hit->result;
    if (const FitMemo::Entry* hit = FitMemo::find(memo_->previous, key, c.points, view, params)) {
      memo_->add(key, *hit);
      return hit->result;
    }
  }
  const ShapeFitResult result = fitSuperellipsoid(c.points, view, fit);
  const std::lock_guard lock(memo_->mutex);
  memo_->add(key, {c.points, view, params, result});
  return result;
}

void FruitInstanceTracker::mergeExplainedParts(std::vector<Candidate>& candidates, double resolution,
                                               const ShapeFitParams& fit) const {
  KeyIndex owner;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (candidates[i].merged_into >= 0) continue;
    for (const Key& key : candidates[i].members) owner[key] = static_cast<int>(i);
  }
  // Parts within two voxels of each other: a fruit's far side may be cut off from its near side
  // by a ring of voxels not (yet) ROI.
  std::vector<std::set<std::size_t>> adjacent(candidates.size());
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (candidates[i].merged_into >= 0) continue;
    for (const Key& key : candidates[i].members) {
      for (int dz = -2; dz <= 2; ++dz) {
        for (int dy = -2; dy <= 2; ++dy) {
          for (int dx = -2; dx <= 2; ++dx) {
            const Key n(static_cast<octomap::key_type>(key[0] + dx), static_cast<octomap::key_type>(key[1] + dy),
                        static_cast<octomap::key_type>(key[2] + dz));
            const auto it = owner.find(n);
            if (it == owner.end()) continue;
            const auto j = static_cast<std::size_t>(it->second);
            if (j != i) adjacent[i].insert(j);
          }
        }
      }
    }
  }
  // A part whose points mostly lie on (or in) the shape fitted to a larger neighbour is more of
  // that fruit: another side of it, seen apart because of its own lobes or a leaf across it. A
  // second fruit touching the first lies mostly off its surface, so it stays apart.
  for (int pass = 0; pass < 3; ++pass) {
    std::vector<std::size_t> by_size(candidates.size());
    std::iota(by_size.begin(), by_size.end(), 0);
    std::stable_sort(by_size.begin(), by_size.end(),
                     [&](std::size_t a, std::size_t b) { return candidates[a].members.size() < candidates[b].members.size(); });
    bool changed = false;
    for (const std::size_t b : by_size) {
      Candidate& small = candidates[b];
      if (small.merged_into >= 0) continue;
      std::size_t best = b;
      double best_share = 0.0;
      for (const std::size_t a : adjacent[b]) {
        const Candidate& large = candidates[a];
        if (large.merged_into >= 0 || large.members.size() < small.members.size() || large.points.size() < 6) continue;
        // A part whose own centre lies inside the neighbour's shape is part of it even when its
        // points stray (a lobe or the stem end the neighbour's fit does not follow).
        const bool centre_inside = small.points.size() >= 6 && large.fit.shape.insideOutside(small.fit.shape.center) < 1.0;
        const double share = centre_inside ? 1.0 : explainedShare(large.fit.shape, small.points, resolution);
        if (share > best_share) {
          best_share = share;
          best = a;
        }
      }
      if (best == b || best_share < params_.explained_share) {
        changed = dissolveBetweenNeighbours(candidates, adjacent, b, resolution, fit) || changed;
        continue;
      }
      Candidate& large = candidates[best];
      large.members.insert(large.members.end(), small.members.begin(), small.members.end());
      large.points.insert(large.points.end(), small.points.begin(), small.points.end());
      large.view_sum += small.view_sum;
      large.fit = fitCandidate(large, fit);
      small.merged_into = static_cast<int>(best);
      for (const std::size_t c : adjacent[b]) {
        if (c == best) continue;
        adjacent[best].insert(c);
        adjacent[c].erase(b);
        adjacent[c].insert(best);
      }
      adjacent[best].erase(b);
      changed = true;
    }
    if (!changed) break;
  }
}

bool FruitInstanceTracker::dissolveBetweenNeighbours(std::vector<Candidate>& candidates,
                                                     std::vector<std::set<std::size_t>>& adjacent, std::size_t b,
                                                     double resolution, const ShapeFitParams& fit) const {
  // Two stacked fruits seen from a side where no depth edge parts them give one image segment
  // across both: its upper half lies on the upper fruit's surface and its lower half on the lower
  // one's, so no single neighbour explains it. When two larger neighbours' shapes together explain
  // it, each voxel goes to the neighbour whose surface is nearer.
  const Candidate& small = candidates[b];
  const auto surfaceDistance = [](const Superellipsoid& shape, const Vec3& p) {
    return std::max(radialDistance(shape, p), 0.0);  // inside counts as on it, as in explainedShare
  };
  const auto usable = [&](std::size_t a) {
    const Candidate& c = candidates[a];
    return c.merged_into < 0 && c.members.size() >= small.members.size() && c.points.size() >= 6;
  };
  std::size_t best_a = b;
  std::size_t best_b = b;
  double best_share = 0.0;
  for (const std::size_t first : adjacent[b]) {
    if (!usable(first)) continue;
    for (const std::size_t second : adjacent[b]) {
      if (second <= first || !usable(second)) continue;
      int explained = 0;
      for (const Vec3& p : small.points) {
        const double d = std::min(surfaceDistance(candidates[first].fit.shape, p), surfaceDistance(candidates[second].fit.shape, p));
        explained += d <= resolution ? 1 : 0;
      }
      const double share = static_cast<double>(explained) / static_cast<double>(small.points.size());
      if (share > best_share) {
        best_share = share;
        best_a = first;
        best_b = second;
      }
    }
  }
  if (best_a == b || best_share < params_.straddle_share) return false;
  Candidate& upper = candidates[best_a];
  Candidate& lower = candidates[best_b];
  for (std::size_t i = 0; i < small.members.size(); ++i) {
    const Vec3& p = small.points[i];
    Candidate& to = surfaceDistance(upper.fit.shape, p) <= surfaceDistance(lower.fit.shape, p) ? upper : lower;
    to.members.push_back(small.members[i]);
    to.points.push_back(p);
  }
  upper.fit = fitCandidate(upper, fit);
  lower.fit = fitCandidate(lower, fit);
  candidates[b].merged_into = static_cast<int>(best_a);
  for (const std::size_t c : adjacent[b]) {
    adjacent[c].erase(b);
    for (const std::size_t into : {best_a, best_b}) {
      if (c == into) continue;
      adjacent[into].insert(c);
      adjacent[c].insert(into);
    }
  }
  adjacent[b].clear();
  return true;
}

FruitInstanceTracker::SeparateVotes FruitInstanceTracker::separateVotesByRoots(const std::vector<int>& root) const {
  SeparateVotes separate;
  for (const auto& [pair, votes] : pair_votes_) {
    const int ra = root[static_cast<std::size_t>(pair.first)];
    const int rb = root[static_cast<std::size_t>(pair.second)];
    if (ra != rb && votes.second > 0) separate[std::minmax(ra, rb)] += votes.second;
  }
  return separate;
}

void FruitInstanceTracker::mergeFragments(std::vector<Candidate>& candidates, const SeparateVotes& separate,
                                          double resolution, const ShapeFitParams& fit) const {
  // A fruit behind a leaf is seen in pieces (left and right of the leaf, above and below it) that
  // no frame shows together, with a gap between them wider than mergeExplainedParts' two voxels.
  // Two such parts belong together when one fruit-sized, fruit-shaped surface explains both; two
  // fruits side by side need a shape longer than any fruit, or were seen apart in some frame.
  const auto boxOf = [](const Candidate& c) {
    Aabb box;
    for (const Vec3& p : c.points) box.extend(p);
    return box;
  };
  const auto gapBetween = [](const Aabb& a, const Aabb& b) {
    const Vec3 gap = (a.min - b.max).cwiseMax(b.min - a.max).cwiseMax(0.0);
    return gap.norm();
  };
  ShapeFitParams fruit_sized = fit;
  fruit_sized.max_axis = std::min(fit.max_axis, params_.max_semi_axis);
  const auto seenApart = [&](int a, int b) { return a != 0 && b != 0 && a != b && separate.count(std::minmax(a, b)) > 0; };
  for (int pass = 0; pass < 4; ++pass) {
    struct Proposal {
      std::size_t a = 0, b = 0;
      ShapeFitResult fit;
    };
    std::vector<Proposal> proposals;
    std::vector<Aabb> boxes;
    for (const Candidate& c : candidates) boxes.push_back(boxOf(c));
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      if (candidates[i].merged_into >= 0 || candidates[i].points.size() < 3) continue;
      for (std::size_t j = i + 1; j < candidates.size(); ++j) {
        if (candidates[j].merged_into >= 0 || candidates[j].points.size() < 3) continue;
        if (gapBetween(boxes[i], boxes[j]) > params_.fragment_gap) continue;
        if (seenApart(candidates[i].label, candidates[j].label)) continue;
        Candidate joined;
        joined.points = candidates[i].points;
        joined.points.insert(joined.points.end(), candidates[j].points.begin(), candidates[j].points.end());
        joined.view_sum = candidates[i].view_sum + candidates[j].view_sum;
        // The joined shape is held to fruit size: a partial surface says little about size, and a
        // shape free to grow would explain two fruits' pieces by one large sphere.
        Proposal proposal{i, j, fitCandidate(joined, fruit_sized)};
        const Superellipsoid& shape = proposal.fit.shape;
        if (shape.axes.maxCoeff() >= params_.split_aspect * shape.axes.minCoeff()) continue;
        // Most points of each part on the joined surface (not merely inside it).
        if (surfaceShare(shape, candidates[i].points, resolution) < params_.fragment_share ||
            surfaceShare(shape, candidates[j].points, resolution) < params_.fragment_share) {
          continue;
        }
        proposals.push_back(std::move(proposal));
      }
    }
    if (proposals.empty()) break;
    std::stable_sort(proposals.begin(), proposals.end(),
                     [](const Proposal& x, const Proposal& y) { return x.fit.rms_residual < y.fit.rms_residual; });
    std::vector<bool> used(candidates.size(), false);
    for (Proposal& proposal : proposals) {
      if (used[proposal.a] || used[proposal.b]) continue;
      used[proposal.a] = used[proposal.b] = true;
      const bool a_larger = candidates[proposal.a].members.size() >= candidates[proposal.b].members.size();
      Candidate& large = candidates[a_larger ? proposal.a : proposal.b];
      Candidate& small = candidates[a_larger ? proposal.b : proposal.a];
      large.members.insert(large.members.end(), small.members.begin(), small.members.end());
      large.points.insert(large.points.end(), small.points.begin(), small.points.end());
      large.view_sum += small.view_sum;
      large.fit = proposal.fit;
      if (large.label == 0) large.label = small.label;
      small.merged_into = static_cast<int>(a_larger ? proposal.a : proposal.b);
    }
  }
}

void FruitInstanceTracker::refineTouching(std::vector<Candidate>& candidates, double resolution, const ShapeFitParams& fit) const {
  // Two touching fruits seen side by side show no depth edge at their contact, so the voxels along
  // it go to whichever fruit a frame's merged segment was given. Each fruit's shape, fitted
  // robustly so that such voxels do not pull it, then claims the voxels on its own surface.
  KeyIndex owner;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (candidates[i].merged_into >= 0 || static_cast<int>(candidates[i].members.size()) < params_.min_voxels) continue;
    for (const Key& key : candidates[i].members) owner[key] = static_cast<int>(i);
  }
  std::vector<std::set<std::size_t>> touching(candidates.size());
  for (const auto& entry : owner) {
    const int own = entry.second;  // not a structured binding: clang 14 cannot capture those
    forEachInstanceNeighbour(entry.first, [&](const Key& n) {
      const auto it = owner.find(n);
      if (it != owner.end() && it->second != own) touching[static_cast<std::size_t>(own)].insert(static_cast<std::size_t>(it->second));
    });
  }
  ShapeFitParams robust = fit;
  robust.robust_scale = 0.5 * resolution;
  const auto refit_touching = [&] {  // independent fits, each into its own candidate (as in instances())
    fitEach(candidates.size(), [&](std::size_t i) {
      if (!touching[i].empty()) candidates[i].fit = fitCandidate(candidates[i], robust);
    });
  };
  refit_touching();
  for (int round = 0; round < 2; ++round) {
    std::vector<std::vector<std::pair<std::size_t, std::size_t>>> incoming(candidates.size());  // (source, index)
    std::vector<std::vector<bool>> leaving(candidates.size());
    bool moved = false;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      if (touching[i].empty()) continue;
      const Candidate& c = candidates[i];
      leaving[i].assign(c.points.size(), false);
      for (std::size_t k = 0; k < c.points.size(); ++k) {
        const double own = std::abs(radialDistance(c.fit.shape, c.points[k]));
        if (own <= resolution) continue;
        std::size_t best = i;
        double best_distance = 0.5 * resolution;
        for (const std::size_t j : touching[i]) {
          const double d = std::abs(radialDistance(candidates[j].fit.shape, c.points[k]));
          if (d <= best_distance) best = j, best_distance = d;
        }
        if (best == i) continue;
        incoming[best].emplace_back(i, k);
        leaving[i][k] = true;
        moved = true;
      }
    }
    if (!moved) break;
    const std::vector<Candidate> before = candidates;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      if (touching[i].empty()) continue;
      Candidate& c = candidates[i];
      c.members.clear();
      c.points.clear();
      for (std::size_t k = 0; k < before[i].points.size(); ++k) {
        if (leaving[i][k]) continue;
        c.members.push_back(before[i].members[k]);
        c.points.push_back(before[i].points[k]);
      }
      for (const auto& [source, k] : incoming[i]) {
        c.members.push_back(before[source].members[k]);
        c.points.push_back(before[source].points[k]);
      }
    }
    refit_touching();
  }
}

void FruitInstanceTracker::refineSplit(Candidate& a, Candidate& b, double resolution, const ShapeFitParams& fit) {
  std::vector<Vec3> points = a.points;
  points.insert(points.end(), b.points.begin(), b.points.end());
  std::vector<octomap::OcTreeKey> members = a.members;
  members.insert(members.end(), b.members.begin(), b.members.end());
  std::vector<bool> second(a.points.size(), false);
  second.resize(points.size(), true);
  ShapeFitParams robust = fit;
  robust.robust_scale = 0.5 * resolution;
  const Vec3 view = a.view_sum.norm() > 1e-9 ? Vec3(a.view_sum.normalized()) : Vec3::Zero();
  second = splitBetweenTwoShapes(points, second, view, robust);
  a.members.clear(), a.points.clear(), b.members.clear(), b.points.clear();
  for (std::size_t k = 0; k < points.size(); ++k) {
    Candidate& side = second[k] ? b : a;
    side.members.push_back(members[k]);
    side.points.push_back(points[k]);
  }
}

void FruitInstanceTracker::splitElongated(std::vector<Candidate>& candidates, int& next_extra_id, double resolution,
                                         const ShapeFitParams& fit) const {
  // Two touching fruits that no frame has shown apart are one part; its fitted shape is then about
  // twice as long as it is wide, which no fruit here is (aspect ≤ 1.3), or, seen from afar, one
  // round shape larger than any fruit. Split such a part in two (2-means on a projection), and
  // keep the split when both halves are fruit-like: less elongated, or two fruit-sized shapes
  // side by side.
  const std::size_t count = candidates.size();
  for (std::size_t i = 0; i < count; ++i) {
    if (candidates[i].merged_into >= 0 || static_cast<int>(candidates[i].members.size()) < 2 * params_.min_voxels) continue;
    const Superellipsoid& shape = candidates[i].fit.shape;
    Eigen::Index longest = 0;
    const double ratio = shape.axes.maxCoeff(&longest) / shape.axes.minCoeff();
    const bool elongated = ratio >= params_.split_aspect;
    // Two round fruits side by side seen from afar can also fit one round shape, larger than any
    // fruit here: such a part is split the same way when its halves are two fruits (below).
    const bool oversized = shape.axes.maxCoeff() > params_.max_semi_axis;
    if (!elongated && !oversized) continue;
    // An elongated shape is cut across its long axis. An oversized one is often a patch seen from
    // one side whose fit grew along the view: its points are cut across their own widest spread.
    const auto [axis, origin] = elongated ? std::pair{Vec3(shape.rotation.col(longest)), shape.center}
                                          : widestSpread(candidates[i].points);
    std::vector<double> t;
    for (const Vec3& p : candidates[i].points) t.push_back((p - origin).dot(axis));
    double lo = elongated ? -0.5 * shape.axes[longest] : *std::min_element(t.begin(), t.end());
    double hi = elongated ? 0.5 * shape.axes[longest] : *std::max_element(t.begin(), t.end());
    for (int iteration = 0; iteration < 10; ++iteration) {
      double sum_lo = 0.0, sum_hi = 0.0;
      int n_lo = 0, n_hi = 0;
      for (const double v : t) {
        if (std::abs(v - lo) <= std::abs(v - hi)) {
          sum_lo += v, ++n_lo;
        } else {
          sum_hi += v, ++n_hi;
        }
      }
      if (n_lo == 0 || n_hi == 0) break;
      lo = sum_lo / n_lo;
      hi = sum_hi / n_hi;
    }
    Candidate a = candidates[i];
    Candidate b = candidates[i];
    a.members.clear(), a.points.clear(), b.members.clear(), b.points.clear();
    for (std::size_t k = 0; k < t.size(); ++k) {
      Candidate& side = std::abs(t[k] - lo) <= std::abs(t[k] - hi) ? a : b;
      side.members.push_back(candidates[i].members[k]);
      side.points.push_back(candidates[i].points[k]);
    }
    // An oversized part may hold a whole fruit and a small piece of its neighbour: the piece
    // needs only enough points for a shape (it is reported only if it grows to min_voxels).
    const std::size_t min_half = elongated ? static_cast<std::size_t>(params_.min_voxels) : kMinShapePoints;
    if (a.members.size() < min_half || b.members.size() < min_half) continue;
    refineSplit(a, b, resolution, fit);
    if (a.members.size() < min_half || b.members.size() < min_half) continue;
    a.fit = fitCandidate(a, fit);
    b.fit = fitCandidate(b, fit);
    const auto aspect = [](const Candidate& c) { return c.fit.shape.axes.maxCoeff() / c.fit.shape.axes.minCoeff(); };
    if (elongated && (aspect(a) >= ratio || aspect(b) >= ratio)) continue;
    if (!elongated && !twoFruitsSideBySide(a.fit.shape, b.fit.shape)) continue;
    if (a.members.size() < b.members.size()) std::swap(a, b);  // the larger half keeps the id
    b.id = next_extra_id++;
    b.split_from = static_cast<int>(i);
    candidates[i] = std::move(a);
    candidates.push_back(std::move(b));
  }
}

bool FruitInstanceTracker::twoFruitsSideBySide(const Superellipsoid& a, const Superellipsoid& b) const {
  // Halves of one fruit's patch fit shapes around nearly the same centre; two fruits' centres lie
  // about their radii apart. Both must be fruit-sized.
  if (a.axes.maxCoeff() > params_.max_semi_axis || b.axes.maxCoeff() > params_.max_semi_axis) return false;
  const double radii = a.axes.mean() + b.axes.mean();
  return (a.center - b.center).norm() >= params_.apart_share * radii;
}

double FruitInstanceTracker::explainedShare(const Superellipsoid& shape, const std::vector<Vec3>& points, double tolerance,
                                            bool inside_counts) {
  if (points.empty()) return 0.0;
  int explained = 0;
  for (const Vec3& p : points) {
    const double distance = radialDistance(shape, p);  // negative inside
    explained += ((inside_counts && distance <= 0.0) || std::abs(distance) <= tolerance) ? 1 : 0;
  }
  return static_cast<double>(explained) / static_cast<double>(points.size());
}

FruitInstance FruitInstanceTracker::makeInstance(const map::RoiOcTree& tree, const Candidate& c) {
  FruitInstance instance;
  instance.id = c.id;
  instance.voxels = c.members;
  std::sort(instance.voxels.begin(), instance.voxels.end(), instanceKeyLess);
  instance.shape = c.fit.shape;
  instance.fit_rms = c.fit.rms_residual;
  instance.volume = c.fit.shape.volume();
  const double resolution = tree.getResolution();
  for (const Key& key : c.members) {
    const octomap::point3d p = tree.keyToCoord(key);
    const Vec3 centre(p.x(), p.y(), p.z());
    instance.box.extend(centre - Vec3::Constant(resolution / 2));
    instance.box.extend(centre + Vec3::Constant(resolution / 2));
  }
  const std::unordered_set<Key, KeyHash> member_set(c.members.begin(), c.members.end());
  int seen = 0;
  for (const Vec3& direction : instanceSurfaceDirections()) {
    const Vec3 s = instance.shape.radialSurfacePoint(direction);
    Key key;
    if (!tree.coordToKeyChecked(octomap::point3d(s.x(), s.y(), s.z()), key)) continue;
    bool near = member_set.count(key) > 0;
    if (!near) forEachInstanceNeighbour(key, [&](const Key& n) { near = near || member_set.count(n) > 0; });
    seen += near ? 1 : 0;
    if (!near) instance.unseen_direction += direction;
  }
  instance.surface_seen = static_cast<double>(seen) / static_cast<double>(instanceSurfaceDirections().size());
  instance.unseen_direction /= static_cast<double>(instanceSurfaceDirections().size());
  return instance;
}

}  // namespace fruitcover::fruits
