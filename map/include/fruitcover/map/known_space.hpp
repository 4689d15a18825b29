#pragma once
/// @file
/// A flat copy of which voxels are unknown, free or occupied, kept beside the octree so that ray
/// walks (information gain, line-of-sight tests) read two bits per voxel instead of descending the
/// tree sixteen levels. Hand-written because OctoMap has no flat mirror and a dense grid over a
/// room at 1 cm would take hundreds of megabytes: this one allocates 64³-voxel chunks only where
/// something is known, as 8³-voxel bricks with a count of known and occupied voxels each, so that
/// a walk through all-unknown or all-free bricks never touches their bits.

#include "fruitcover/map/roi_octree.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

namespace fruitcover::map {

using Key = octomap::OcTreeKey;

/// Unknown, free or occupied per voxel key, in lazily allocated chunks.
class KnownSpace {
 public:
  static constexpr unsigned kChunkBits = 6;  ///< 64 voxels per chunk edge
  static constexpr unsigned kBricks = 512;   ///< 8³ bricks of 8³ voxels per chunk
  static constexpr std::uint16_t kBrickVoxels = 512;

  /// A 64³ chunk: two bits per voxel (0 unknown, 1 free, 2 occupied), brick by brick, and per
  /// brick the number of known and of occupied voxels.
  struct Chunk {
    std::array<std::uint64_t, kBricks * 16> bits{};
    std::array<std::uint16_t, kBricks> known{};
    std::array<std::uint16_t, kBricks> occupied{};
  };

  /// 0 unknown, 1 free, 2 occupied (the values of VoxelState).
  std::uint8_t get(const Key& key) const;
  void set(const Key& key, std::uint8_t state) { setIn(chunkFor(chunkId(key), state), key, state); }

  /// A writer for the one chunk that holds `any_key`, made (and the chunk with it) on one thread,
  /// then used on another: writers of different chunks never touch the same memory, so an
  /// insertion's subtrees (64-voxel cubes, one chunk each) write their states side by side.
  class ChunkWriter {
   public:
    ChunkWriter() = default;
    ChunkWriter(KnownSpace& space, const Key& any_key) : chunk_(space.chunkFor(chunkId(any_key), 1)) {}
    /// `key` must lie in the chunk of `any_key`.
    void set(const Key& key, std::uint8_t state) { setIn(chunk_, key, state); }

   private:
    Chunk* chunk_ = nullptr;
  };
  void clear() { chunks_.clear(); }
  std::size_t chunkCount() const { return chunks_.size(); }
  /// Bytes the chunks hold.
  std::size_t memoryBytes() const { return chunks_.size() * sizeof(Chunk); }

  /// Calls `visit(key)` for every occupied voxel, chunk by chunk in no particular order; bricks
  /// without an occupied voxel are skipped by their count, so this reads a few bits per occupied
  /// voxel instead of descending the tree for each one (the trial's per-row voxel history).
  template <class Visit>
  void forEachOccupied(Visit&& visit) const {
    for (const auto& [id, chunk] : chunks_) {
      visitOccupied(id, *chunk, visit);
    }
  }

  /// The same for the occupied voxels with lo ≤ key ≤ hi (per axis), reading only the chunks
  /// that box overlaps: a cost bound by the box, not by the map (the voxel history of a long row).
  template <class Visit>
  void forEachOccupiedIn(const Key& lo, const Key& hi, Visit&& visit) const {
    const auto inside = [&](const Key& k) {
      return k[0] >= lo[0] && k[0] <= hi[0] && k[1] >= lo[1] && k[1] <= hi[1] && k[2] >= lo[2] && k[2] <= hi[2];
    };
    for (unsigned x = lo[0] >> kChunkBits; x <= (hi[0] >> kChunkBits); ++x) {
      for (unsigned y = lo[1] >> kChunkBits; y <= (hi[1] >> kChunkBits); ++y) {
        for (unsigned z = lo[2] >> kChunkBits; z <= (hi[2] >> kChunkBits); ++z) {
          const std::uint64_t id = (static_cast<std::uint64_t>(x) << 32U) | (static_cast<std::uint64_t>(y) << 16U) | z;
          const auto it = chunks_.find(id);
          if (it == chunks_.end()) continue;
          visitOccupied(id, *it->second, [&](const Key& k) {
            if (inside(k)) visit(k);
          });
        }
      }
    }
  }

