#include "fruitcover/map/frame_inserter.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>

namespace fruitcover::map {
namespace {

using octomap::OcTreeKey;

// Interleaves the bits of x, y, z (x least significant), the order of OctoMap's child indices.
std::uint64_t spreadBits(std::uint64_t v) {
  v &= 0xFFFFULL;
  v = (v | (v << 32U)) & 0x1F00000000FFFFULL;
  v = (v | (v << 16U)) & 0x1F0000FF0000FFULL;
  v = (v | (v << 8U)) & 0x100F00F00F00F00FULL;
  v = (v | (v << 4U)) & 0x10C30C30C30C30C3ULL;
  v = (v | (v << 2U)) & 0x1249249249249249ULL;
  return v;
}
std::uint64_t morton(std::uint64_t x, std::uint64_t y, std::uint64_t z) {
  return spreadBits(x) | (spreadBits(y) << 1U) | (spreadBits(z) << 2U);
}
std::uint64_t compactBits(std::uint64_t v) {
  v &= 0x1249249249249249ULL;
  v = (v ^ (v >> 2U)) & 0x10C30C30C30C30C3ULL;
  v = (v ^ (v >> 4U)) & 0x100F00F00F00F00FULL;
  v = (v ^ (v >> 8U)) & 0x1F0000FF0000FFULL;
  v = (v ^ (v >> 16U)) & 0x1F00000000FFFFULL;
  v = (v ^ (v >> 32U)) & 0xFFFFULL;
  return v;
}
OcTreeKey keyOfMorton(std::uint64_t code) {
  return OcTreeKey(static_cast<octomap::key_type>(compactBits(code)),
                   static_cast<octomap::key_type>(compactBits(code >> 1U)),
                   static_cast<octomap::key_type>(compactBits(code >> 2U)));
}

// 8×8×8 voxels: free, occupied and ROI bits, indexed by the local Morton index, so that set bits
// come out of a brick already in tree order.
struct Brick {
  std::uint64_t free[8];
  std::uint64_t occupied[8];
  std::uint64_t roi[8];
};

// Bricks of one chunk of rays, found through a dense index over the frame's brick box (the box
// of the origin and all endpoints, which contains every voxel a ray passes).
class BrickMap {
 public:
  void reset(const Eigen::Vector3i& lo, const Eigen::Vector3i& dims) {
    lo_ = lo;
    dims_ = dims;
    index_.assign(static_cast<std::size_t>(dims.prod()), 0);
    pool_.clear();
    codes_.clear();
  }

  /// Whether brick (bx, by, bz) lies in the indexed box.
  bool contains(int bx, int by, int bz) const {
    return bx >= lo_.x() && by >= lo_.y() && bz >= lo_.z() && bx - lo_.x() < dims_.x() && by - lo_.y() < dims_.y() &&
           bz - lo_.z() < dims_.z();
  }

  /// The slot of brick (bx, by, bz), which must lie in the box (contains).
  std::uint32_t slot(int bx, int by, int bz) {
    const std::size_t i = static_cast<std::size_t>(bx - lo_.x()) +
                          static_cast<std::size_t>(dims_.x()) *
                              (static_cast<std::size_t>(by - lo_.y()) +
                               static_cast<std::size_t>(dims_.y()) * static_cast<std::size_t>(bz - lo_.z()));
    std::uint32_t& entry = index_[i];
    if (entry == 0) {
      pool_.emplace_back();
      std::memset(&pool_.back(), 0, sizeof(Brick));
      codes_.push_back(morton(static_cast<std::uint64_t>(bx), static_cast<std::uint64_t>(by),
                              static_cast<std::uint64_t>(bz)));
      entry = static_cast<std::uint32_t>(pool_.size());
    }
    return entry - 1;
  }
  Brick& brick(std::uint32_t slot_index) { return pool_[slot_index]; }
  Brick& brickAt(std::uint64_t code) {
    return pool_[slot(static_cast<int>(compactBits(code)), static_cast<int>(compactBits(code >> 1U)),
                      static_cast<int>(compactBits(code >> 2U)))];
  }

