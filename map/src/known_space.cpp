#include "fruitcover/map/known_space.hpp"

#include <algorithm>

namespace fruitcover::map {

std::uint8_t KnownSpace::get(const Key& key) const {
  const Chunk* chunk = find(chunkId(key));
  return chunk == nullptr ? 0 : read(*chunk, key);
}

KnownSpace::Directory::Directory(const KnownSpace& space) : space_(&space) {
  if (space.chunks_.empty()) {
    return;  // every lookup misses: an empty table with zero dims
  }
  unsigned hi[3] = {0, 0, 0};
  std::fill(std::begin(lo_), std::end(lo_), ~0U);
  for (const auto& [id, chunk] : space.chunks_) {
    const unsigned c[3] = {static_cast<unsigned>(id >> 32U), static_cast<unsigned>((id >> 16U) & 0xFFFFU),
                           static_cast<unsigned>(id & 0xFFFFU)};
    for (unsigned a = 0; a < 3; ++a) {
      lo_[a] = std::min(lo_[a], c[a]);
      hi[a] = std::max(hi[a], c[a]);
    }
  }
  std::size_t entries = 1;
  for (unsigned a = 0; a < 3; ++a) {
    dims_[a] = hi[a] - lo_[a] + 1U;
    entries *= dims_[a];
  }
  if (entries > kMaxEntries) {
    return;  // find() falls back to the hash
  }
  table_.assign(entries, Entry{});
  for (const auto& [id, chunk] : space.chunks_) {
    const unsigned x = static_cast<unsigned>(id >> 32U) - lo_[0];
    const unsigned y = static_cast<unsigned>((id >> 16U) & 0xFFFFU) - lo_[1];
    const unsigned z = static_cast<unsigned>(id & 0xFFFFU) - lo_[2];
    Entry& entry = table_[(static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x];
    entry.chunk = chunk.get();
    entry.unknown16 = ~std::uint64_t{0};
    entry.unknown32 = 0xFFU;
    for (unsigned brick = 0; brick < kBricks; ++brick) {
      if (chunk->known[brick] == 0) {
        continue;
      }
      const unsigned bx = brick & 7U;
      const unsigned by = (brick >> 3U) & 7U;
      const unsigned bz = brick >> 6U;
      entry.unknown16 &= ~(std::uint64_t{1} << ((bx >> 1U) | ((by >> 1U) << 2U) | ((bz >> 1U) << 4U)));
      entry.unknown32 = static_cast<std::uint8_t>(entry.unknown32 & ~(1U << ((bx >> 2U) | ((by >> 2U) << 1U) | ((bz >> 2U) << 2U))));
    }
  }
}

KnownSpace::Chunk* KnownSpace::chunkFor(std::uint64_t id, std::uint8_t state) {
  auto it = chunks_.find(id);
  if (it == chunks_.end()) {
    if (state == 0) {
      return nullptr;  // unknown is the default
    }
    it = chunks_.emplace(id, std::make_unique<Chunk>()).first;
  }
  return it->second.get();
}

void KnownSpace::setIn(Chunk* chunk_pointer, const Key& key, std::uint8_t state) {
  if (chunk_pointer == nullptr) {
    return;  // setting unknown where nothing is known
  }
  Chunk& chunk = *chunk_pointer;
  const std::size_t bit = bitIndex(key);
  std::uint64_t& word = chunk.bits[bit >> 6U];
  const auto old_state = static_cast<std::uint8_t>((word >> (bit & 63U)) & 3U);
  const auto new_state = static_cast<std::uint8_t>(state & 3U);
  if (old_state == new_state) {
    return;
  }
  word = (word & ~(std::uint64_t{3} << (bit & 63U))) | (static_cast<std::uint64_t>(new_state) << (bit & 63U));
  const unsigned brick = brickOf(key);
  chunk.known[brick] = static_cast<std::uint16_t>(chunk.known[brick] + (new_state != 0) - (old_state != 0));
  chunk.occupied[brick] = static_cast<std::uint16_t>(chunk.occupied[brick] + (new_state == 2) - (old_state == 2));
}

}  // namespace fruitcover::map