  /// The box of voxels around a key that share one state as far as the chunks and bricks tell
  /// without reading bits: a missing chunk (64³, all unknown), an octant of a chunk with nothing
  /// known (32³ or 16³, when the reader has a Directory), a brick with nothing known or with
  /// everything free (8³), or a brick of mixed states.
  struct Block {
    static constexpr std::uint8_t kMixed = 3;
    std::uint8_t state = 0;  ///< 0 unknown, 1 free, kMixed when the voxels differ
    unsigned lo[3] = {0, 0, 0};
    unsigned hi[3] = {0, 0, 0};          ///< inclusive
    const std::uint64_t* bits = nullptr;  ///< a mixed brick's bits

    /// True when the key x, y, z lies in a mixed block (a brick, 8-aligned).
    bool holdsInBrick(unsigned x, unsigned y, unsigned z) const { return ((x ^ lo[0]) | (y ^ lo[1]) | (z ^ lo[2])) < 8U; }
    /// The state of voxel x, y, z of a mixed block.
    std::uint8_t stateInBrick(unsigned x, unsigned y, unsigned z) const {
      const unsigned voxel = (x & 7U) | ((y & 7U) << 3U) | ((z & 7U) << 6U);
      return static_cast<std::uint8_t>((bits[voxel >> 5U] >> (2U * (voxel & 31U))) & 3U);
    }
  };

  /// A dense table of the chunks over the box they span, so that a walk that crosses many chunks
  /// finds each with an index instead of a hash lookup. A copy of pointers: valid until the
  /// space next gains a chunk. Falls back to the hash when the box would hold more than
  /// kMaxEntries (chunks scattered far apart), so that a table made per planning round stays
  /// within 1.5 MB.
  class Directory {
   public:
    static constexpr std::size_t kMaxEntries = std::size_t{1} << 16U;
    /// A chunk and which of its 16³ and 32³ octants hold no known voxel (bit i for octant i,
    /// numbered x fastest), so that a walk crosses those in one go too.
    struct Entry {
      const Chunk* chunk = nullptr;
      std::uint64_t unknown16 = 0;
      std::uint8_t unknown32 = 0;
    };
    explicit Directory(const KnownSpace& space);
    /// The chunk that holds `key` (null if none) with its summary.
    Entry find(const Key& key) const {
      if (table_.empty()) {
        return Entry{space_->find(chunkId(key)), 0, 0};
      }
      const unsigned x = (key[0] >> kChunkBits) - lo_[0];
      const unsigned y = (key[1] >> kChunkBits) - lo_[1];
      const unsigned z = (key[2] >> kChunkBits) - lo_[2];
      if (x >= dims_[0] || y >= dims_[1] || z >= dims_[2]) {
        return Entry{};
      }
      return table_[(static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x];
    }

   private:
    const KnownSpace* space_;
    unsigned lo_[3] = {0, 0, 0};
    unsigned dims_[3] = {0, 0, 0};
    std::vector<Entry> table_;
  };

  /// A reader that remembers the last chunk, for walks along rays (neighbouring keys are almost
  /// always in the same chunk). Cheap to make; one per thread. With a directory it finds chunks
  /// in it.
  class Reader {
   public:
    explicit Reader(const KnownSpace& space) : space_(&space) {}
    Reader(const KnownSpace& space, const Directory& directory) : space_(&space), directory_(&directory) {}
    std::uint8_t get(const Key& key) {
      const Chunk* chunk = chunkOf(key);
      return chunk == nullptr ? 0 : read(*chunk, key);
    }
    /// The block that holds `key`.
    Block block(const Key& key) {
      const Chunk* chunk = chunkOf(key);
      Block b;
      unsigned edge_mask = (1U << kChunkBits) - 1U;
      if (chunk == nullptr) {
        b.state = 0;
      } else {
        edge_mask = 7U;
        const unsigned brick = brickOf(key);
        if (chunk->known[brick] == 0) {
          b.state = 0;
          const unsigned x = key[0] & 63U;
          const unsigned y = key[1] & 63U;
          const unsigned z = key[2] & 63U;
          if (((unknown32_ >> ((x >> 5U) | ((y >> 5U) << 1U) | ((z >> 5U) << 2U))) & 1U) != 0) {
            edge_mask = 31U;
          } else if (((unknown16_ >> ((x >> 4U) | ((y >> 4U) << 2U) | ((z >> 4U) << 4U))) & 1U) != 0) {
            edge_mask = 15U;
          }
        } else if (chunk->occupied[brick] == 0 && chunk->known[brick] == kBrickVoxels) {
          b.state = 1;
        } else {
          b.state = Block::kMixed;
          b.bits = &chunk->bits[static_cast<std::size_t>(brick) * 16U];
        }
      }
      for (unsigned a = 0; a < 3; ++a) {
        b.lo[a] = key[a] & ~edge_mask;
        b.hi[a] = key[a] | edge_mask;
      }
      return b;
    }