  template <class F>
  void forEach(F&& f) const {
    for (std::size_t i = 0; i < pool_.size(); ++i) {
      f(codes_[i], pool_[i]);
    }
  }

 private:
  Eigen::Vector3i lo_ = Eigen::Vector3i::Zero();
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<std::uint32_t> index_;  // 0 = no brick, else slot + 1
  std::vector<Brick> pool_;
  std::vector<std::uint64_t> codes_;
};

// Bricks along each key axis (16-bit keys, 8 keys a brick).
constexpr int kBricksPerAxis = 1 << 13;

// Bits of a 3-bit value spread to every third position (local Morton index).
constexpr unsigned kSpread3[8] = {0, 1, 8, 9, 64, 65, 72, 73};

// The bit of key k in its brick's words: the local Morton index.
unsigned brickBitIndex(unsigned x, unsigned y, unsigned z) {
  return kSpread3[x & 7U] | (kSpread3[y & 7U] << 1U) | (kSpread3[z & 7U] << 2U);
}

// Marks the end points of one chunk of rays, occupied and maybe ROI.
void markOccupied(BrickMap& map, const OcTreeKey& k, bool is_roi) {
  const unsigned index = brickBitIndex(k[0], k[1], k[2]);
  Brick& brick = map.brick(map.slot(k[0] >> 3, k[1] >> 3, k[2] >> 3));
  const std::uint64_t bit = std::uint64_t{1} << (index & 63U);
  brick.occupied[index >> 6U] |= bit;
  if (is_roi) {
    brick.roi[index >> 6U] |= bit;
  }
}

// Free marks of a batch of rays: the walks only store their keys here, and the marks are
// made afterwards in one pass. Marking inside the walk put a hard-to-predict branch (has the ray
// left the current block?) into every step; the pass has none. It marks four stretches of the
// batch in turn, since consecutive keys mostly set bits of the same word, and one stretch alone
// would make every OR wait for the last one's store.
class FreeKeyBatch {
 public:
  static constexpr std::size_t kCapacity = 1U << 15U;  // 256 KB: stays in the core's cache

  /// Room for kCapacity keys and one more ray of up to `max_ray_keys`; kept from frame to frame
  /// (fresh memory costs a page fault per 4 KB).
  void reserve(std::size_t max_ray_keys) {
    if (kCapacity + max_ray_keys > capacity_) {
      capacity_ = kCapacity + max_ray_keys;
      keys_ = std::make_unique_for_overwrite<std::uint64_t[]>(capacity_);
    }
    size_ = 0;
  }

  /// Where the next ray's keys go: the walk writes them through a local pointer (stores through
  /// a member would be reloaded after every key, as a key store might alias it), then commit().
  std::uint64_t* next() { return keys_.get() + size_; }
  void commit(const std::uint64_t* end) { size_ = static_cast<std::size_t>(end - keys_.get()); }
  static std::uint64_t pack(unsigned x, unsigned y, unsigned z) {
    return std::uint64_t{x} | (std::uint64_t{y} << 16U) | (std::uint64_t{z} << 32U);
  }
  bool full() const { return size_ >= kCapacity; }

  /// Sets the free bits of all keys so far and empties the batch.
  void markInto(BrickMap& map) {
    const std::uint64_t* keys = keys_.get();
    const std::size_t quarter = size_ / 4;
    for (std::size_t i = 0; i < quarter; ++i) {
      mark(map, keys[i]);
      mark(map, keys[i + quarter]);
      mark(map, keys[i + 2 * quarter]);
      mark(map, keys[i + 3 * quarter]);
    }
    for (std::size_t i = 4 * quarter; i < size_; ++i) {
      mark(map, keys[i]);
    }
    size_ = 0;
  }

