#include "fruitcover/statistics/statistics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace fruitcover::eval {
namespace {

TEST(Summary, MeanAndSampleStandardDeviation) {
  const Summary s = summarize({2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0});
  EXPECT_EQ(s.n, 8u);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(32.0 / 7.0));  // Σ(v − 5)² = 32, n − 1 = 7
  EXPECT_EQ(summarize({}).n, 0u);
  EXPECT_DOUBLE_EQ(summarize({3.0}).std, 0.0);
}

TEST(Resample, HoldsTheLastLoggedValueUntilTheNextMotion) {
  const Curve curve{{0.0, 2.5, 2.5, 7.0}, {1.0, 2.0, 3.0, 4.0}};
  const std::vector<double> grid = uniformGrid(8.0, 1.0);
  ASSERT_EQ(grid.size(), 9u);
  const std::vector<double> values = resampleStep(curve, grid);
  // t = 0,1,2 → 1; two rows at 2.5: the later one counts from t = 3; 7 s → 4.
  EXPECT_EQ(values, (std::vector<double>{1, 1, 1, 3, 3, 3, 3, 4, 4}));
}

TEST(Resample, GridIncludesItsEnd) {
  EXPECT_EQ(uniformGrid(120.0, 1.0).size(), 121u);
  EXPECT_DOUBLE_EQ(uniformGrid(120.0, 1.0).back(), 120.0);
  EXPECT_TRUE(uniformGrid(1.0, 0.0).empty());
}

// P(U ≥ u) by enumerating every way of drawing x's ranks from the pooled ranks 1..n+m: an
// independent check of the recursion for samples without ties.
double bruteForceGreater(std::size_t n, std::size_t m, double u) {
  std::vector<bool> is_x(n + m, false);
  std::fill(is_x.begin(), is_x.begin() + static_cast<std::ptrdiff_t>(n), true);
  std::sort(is_x.begin(), is_x.end());
  double hits = 0.0;
  double all = 0.0;
  do {
    double rank_sum = 0.0;
    for (std::size_t i = 0; i < is_x.size(); ++i) {
      if (is_x[i]) rank_sum += static_cast<double>(i + 1);
    }
    const double this_u = rank_sum - static_cast<double>(n * (n + 1)) / 2.0;
    all += 1.0;
    hits += this_u >= u - 1e-9 ? 1.0 : 0.0;
  } while (std::next_permutation(is_x.begin(), is_x.end()));
  return hits / all;
}

TEST(MannWhitney, ExactMatchesEnumerationWithoutTies) {
  const std::vector<double> x{3.1, 4.2, 5.5, 6.0, 2.2, 8.1};
  const std::vector<double> y{1.0, 2.5, 3.3, 4.0};
  const MannWhitneyResult r = mannWhitneyGreater(x, y);
  EXPECT_TRUE(r.exact);
  EXPECT_DOUBLE_EQ(r.u, 19.0);
  EXPECT_NEAR(r.p_value, bruteForceGreater(6, 4, 19.0), 1e-12);
  EXPECT_NEAR(r.p_value, 0.08571428571428572, 1e-12);  // scipy 1.10 mannwhitneyu(method="exact")
}

TEST(MannWhitney, CompletelySeparatedSamples) {
  const std::vector<double> low{1, 2, 3, 4, 5};
  const std::vector<double> high{6, 7, 8, 9, 10};
  EXPECT_NEAR(mannWhitneyGreater(high, low).p_value, 1.0 / 252.0, 1e-12);  // one arrangement of C(10, 5)
  EXPECT_NEAR(mannWhitneyGreater(low, high).p_value, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(mannWhitneyGreater(low, high).u, 0.0);
}

TEST(MannWhitney, TiesUseTheCorrectedNormalApproximation) {
  // Detected-ROI counts, as in Table I: many ties.
  const std::vector<double> x{14, 13, 14, 12, 13, 14, 13, 14};
  const std::vector<double> y{12, 13, 12, 13, 14, 12, 11, 12, 13};
  const MannWhitneyResult r = mannWhitneyGreater(x, y);
  EXPECT_FALSE(r.exact);
  EXPECT_DOUBLE_EQ(r.u, 56.5);
  EXPECT_NEAR(r.p_value, 0.02171516768924036, 1e-12);  // scipy 1.10, method="asymptotic"
  EXPECT_NEAR(mannWhitneyGreater({0.5, 0.6, 0.7}, {0.5, 0.5, 0.9}).p_value, 0.5, 1e-12);
}

TEST(MannWhitney, DegenerateSamples) {
  EXPECT_DOUBLE_EQ(mannWhitneyGreater({1, 1, 1}, {1, 1}).p_value, 1.0);
  EXPECT_DOUBLE_EQ(mannWhitneyGreater({}, {1, 2}).p_value, 1.0);
}

}  // namespace
}  // namespace fruitcover::eval
