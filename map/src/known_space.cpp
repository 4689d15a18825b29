#include "fruitcover/map/known_space.hpp"

namespace fruitcover::map {

std::uint8_t KnownSpace::get(const Key& key) const {
  const Chunk* chunk = find(chunkId(key));
  return chunk == nullptr ? 0 : readBits(*chunk, key);
}

void KnownSpace::set(const Key& key, std::uint8_t state) {
  const std::uint64_t id = chunkId(key);
  auto it = chunks_.find(id);
  if (it == chunks_.end()) {
    if (state == 0) {
      return;  // unknown is the default
    }
    it = chunks_.emplace(id, std::make_unique<Chunk>()).first;
    it->second->fill(0);
  }
  const std::size_t bit = bitIndex(key);
  std::uint64_t& word = (*it->second)[bit >> 6U];
  word = (word & ~(std::uint64_t{3} << (bit & 63U))) | (static_cast<std::uint64_t>(state & 3U) << (bit & 63U));
}

}  // namespace fruitcover::map