 private:
  static void mark(BrickMap& map, std::uint64_t packed) {
    const auto x = static_cast<unsigned>(packed & 0xFFFFU);
    const auto y = static_cast<unsigned>((packed >> 16U) & 0xFFFFU);
    const auto z = static_cast<unsigned>(packed >> 32U);
    const unsigned index = brickBitIndex(x, y, z);
    const int bx = static_cast<int>(x >> 3U);
    const int by = static_cast<int>(y >> 3U);
    const int bz = static_cast<int>(z >> 3U);
    if (!map.contains(bx, by, bz)) [[unlikely]] {
      return;  // a walk wrapped at the tree's edge (see the brick box in FrameInserter::insert)
    }
    Brick& brick = map.brick(map.slot(bx, by, bz));
    brick.free[index >> 6U] |= std::uint64_t{1} << (index & 63U);
  }

  std::unique_ptr<std::uint64_t[]> keys_;
  std::size_t capacity_ = 0;
  std::size_t size_ = 0;
};

// Longest ray the inserter walks: keeps the dense brick index of a frame below ~16 M entries.
constexpr double kMaxRange = 15.0;

enum class UpdateKind : std::uint8_t { Free, Occupied, OccupiedRoi };

// The Morton code of a key (48 bits) and the kind of its update in one word: a frame has about
// a million updates, and fresh memory is dear (page faults), so they take 8 bytes each, not 16.
struct Update {
  Update() = default;  // left uninitialised: a frame's buffer is written before it is read
  Update(std::uint64_t morton_code, UpdateKind update_kind)
      : packed((morton_code << 2U) | static_cast<std::uint64_t>(update_kind)) {}
  std::uint64_t code() const { return packed >> 2U; }
  UpdateKind kind() const { return static_cast<UpdateKind>(packed & 3U); }
  std::uint64_t packed;
};

// What turning bricks into updates counted.
struct UpdateCounts {
  std::size_t occupied = 0;
  std::size_t roi = 0;
  std::size_t free = 0;
};

// One subtree of the update, left by the descent above it for a worker thread.
struct SubtreeTask {
  RoiOcTreeNode* node = nullptr;
  const Update* begin = nullptr;
  const Update* end = nullptr;
  bool created = false;
};

// Depth at which the update splits into subtrees for the threads: 64-voxel cubes (64 cm at 1 cm),
// of which a frame touches a few hundred. Each is one KnownSpace chunk, so that the threads can
// write the states too.
constexpr unsigned kSplitLevelsAboveLeaves = 6;
static_assert(kSplitLevelsAboveLeaves == KnownSpace::kChunkBits, "a subtree of the update is one known-space chunk");

// Applies Morton-sorted unique updates in one descent of the tree, as OctoMap's updateNode
// would one by one: the same leaf updates, pruning and inner values. Above the split depth the
// descent is sequential and leaves the subtrees to `tasks` (and the nodes above them, children
// first, to `deferred`, to be pruned or updated from their children once the subtrees are done);
// each subtree is then applied by its own applier, on any thread, writing the states of its
// voxels into its own known-space chunk. Node counts and ROI transitions are collected per
// applier and merged in subtree (Morton) order, so the result is the sequential one whatever the
// threads do.
class BatchApplier {
 public:
  BatchApplier(RoiOcTree& tree, const RoiUpdateRule& rule, bool want_transitions, KnownSpace* known,
               KnownSpace::ChunkWriter* chunk = nullptr)
      : tree_(tree),
        rule_(rule),
        want_transitions_(want_transitions),
        known_(known),
        chunk_(chunk),
        hit_(tree.getProbHitLog()),
        miss_(tree.getProbMissLog()),
        clamp_min_(tree.getClampingThresMinLog()),
        occupied_threshold_(tree.getOccupancyThresLog()) {}

