#include "fruitcover/map/known_space.hpp"

namespace fruitcover::map {

std::uint8_t KnownSpace::get(const Key& key) const {
  const Chunk* chunk = find(chunkId(key));
  return chunk == nullptr ? 0 : read(*chunk, key);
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