   private:
    const Chunk* chunkOf(const Key& key) {
      const std::uint64_t id = chunkId(key);
      if (id != last_id_) {
        last_id_ = id;
        if (directory_ != nullptr) {
          const Directory::Entry entry = directory_->find(key);
          last_ = entry.chunk;
          unknown16_ = entry.unknown16;
          unknown32_ = entry.unknown32;
        } else {
          last_ = space_->find(id);
        }
      }
      return last_;
    }

    const KnownSpace* space_;
    const Directory* directory_ = nullptr;
    std::uint64_t last_id_ = ~std::uint64_t{0};
    const Chunk* last_ = nullptr;
    std::uint64_t unknown16_ = 0;  // the last chunk's summary (Directory::Entry)
    std::uint8_t unknown32_ = 0;
  };

 private:
  template <class Visit>
  static void visitOccupied(std::uint64_t id, const Chunk& chunk, Visit&& visit) {
    const unsigned cx = static_cast<unsigned>(id >> 32U) << kChunkBits;
    const unsigned cy = static_cast<unsigned>((id >> 16U) & 0xFFFFU) << kChunkBits;
    const unsigned cz = static_cast<unsigned>(id & 0xFFFFU) << kChunkBits;
    for (unsigned brick = 0; brick < kBricks; ++brick) {
      if (chunk.occupied[brick] == 0) continue;
      const unsigned bx = cx | ((brick & 7U) << 3U);
      const unsigned by = cy | (((brick >> 3U) & 7U) << 3U);
      const unsigned bz = cz | ((brick >> 6U) << 3U);
      for (unsigned word = 0; word < 16; ++word) {
        // State 2 is the high bit of a 2-bit field alone: keep the fields whose pattern is 10.
        const std::uint64_t bits = chunk.bits[brick * 16U + word];
        std::uint64_t occupied = bits & ~(bits << 1U) & 0xAAAAAAAAAAAAAAAAULL;
        while (occupied != 0) {
          const unsigned voxel = word * 32U + static_cast<unsigned>(__builtin_ctzll(occupied)) / 2U;
          occupied &= occupied - 1U;
          visit(Key(static_cast<octomap::key_type>(bx | (voxel & 7U)), static_cast<octomap::key_type>(by | ((voxel >> 3U) & 7U)),
                    static_cast<octomap::key_type>(bz | (voxel >> 6U))));
        }
      }
    }
  }

  static std::uint64_t chunkId(const Key& key) {
    return (static_cast<std::uint64_t>(key[0] >> kChunkBits) << 32U) |
           (static_cast<std::uint64_t>(key[1] >> kChunkBits) << 16U) | static_cast<std::uint64_t>(key[2] >> kChunkBits);
  }
  static unsigned brickOf(const Key& key) {
    constexpr unsigned mask = (1U << kChunkBits) - 1U;
    return (((key[0] & mask) >> 3U)) | (((key[1] & mask) >> 3U) << 3U) | (((key[2] & mask) >> 3U) << 6U);
  }
  // Bit position inside the chunk: bricks of 8³ voxels (128 bytes, two cache lines) one after the
  // other, so that a ray crossing a brick touches two lines instead of one per step in y or z.
  static std::size_t bitIndex(const Key& key) {
    const unsigned voxel = (key[0] & 7U) | ((key[1] & 7U) << 3U) | ((key[2] & 7U) << 6U);
    return 2U * ((brickOf(key) << 9U) | voxel);
  }
  static std::uint8_t read(const Chunk& chunk, const Key& key) {
    const unsigned brick = brickOf(key);
    if (chunk.known[brick] == 0) {
      return 0;
    }
    if (chunk.occupied[brick] == 0 && chunk.known[brick] == kBrickVoxels) {
      return 1;
    }
    const std::size_t bit = bitIndex(key);
    return static_cast<std::uint8_t>((chunk.bits[bit >> 6U] >> (bit & 63U)) & 3U);
  }
  // The chunk `id`, made when a known state is to be set in it; null when it does not exist and
  // `state` is unknown (the default needs no chunk).
  Chunk* chunkFor(std::uint64_t id, std::uint8_t state);
  static void setIn(Chunk* chunk, const Key& key, std::uint8_t state);
  const Chunk* find(std::uint64_t id) const {
    const auto it = chunks_.find(id);
    return it == chunks_.end() ? nullptr : it->second.get();
  }

  std::unordered_map<std::uint64_t, std::unique_ptr<Chunk>> chunks_;
};

}  // namespace fruitcover::map