  void apply(RoiOcTreeNode* node, unsigned depth, const Update* begin, const Update* end, bool created,
             unsigned split_depth = 0, std::vector<SubtreeTask>* tasks = nullptr,
             std::vector<RoiOcTreeNode*>* deferred = nullptr) {
    if (depth == tree_.getTreeDepth()) {
      applyLeaf(node, *begin);
      return;
    }
    if (!tree_.nodeHasChildren(node) && !created) {
      // A pruned leaf: free updates on clamped free space change nothing (OctoMap's early abort).
      const bool all_no_op = node->getLogOdds() <= clamp_min_ &&
                             std::all_of(begin, end, [](const Update& u) { return u.kind() == UpdateKind::Free; });
      if (all_no_op) {
        return;
      }
      RoiOcTree::expandUncounted(node);
      node_delta_ += 8;
    }
    const unsigned shift = 3U * (tree_.getTreeDepth() - 1U - depth);
    const Update* child_begin = begin;
    while (child_begin != end) {
      const auto child_index = static_cast<unsigned>((child_begin->code() >> shift) & 7U);
      const Update* child_end = childEnd(child_begin, end, shift, child_index);
      bool child_created = false;
      if (!tree_.nodeChildExists(node, child_index)) {
        RoiOcTree::createChildUncounted(node, child_index);
        ++node_delta_;
        child_created = true;
      }
      RoiOcTreeNode* child = tree_.getNodeChild(node, child_index);
      if (tasks != nullptr && depth + 1 == split_depth) {
        tasks->push_back({child, child_begin, child_end, child_created});
      } else {
        apply(child, depth + 1, child_begin, child_end, child_created, split_depth, tasks, deferred);
      }
      child_begin = child_end;
    }
    if (tasks != nullptr) {
      deferred->push_back(node);
    } else {
      finish(node);
    }
  }

  // The end of the updates of child `child_index`, which start at `begin`. The updates are in
  // Morton order, so a child's are contiguous: long runs are found by binary search, since a
  // linear scan at every level made the sequential descent above the subtrees read every
  // update ten times.
  static const Update* childEnd(const Update* begin, const Update* end, unsigned shift, unsigned child_index) {
    const auto in_child = [&](const Update& u) { return ((u.code() >> shift) & 7U) == child_index; };
    constexpr std::ptrdiff_t kLinear = 16;
    const Update* it = begin + 1;
    for (std::ptrdiff_t i = 1; i < kLinear && it != end; ++i, ++it) {
      if (!in_child(*it)) {
        return it;
      }
    }
    return std::partition_point(it, end, in_child);
  }

  // Prunes `node` or sets it from its children, once every child is final.
  void finish(RoiOcTreeNode* node) {
    if (tree_.pruneUncounted(node)) {
      node_delta_ -= 8;
    } else {
      RoiOcTree::updateFromChildren(node);
    }
  }

  long long nodeDelta() const { return node_delta_; }
  std::vector<RoiTransition>& transitions() { return transitions_; }

 private:
  bool isRoi(const RoiOcTreeNode* node) const {
    return node->getLogOdds() >= occupied_threshold_ && node->roiLogOdds() > rule_.threshold;
  }

  void applyLeaf(RoiOcTreeNode* leaf, const Update& update) {
    const bool was_roi = isRoi(leaf);
    if (update.kind() == UpdateKind::Free) {
      tree_.updateNodeLogOdds(leaf, miss_);
    } else {
      tree_.updateNodeLogOdds(leaf, hit_);
      leaf->addRoiLogOdds(update.kind() == UpdateKind::OccupiedRoi ? rule_.hit : rule_.miss, tree_.roiClampMin(),
                          tree_.roiClampMax());
    }
    const bool now_roi = isRoi(leaf);
    if (want_transitions_ && was_roi != now_roi) {
      transitions_.push_back({keyOfMorton(update.code()), now_roi});
    }
    const std::uint8_t state = leaf->getLogOdds() >= occupied_threshold_ ? 2 : 1;
    if (chunk_ != nullptr) {
      chunk_->set(keyOfMorton(update.code()), state);
    } else if (known_ != nullptr) {
      known_->set(keyOfMorton(update.code()), state);
    }
  }

