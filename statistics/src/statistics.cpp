#include "fruitcover/statistics/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

// Hand-written: neither Eigen, Boost nor GSL (the Debian libraries we could use) carries a
// Mann–Whitney test, and the test is a few lines once the ranks are known.

namespace fruitcover::eval {

Summary summarize(const std::vector<double>& values) {
  Summary s;
  s.n = values.size();
  if (s.n == 0) {
    return s;
  }
  s.mean = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(s.n);
  if (s.n > 1) {
    double squares = 0.0;
    for (const double v : values) {
      squares += (v - s.mean) * (v - s.mean);
    }
    s.std = std::sqrt(squares / static_cast<double>(s.n - 1));
  }
  return s;
}

std::vector<double> resampleStep(const Curve& curve, const std::vector<double>& grid) {
  std::vector<double> out;
  out.reserve(grid.size());
  if (curve.values.empty()) {
    out.assign(grid.size(), 0.0);
    return out;
  }
  std::size_t row = 0;
  for (const double t : grid) {
    while (row + 1 < curve.times.size() && curve.times[row + 1] <= t) {
      ++row;
    }
    out.push_back(curve.values[row]);
  }
  return out;
}

std::vector<double> uniformGrid(double end, double step) {
  std::vector<double> grid;
  if (!(step > 0.0) || !(end >= 0.0)) {
    return grid;
  }
  for (std::size_t i = 0;; ++i) {
    const double t = static_cast<double>(i) * step;
    if (t > end + 1e-9) {
      break;
    }
    grid.push_back(t);
  }
  return grid;
}

namespace {

// Number of arrangements of n x's and m y's (no ties) for each value of U, U = 0..n·m, by the
// recursion f(u; n, m) = f(u − m; n − 1, m) + f(u; n, m − 1) (the largest value is an x, adding m
// to U, or a y). Doubles hold the counts exactly far beyond C(100, 50)'s magnitude needs here.
std::vector<double> exactUCounts(std::size_t n, std::size_t m) {
  // table[j][u] = f(u; i, j) for the current i.
  std::vector<std::vector<double>> table(m + 1, std::vector<double>(1, 1.0));  // i = 0: only U = 0
  for (std::size_t i = 1; i <= n; ++i) {
    std::vector<std::vector<double>> next(m + 1);
    next[0] = std::vector<double>(1, 1.0);  // j = 0: only U = 0
    for (std::size_t j = 1; j <= m; ++j) {
      next[j].assign(i * j + 1, 0.0);
      for (std::size_t u = 0; u < table[j].size(); ++u) {
        next[j][u + j] += table[j][u];  // largest is an x: beats all j y's
      }
      for (std::size_t u = 0; u < next[j - 1].size(); ++u) {
        next[j][u] += next[j - 1][u];  // largest is a y
      }
    }
    table = std::move(next);
  }
  return table[m];
}

}  // namespace

MannWhitneyResult mannWhitneyGreater(const std::vector<double>& x, const std::vector<double>& y) {
  MannWhitneyResult result;
  const std::size_t n = x.size();
  const std::size_t m = y.size();
  if (n == 0 || m == 0) {
    return result;
  }
  // Mid-ranks of the pooled sample.
  std::vector<std::pair<double, bool>> pooled;  // value, is x
  pooled.reserve(n + m);
  for (const double v : x) pooled.emplace_back(v, true);
  for (const double v : y) pooled.emplace_back(v, false);
  std::sort(pooled.begin(), pooled.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  const double total = static_cast<double>(n + m);
  double rank_sum_x = 0.0;
  double tie_term = 0.0;  // Σ (t³ − t) over tie groups
  for (std::size_t i = 0; i < pooled.size();) {
    std::size_t j = i;
    while (j < pooled.size() && pooled[j].first == pooled[i].first) {
      ++j;
    }
    const double mid_rank = (static_cast<double>(i + 1) + static_cast<double>(j)) / 2.0;
    for (std::size_t k = i; k < j; ++k) {
      if (pooled[k].second) rank_sum_x += mid_rank;
    }
    const double t = static_cast<double>(j - i);
    tie_term += t * t * t - t;
    i = j;
  }
  const double nd = static_cast<double>(n);
  const double md = static_cast<double>(m);
  result.u = rank_sum_x - nd * (nd + 1.0) / 2.0;
  if (tie_term == 0.0 && n <= 50 && m <= 50) {
    const std::vector<double> counts = exactUCounts(n, m);
    const double all = std::accumulate(counts.begin(), counts.end(), 0.0);
    const auto first = static_cast<std::size_t>(std::llround(result.u));  // U is an integer without ties
    const double tail = std::accumulate(counts.begin() + static_cast<std::ptrdiff_t>(first), counts.end(), 0.0);
    result.p_value = tail / all;
    result.exact = true;
    return result;
  }
  const double mean = nd * md / 2.0;
  const double variance = nd * md / 12.0 * ((total + 1.0) - tie_term / (total * (total - 1.0)));
  if (variance <= 0.0) {
    result.p_value = 1.0;  // every value equal: no evidence either way
    return result;
  }
  const double z = (result.u - mean - 0.5) / std::sqrt(variance);
  result.p_value = 0.5 * std::erfc(z / std::sqrt(2.0));
  return result;
}

}  // namespace fruitcover::eval
