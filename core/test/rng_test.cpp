#include "fruitcover/core/rng.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace fruitcover {
namespace {

TEST(Rng, SameSeedSameSequence) {
  Rng a(42);
  Rng b(42);
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(a.nextU64(), b.nextU64());
  }
  Rng c(43);
  EXPECT_NE(Rng(42).nextU64(), c.nextU64());
}

TEST(Rng, ForkDependsOnlyOnSeedAndStream) {
  Rng a(7);
  const Rng fork_before = a.fork(3);
  for (int i = 0; i < 10; ++i) {
    a.nextU64();
  }
  Rng f1 = fork_before;
  Rng f2 = a.fork(3);
  EXPECT_EQ(f1.nextU64(), f2.nextU64());
  EXPECT_NE(a.fork(3).nextU64(), a.fork(4).nextU64());
}

TEST(Rng, UniformMomentsAndRange) {
  Rng rng(1);
  double sum = 0.0;
  double sum_sq = 0.0;
  constexpr int kN = 200000;
  for (int i = 0; i < kN; ++i) {
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum_sq += u * u;
  }
  // Mean 1/2, variance 1/12; 5 standard errors of slack.
  EXPECT_NEAR(sum / kN, 0.5, 5.0 * std::sqrt(1.0 / 12.0 / kN));
  EXPECT_NEAR(sum_sq / kN - 0.25, 1.0 / 12.0, 0.002);
}

TEST(Rng, NormalMoments) {
  Rng rng(2);
  double sum = 0.0;
  double sum_sq = 0.0;
  constexpr int kN = 200000;
  for (int i = 0; i < kN; ++i) {
    const double x = rng.normal();
    sum += x;
    sum_sq += x * x;
  }
  EXPECT_NEAR(sum / kN, 0.0, 5.0 / std::sqrt(kN));
  EXPECT_NEAR(sum_sq / kN, 1.0, 0.02);
}

TEST(Rng, UniformIndexCoversRange) {
  Rng rng(3);
  std::vector<int> counts(7, 0);
  for (int i = 0; i < 7000; ++i) {
    const auto k = rng.uniformIndex(7);
    ASSERT_LT(k, 7U);
    ++counts[k];
  }
  for (int c : counts) {
    EXPECT_GT(c, 850);  // expected 1000; binomial sd ≈ 29
  }
}

}  // namespace
}  // namespace fruitcover