  RoiOcTree& tree_;
  const RoiUpdateRule& rule_;
  bool want_transitions_;
  KnownSpace* known_;               // the states, set one by one (no subtree split)
  KnownSpace::ChunkWriter* chunk_;  // or the one chunk of this applier's subtree
  float hit_;
  float miss_;
  float clamp_min_;
  float occupied_threshold_;
  long long node_delta_ = 0;
  std::vector<RoiTransition> transitions_;
};

}  // namespace

struct FrameInserter::Impl {
  std::vector<BrickMap> maps;
  std::vector<FreeKeyBatch> free_keys;  // per chunk of rays, like maps
  std::vector<std::pair<std::uint64_t, const Brick*>> bricks;
  std::vector<std::size_t> first_update;  // per brick, the index of its first update
  // The frame's updates; a buffer that only grows, made without zero-filling (it is written in
  // full before it is read), since a frame has a million of them.
  std::unique_ptr<Update[]> updates;
  std::size_t update_capacity = 0;
  std::size_t update_count = 0;

  // The sorted bricks into Morton-ordered updates, bricks side by side (each writes from its
  // first update on, so the result does not depend on the threads).
  UpdateCounts makeUpdates() {
    first_update.resize(bricks.size() + 1);
    first_update[0] = 0;
    for (std::size_t i = 0; i < bricks.size(); ++i) {
      std::size_t n = 0;
      for (unsigned w = 0; w < 8; ++w) {
        n += static_cast<std::size_t>(__builtin_popcountll(bricks[i].second->occupied[w] | bricks[i].second->free[w]));
      }
      first_update[i + 1] = first_update[i] + n;
    }
    update_count = first_update.back();
    if (update_count > update_capacity) {
      updates = std::make_unique_for_overwrite<Update[]>(update_count);
      update_capacity = update_count;
    }
    const auto add = [](UpdateCounts a, const UpdateCounts& b) {
      a.occupied += b.occupied;
      a.roi += b.roi;
      a.free += b.free;
      return a;
    };
    return tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, bricks.size(), 256), UpdateCounts{},
        [&](const tbb::blocked_range<std::size_t>& range, UpdateCounts counts) {
          for (std::size_t i = range.begin(); i != range.end(); ++i) {
            writeUpdates(bricks[i].first, *bricks[i].second, updates.get() + first_update[i], counts);
          }
          return counts;
        },
        add);
  }

  static void writeUpdates(std::uint64_t code, const Brick& brick, Update* out, UpdateCounts& counts) {
    for (unsigned w = 0; w < 8; ++w) {
      std::uint64_t bits = brick.occupied[w] | brick.free[w];
      while (bits != 0) {
        const auto b = static_cast<unsigned>(__builtin_ctzll(bits));
        bits &= bits - 1;
        const std::uint64_t bit = std::uint64_t{1} << b;
        const std::uint64_t full_code = (code << 9U) | (64U * w + b);
        if ((brick.occupied[w] & bit) != 0) {
          const bool is_roi = (brick.roi[w] & bit) != 0;
          *out++ = Update(full_code, is_roi ? UpdateKind::OccupiedRoi : UpdateKind::Occupied);
          ++counts.occupied;
          counts.roi += is_roi ? 1 : 0;
        } else {
          *out++ = Update(full_code, UpdateKind::Free);
          ++counts.free;
        }
      }
    }
  }

  // The sorted updates into the tree: a sequential descent to the split depth, the subtrees
  // below it side by side, then the nodes above them children first; the outputs in subtree order.
  void applyUpdates(RoiOcTree& tree, const RoiUpdateRule& rule, bool root_created,
                    std::vector<RoiTransition>* transitions, KnownSpace* known) const {
    const unsigned depth = tree.getTreeDepth();
    const unsigned split_depth = depth > kSplitLevelsAboveLeaves ? depth - kSplitLevelsAboveLeaves : 0;
    BatchApplier top(tree, rule, transitions != nullptr, known);
    std::vector<SubtreeTask> tasks;
    std::vector<RoiOcTreeNode*> deferred;
    const Update* begin = updates.get();
    const Update* end = begin + update_count;
    top.apply(tree.getRoot(), 0, begin, end, root_created, split_depth, split_depth == 0 ? nullptr : &tasks, &deferred);
    // Each subtree's chunk is made here, on one thread; its applier then writes only there.
    std::vector<KnownSpace::ChunkWriter> chunks(tasks.size());
    if (known != nullptr) {
      for (std::size_t i = 0; i < tasks.size(); ++i) chunks[i] = KnownSpace::ChunkWriter(*known, keyOfMorton(tasks[i].begin->code()));
    }
    std::vector<std::unique_ptr<BatchApplier>> workers(tasks.size());
    tbb::parallel_for(std::size_t{0}, tasks.size(), [&](std::size_t i) {
      workers[i] = std::make_unique<BatchApplier>(tree, rule, transitions != nullptr, nullptr, known != nullptr ? &chunks[i] : nullptr);
      workers[i]->apply(tasks[i].node, split_depth, tasks[i].begin, tasks[i].end, tasks[i].created);
    });
    for (RoiOcTreeNode* node : deferred) top.finish(node);
    long long nodes = top.nodeDelta();
    if (transitions != nullptr) {  // leaves above the split: only when there is no split
      transitions->insert(transitions->end(), top.transitions().begin(), top.transitions().end());
    }
    for (const auto& worker : workers) {
      nodes += worker->nodeDelta();
      if (transitions != nullptr) {
        transitions->insert(transitions->end(), worker->transitions().begin(), worker->transitions().end());
      }
    }
    tree.addBatchNodes(nodes);
  }
};

