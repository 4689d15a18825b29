#pragma once
/// @file
/// Statistics for reports over trials (REFERENCE §7): mean and standard deviation, per-trial curves
/// resampled onto a common plan-duration grid, and the one-sided Mann–Whitney U test.

#include <cstddef>
#include <vector>

namespace fruitcover::eval {

/// Mean, sample standard deviation (n − 1; 0 for n < 2) and count of a set of values.
struct Summary {
  double mean = 0.0;
  double std = 0.0;
  std::size_t n = 0;
};

/// Summarises `values` (all of them; an empty set gives n = 0, mean 0).
Summary summarize(const std::vector<double>& values);

/// A logged curve: strictly the values after each executed motion, at non-decreasing times.
struct Curve {
  std::vector<double> times;   ///< plan duration of each row (s), non-decreasing, first row at 0
  std::vector<double> values;  ///< the metric after that row
};

/// The curve's value at each of `grid` times: the value of the last row logged at or before the time
/// (a metric holds until the next motion changes it). Times before the first row take the first
/// row's value.
std::vector<double> resampleStep(const Curve& curve, const std::vector<double>& grid);

/// The grid 0, step, 2·step, ... up to and including `end` (within 1e-9).
std::vector<double> uniformGrid(double end, double step);

/// Result of a one-sided Mann–Whitney U test of "x tends to be greater than y".
struct MannWhitneyResult {
  double u = 0.0;          ///< U of x: pairs (x_i, y_j) with x_i > y_j, ties counting one half
  double p_value = 1.0;    ///< P(U ≥ u) under the null hypothesis of identical distributions
  bool exact = false;      ///< exact distribution (no ties, n, m ≤ 50) or normal approximation
};

/// One-sided Mann–Whitney U test, alternative "x is stochastically greater than y". Without ties
/// and for samples up to 50 the p-value is exact (the U distribution by recursion); otherwise it is
/// the normal approximation with the tie correction of the variance and a continuity correction
/// of 0.5 (what scipy.stats.mannwhitneyu does with method="asymptotic"). Empty samples give p = 1.
MannWhitneyResult mannWhitneyGreater(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace fruitcover::eval
