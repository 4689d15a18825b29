#pragma once
/// @file
/// Line figures of mean ± standard deviation against plan duration (the paper's Figs. 4–6),
/// drawn with PLplot's Cairo drivers as PNG and SVG.

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace fruitcover::experiment {

/// One planner's curve: its mean and the band around it.
struct BandSeries {
  std::string label;                 ///< legend text
  std::array<int, 3> rgb{0, 0, 0};
  std::vector<double> x;
  std::vector<double> mean;
  std::vector<double> lower;         ///< mean − std, same length as x
  std::vector<double> upper;         ///< mean + std
};

/// A figure: axes, labels and the series.
struct BandFigure {
  std::string title;
  std::string x_label;
  std::string y_label;
  double x_min = 0.0;
  double x_max = 1.0;
  double y_min = 0.0;
  double y_max = 1.0;
  std::vector<BandSeries> series;
};

/// Horizontal stacked bars: one bar per row label, one segment per part (e.g. the phases of a
/// trial's wall time), in the parts' colours with a legend.
struct StackedBars {
  std::string title;
  std::string x_label;
  std::vector<std::string> rows;                ///< bar labels, top to bottom
  std::vector<std::string> parts;               ///< segment names (legend)
  std::vector<std::vector<double>> values;      ///< [row][part], ≥ 0
};

/// Draws `bars` into `png` (900 px wide, taller with more rows) and `svg`; atomically.
void writeStackedBars(const StackedBars& bars, const std::filesystem::path& png, const std::filesystem::path& svg);

/// Distinct, colour-blind friendly colours (Tol's schemes) for series i; 12 before they repeat.
std::array<int, 3> seriesColour(std::size_t i);

/// Draws `figure` into `png` (900 × 600 px) and `svg`; each file is written atomically.
void writeBandFigure(const BandFigure& figure, const std::filesystem::path& png, const std::filesystem::path& svg);

}  // namespace fruitcover::experiment
