#pragma once
/// @file
/// The one source of randomness in fruitcover.

#include <cstdint>

namespace fruitcover {

/// Deterministic pseudo-random generator (xoshiro256** seeded by SplitMix64).
///
/// Hand-written rather than std::mt19937 + std::*_distribution because the standard leaves the
/// distributions implementation-defined: the same seed must give the same plants, samples and
/// trials with every standard library. Every random choice in fruitcover flows from one user seed
/// through `Rng` and `fork`, so results do not depend on thread scheduling.
class Rng {
 public:
  explicit Rng(std::uint64_t seed);

  /// A statistically independent generator for sub-task `stream` (e.g. plant i, trial k):
  /// depends only on this generator's seed and `stream`, not on how much this one was used.
  Rng fork(std::uint64_t stream) const;

  std::uint64_t nextU64();
  /// Uniform in [0, 1) with 53 random bits.
  double uniform();
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n); n > 0. Unbiased (rejection sampling).
  std::uint64_t uniformIndex(std::uint64_t n);
  /// Standard normal by the Box–Muller transform.
  double normal();
  /// Normal with the given mean and standard deviation.
  double normal(double mean, double stddev) { return mean + stddev * normal(); }
  /// True with probability p.
  bool bernoulli(double p) { return uniform() < p; }

  std::uint64_t seed() const { return seed_; }

 private:
  std::uint64_t seed_;
  std::uint64_t state_[4];
};

}  // namespace fruitcover
