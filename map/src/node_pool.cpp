// The pool behind RoiOcTreeNode's operator new and delete. Hand-written because the node's
// allocation pattern (millions of equal 16-byte blocks, made and freed on any of TBB's threads)
// is what a general allocator does worst, and no Debian-packaged pool fits: Boost.Pool's
// singleton pools lock on every call, std::pmr pools are not thread-safe or lock likewise.
//
// Each thread keeps a free list; lists longer than two batches hand a batch to a depot under a
// mutex, and a thread whose list is empty takes a batch from there before carving a new slab.
// Slabs are never returned to the system: the depot keeps them reachable, and freed blocks are
// reused by the next tree. Address-sanitizer builds use plain operator new, so that it still
// sees every node's lifetime.

#include "fruitcover/map/roi_octree.hpp"

#include <cstdint>
#include <memory>
#include <mutex>
#include <new>
#include <vector>

#if defined(__SANITIZE_ADDRESS__)
#define FRUITCOVER_NODE_POOL 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FRUITCOVER_NODE_POOL 0
#endif
#endif
#ifndef FRUITCOVER_NODE_POOL
#define FRUITCOVER_NODE_POOL 1
#endif

namespace fruitcover::map {
namespace {

#if FRUITCOVER_NODE_POOL

struct FreeBlock {
  FreeBlock* next;
};
constexpr std::size_t kBlockBytes = sizeof(RoiOcTreeNode);
static_assert(kBlockBytes >= sizeof(FreeBlock) && kBlockBytes % alignof(RoiOcTreeNode) == 0);
constexpr std::size_t kBatch = 4096;                // blocks moved between a thread and the depot at once
constexpr std::size_t kSlabBlocks = 16 * kBatch;    // 1 MB of 16-byte nodes per slab

// A list of exactly kBatch blocks.
struct Batch {
  FreeBlock* head = nullptr;
};

// Shared by all threads; made on first use and never destroyed, so that trees destroyed during
// the program's exit (static objects) still find it.
class Depot {
 public:
  bool take(Batch& batch) {
    const std::lock_guard lock(mutex_);
    if (batches_.empty()) return false;
    batch = batches_.back();
    batches_.pop_back();
    return true;
  }
  void give(const Batch& batch) {
    const std::lock_guard lock(mutex_);
    batches_.push_back(batch);
  }
  // A new slab, cut into kSlabBlocks / kBatch batches: one returned, the others kept.
  Batch carve() {
    auto slab = std::make_unique_for_overwrite<std::byte[]>(kSlabBlocks * kBlockBytes);
    std::vector<Batch> made(kSlabBlocks / kBatch);
    for (std::size_t b = 0; b < made.size(); ++b) {
      std::byte* first = slab.get() + b * kBatch * kBlockBytes;
      for (std::size_t i = 0; i < kBatch; ++i) {
        auto* block = ::new (first + i * kBlockBytes) FreeBlock{nullptr};
        block->next = i + 1 < kBatch ? reinterpret_cast<FreeBlock*>(first + (i + 1) * kBlockBytes) : nullptr;
      }
      made[b].head = reinterpret_cast<FreeBlock*>(first);
    }
    const std::lock_guard lock(mutex_);
    slabs_.push_back(std::move(slab));
    batches_.insert(batches_.end(), made.begin() + 1, made.end());
    return made.front();
  }

 private:
  std::mutex mutex_;
  std::vector<Batch> batches_;
  std::vector<std::unique_ptr<std::byte[]>> slabs_;
};

Depot& depot() {
  static Depot* const instance = new Depot();  // never destroyed (see Depot)
  return *instance;
}

// A thread's free list. Trivially destructible on purpose: a thread that ends leaves its blocks
// behind (at most two batches) rather than run a destructor that trees destroyed later in the
// program's exit would outlive.
struct ThreadList {
  FreeBlock* head;
  std::size_t count;
};
thread_local ThreadList tl_list{nullptr, 0};

void* allocateBlock() {
  ThreadList& list = tl_list;
  if (list.head == nullptr) {
    Batch batch;
    if (!depot().take(batch)) batch = depot().carve();
    list.head = batch.head;
    list.count = kBatch;
  }
  FreeBlock* block = list.head;
  list.head = block->next;
  --list.count;
  return block;
}

void freeBlock(void* pointer) {
  ThreadList& list = tl_list;
  auto* block = static_cast<FreeBlock*>(pointer);
  block->next = list.head;
  list.head = block;
  if (++list.count < 2 * kBatch) return;
  // Hand the first kBatch blocks to the depot.
  FreeBlock* last = list.head;
  for (std::size_t i = 1; i < kBatch; ++i) last = last->next;
  const Batch batch{list.head};
  list.head = last->next;
  last->next = nullptr;
  list.count -= kBatch;
  depot().give(batch);
}

#endif

}  // namespace

void* RoiOcTreeNode::operator new(std::size_t size) {
#if FRUITCOVER_NODE_POOL
  if (size == sizeof(RoiOcTreeNode)) return allocateBlock();
#endif
  return ::operator new(size);
}

void RoiOcTreeNode::operator delete(void* block, std::size_t size) noexcept {
  if (block == nullptr) return;
#if FRUITCOVER_NODE_POOL
  if (size == sizeof(RoiOcTreeNode)) {
    freeBlock(block);
    return;
  }
#endif
  ::operator delete(block, size);
}

}  // namespace fruitcover::map