FrameInserter::FrameInserter() : impl_(std::make_unique<Impl>()) {}
FrameInserter::~FrameInserter() = default;

InsertStats FrameInserter::insert(RoiOcTree& tree, const Eigen::Vector3d& origin_d,
                                  std::span<const Eigen::Vector3f> points, std::span<const std::uint8_t> roi,
                                  const RoiUpdateRule& rule, double max_range,
                                  std::vector<RoiTransition>* transitions, KnownSpace* known) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  InsertStats stats;
  stats.points = points.size();
  const octomap::point3d origin(static_cast<float>(origin_d.x()), static_cast<float>(origin_d.y()),
                                static_cast<float>(origin_d.z()));
  OcTreeKey origin_key;
  if (!origin_d.allFinite() || !tree.coordToKeyChecked(origin, origin_key)) {
    stats.skipped_points = points.size();
    return stats;
  }
  // Fixed chunks (not threads) own the bitmaps, so the result never depends on scheduling.
  const std::size_t chunks = std::max<std::size_t>(
      1, std::min<std::size_t>(static_cast<std::size_t>(tbb::this_task_arena::max_concurrency()), points.size() / 2048 + 1));
  impl_->maps.resize(std::max(impl_->maps.size(), chunks));
  impl_->free_keys.resize(std::max(impl_->free_keys.size(), chunks));
  // Brick box of the origin and every valid endpoint.
  Eigen::Vector3i brick_lo(origin_key[0] >> 3U, origin_key[1] >> 3U, origin_key[2] >> 3U);
  Eigen::Vector3i brick_hi = brick_lo;
  // The dense brick index spans the frame's box, so rays are bounded (kMaxRange, documented).
  const double range_limit = max_range >= 0.0 ? std::min(max_range, kMaxRange) : kMaxRange;
  for (const Eigen::Vector3f& p : points) {
    OcTreeKey k;
    const octomap::point3d q(p.x(), p.y(), p.z());
    if (p.allFinite() && (q - origin).norm() <= range_limit && tree.coordToKeyChecked(q, k)) {
      const Eigen::Vector3i b(k[0] >> 3U, k[1] >> 3U, k[2] >> 3U);
      brick_lo = brick_lo.cwiseMin(b);
      brick_hi = brick_hi.cwiseMax(b);
    }
  }
  // One brick of margin on every side: a ray whose end point lies on a voxel face can step one
  // voxel past its end key before its length stops it (OctoMap's computeRayKeys does the same, and
  // that voxel is updated as free there too), which leaves the box of the end keys when the end
  // key is a brick's first or last. Clamped to the key range; keys that still fall outside (a
  // walk wrapping at the tree's edge, ±327 m at 1 cm) are dropped by BrickMap::slot.
  brick_lo = (brick_lo - Eigen::Vector3i::Ones()).cwiseMax(0);
  brick_hi = (brick_hi + Eigen::Vector3i::Ones()).cwiseMin(kBricksPerAxis - 1);
  const Eigen::Vector3i brick_dims = brick_hi - brick_lo + Eigen::Vector3i::Ones();
  // A ray of at most range_limit walks at most that far along each axis.
  const auto max_ray_keys = static_cast<std::size_t>(3.0 * (range_limit / tree.getResolution() + 2.0));
  std::vector<std::size_t> skipped(chunks, 0);
  std::vector<std::size_t> steps(chunks, 0);
  tbb::parallel_for(std::size_t{0}, chunks, [&](std::size_t c) {
    BrickMap& map = impl_->maps[c];
    map.reset(brick_lo, brick_dims);
    FreeKeyBatch& free_keys = impl_->free_keys[c];
    free_keys.reserve(max_ray_keys);
    // Rays dealt round-robin: a cloud in image order has its long rays (walls, floor) in some
    // rows, and contiguous halves would leave one thread waiting on the other.
    for (std::size_t i = c; i < points.size(); i += chunks) {
      const Eigen::Vector3f& p = points[i];
      const octomap::point3d end_point(p.x(), p.y(), p.z());
      if (!p.allFinite() || (end_point - origin).norm() > range_limit) {
        ++skipped[c];
        continue;
      }
      OcTreeKey end_key;
      if (!tree.coordToKeyChecked(end_point, end_key)) {
        ++skipped[c];
        continue;
      }
      RayKeyWalker walker;
      if (walker.start(tree, origin, end_point)) {
        std::uint64_t* out = free_keys.next();
        steps[c] += static_cast<std::size_t>(walker.walk([&out](unsigned x, unsigned y, unsigned z) {
          *out++ = FreeKeyBatch::pack(x, y, z);
          return true;
        }));
        free_keys.commit(out);
        if (free_keys.full()) {
          free_keys.markInto(map);
        }
      }
      markOccupied(map, end_key, !roi.empty() && roi[i] != 0);
    }
    free_keys.markInto(map);
  });
  for (std::size_t c = 0; c < chunks; ++c) {
    stats.skipped_points += skipped[c];
    stats.ray_steps += steps[c];
  }
  // Merge the chunks' bricks into the first map.
  for (std::size_t c = 1; c < chunks; ++c) {
    impl_->maps[c].forEach([&](std::uint64_t code, const Brick& brick) {
      Brick& target = impl_->maps[0].brickAt(code);
      for (int w = 0; w < 8; ++w) {
        target.free[w] |= brick.free[w];
        target.occupied[w] |= brick.occupied[w];
        target.roi[w] |= brick.roi[w];
      }
    });
  }
  impl_->bricks.clear();
  impl_->maps[0].forEach([&](std::uint64_t code, const Brick& brick) { impl_->bricks.emplace_back(code, &brick); });
  std::sort(impl_->bricks.begin(), impl_->bricks.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  const UpdateCounts counts = impl_->makeUpdates();
  stats.occupied_updates = counts.occupied;
  stats.roi_updates = counts.roi;
  stats.free_updates = counts.free;
  const auto t1 = Clock::now();
  if (impl_->update_count != 0) {
    bool created = false;
    if (tree.getRoot() == nullptr) {
      tree.setRootForBatch(new RoiOcTreeNode());
      created = true;
    }
    impl_->applyUpdates(tree, rule, created, transitions, known);
  }
  const auto t2 = Clock::now();
  stats.raycast_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  stats.update_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
  return stats;
}

}  // namespace fruitcover::map
