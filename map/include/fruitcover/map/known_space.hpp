#pragma once
/// @file
/// A flat copy of which voxels are unknown, free or occupied, kept beside the octree so that ray
/// walks (information gain, line-of-sight tests) read two bits per voxel instead of descending the
/// tree sixteen levels. Hand-written because OctoMap has no flat mirror and a dense grid over a
/// room at 1 cm would take hundreds of megabytes: this one allocates 64³-voxel chunks (64 KiB)
/// only where something is known.

#include "fruitcover/map/roi_octree.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <unordered_map>

namespace fruitcover::map {

using Key = octomap::OcTreeKey;

/// Unknown, free or occupied per voxel key, in lazily allocated chunks.
class KnownSpace {
 public:
  static constexpr unsigned kChunkBits = 6;  ///< 64 voxels per chunk edge
  static constexpr unsigned kChunkEdge = 1U << kChunkBits;
  /// Two bits per voxel: 0 unknown, 1 free, 2 occupied.
  using Chunk = std::array<std::uint64_t, kChunkEdge * kChunkEdge * kChunkEdge / 32>;

  /// 0 unknown, 1 free, 2 occupied (the values of VoxelState).
  std::uint8_t get(const Key& key) const;
  void set(const Key& key, std::uint8_t state);
  void clear() { chunks_.clear(); }
  std::size_t chunkCount() const { return chunks_.size(); }

  /// A reader that remembers the last chunk, for walks along rays (neighbouring keys are almost
  /// always in the same chunk). Cheap to make; one per thread.
  class Reader {
   public:
    explicit Reader(const KnownSpace& space) : space_(&space) {}
    std::uint8_t get(const Key& key) {
      const std::uint64_t id = chunkId(key);
      if (id != last_id_) {
        last_id_ = id;
        last_ = space_->find(id);
      }
      return last_ == nullptr ? 0 : readBits(*last_, key);
    }

   private:
    const KnownSpace* space_;
    std::uint64_t last_id_ = ~std::uint64_t{0};
    const Chunk* last_ = nullptr;
  };

 private:
  static std::uint64_t chunkId(const Key& key) {
    return (static_cast<std::uint64_t>(key[0] >> kChunkBits) << 32U) |
           (static_cast<std::uint64_t>(key[1] >> kChunkBits) << 16U) | static_cast<std::uint64_t>(key[2] >> kChunkBits);
  }
  static std::size_t bitIndex(const Key& key) {
    constexpr unsigned mask = kChunkEdge - 1U;
    return 2U * ((key[0] & mask) | ((key[1] & mask) << kChunkBits) | ((key[2] & mask) << (2U * kChunkBits)));
  }
  static std::uint8_t readBits(const Chunk& chunk, const Key& key) {
    const std::size_t bit = bitIndex(key);
    return static_cast<std::uint8_t>((chunk[bit >> 6U] >> (bit & 63U)) & 3U);
  }
  const Chunk* find(std::uint64_t id) const {
    const auto it = chunks_.find(id);
    return it == chunks_.end() ? nullptr : it->second.get();
  }

  std::unordered_map<std::uint64_t, std::unique_ptr<Chunk>> chunks_;
};

}  // namespace fruitcover::map
