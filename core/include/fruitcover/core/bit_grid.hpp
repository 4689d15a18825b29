#pragma once
/// @file
/// A dense 3-D grid of bits: the storage of the robot's workspace and obstacle grids.

#include <Eigen/Core>

#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

namespace fruitcover {

/// floor(v) per axis as an int, saturated to ±2^30 (NaN to −2^30): a cell index far outside any
/// grid instead of the undefined behaviour of casting ±∞ or NaN to int (a point of an empty region
/// or a stray coordinate). Grids test such indices as outside.
inline Eigen::Vector3i floorToCell(const Eigen::Vector3d& v) {
  constexpr double kLimit = 1073741824.0;  // 2^30
  Eigen::Vector3i cell;
  for (int i = 0; i < 3; ++i) {
    const double f = std::floor(v[i]);
    cell[i] = f >= kLimit ? static_cast<int>(kLimit) : f > -kLimit ? static_cast<int>(f) : -static_cast<int>(kLimit);
  }
  return cell;
}

/// Cells (x, y, z) in [0, dims) stored one bit each, x fastest. Out-of-range cells read as unset
/// and are ignored when set, so callers can test neighbourhoods near the border without checks.
class BitGrid3 {
 public:
  BitGrid3() = default;
  explicit BitGrid3(const Eigen::Vector3i& dims) : dims_(dims), words_((static_cast<std::size_t>(dims.prod()) + 63) / 64, 0) {}

  const Eigen::Vector3i& dims() const { return dims_; }
  bool inside(int x, int y, int z) const {
    return x >= 0 && y >= 0 && z >= 0 && x < dims_.x() && y < dims_.y() && z < dims_.z();
  }
  bool test(int x, int y, int z) const {
    if (!inside(x, y, z)) {
      return false;
    }
    const std::size_t i = index(x, y, z);
    return ((words_[i >> 6U] >> (i & 63U)) & 1U) != 0;
  }
  void set(int x, int y, int z) {
    if (inside(x, y, z)) {
      const std::size_t i = index(x, y, z);
      words_[i >> 6U] |= std::uint64_t{1} << (i & 63U);
    }
  }
  void reset(int x, int y, int z) {
    if (inside(x, y, z)) {
      const std::size_t i = index(x, y, z);
      words_[i >> 6U] &= ~(std::uint64_t{1} << (i & 63U));
    }
  }
  /// `set` that several threads may call at once.
  void setAtomic(int x, int y, int z) {
    if (inside(x, y, z)) {
      const std::size_t i = index(x, y, z);
      std::atomic_ref<std::uint64_t>(words_[i >> 6U]).fetch_or(std::uint64_t{1} << (i & 63U), std::memory_order_relaxed);
    }
  }
  void clear() { std::fill(words_.begin(), words_.end(), 0); }
  std::size_t count() const {
    std::size_t n = 0;
    for (const std::uint64_t w : words_) {
      n += static_cast<std::size_t>(std::popcount(w));
    }
    return n;
  }
  /// Raw words, for files.
  std::vector<std::uint64_t>& words() { return words_; }
  const std::vector<std::uint64_t>& words() const { return words_; }

 private:
  std::size_t index(int x, int y, int z) const {
    return static_cast<std::size_t>(x) +
           static_cast<std::size_t>(dims_.x()) * (static_cast<std::size_t>(y) + static_cast<std::size_t>(dims_.y()) * static_cast<std::size_t>(z));
  }

  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<std::uint64_t> words_;
};

}  // namespace fruitcover
