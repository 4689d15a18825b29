#include "fruitcover/experiment/plot.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"

#include <fmt/format.h>
#include <plplot/plstream.h>

#include <algorithm>
#include <string_view>
#include <type_traits>

#include <sys/statvfs.h>
#include <unistd.h>

namespace fruitcover::experiment {
namespace {

namespace fs = std::filesystem;

// PLplot treats '#' as the start of an escape sequence; labels are plain text.
std::string plainText(const std::string& text) {
  std::string out;
  for (const char c : text) {
    out += c;
    if (c == '#') out += '#';
  }
  return out;
}

// Colour-map-0 slots: 0 background, 1 axes and text, 2 grid, then per series a band and a line slot.
constexpr int kAxisColour = 1;
constexpr int kGridColour = 2;
int bandSlot(std::size_t i) { return 3 + 2 * static_cast<int>(i); }
int lineSlot(std::size_t i) { return 4 + 2 * static_cast<int>(i); }

// A legend's entries as PLplot takes them: plain-text labels, C strings into them and one text
// colour per entry, alive as long as this (not movable: the pointers point into it).
class LegendTexts {
 public:
  explicit LegendTexts(const std::vector<std::string>& labels) : colours_(labels.size(), kAxisColour) {
    for (const std::string& label : labels) labels_.push_back(plainText(label));
    for (const std::string& label : labels_) texts_.push_back(label.c_str());
  }
  LegendTexts(const LegendTexts&) = delete;
  LegendTexts& operator=(const LegendTexts&) = delete;
  const char* const* texts() const { return texts_.data(); }
  const PLINT* colours() const { return colours_.data(); }

 private:
  std::vector<std::string> labels_;
  std::vector<const char*> texts_;
  std::vector<PLINT> colours_;
};

void draw(const BandFigure& figure, const char* device, const fs::path& file) {
  plstream pls;
  pls.sdev(device);
  pls.sfnam(file.c_str());
  pls.scmap0n(static_cast<PLINT>(4 + 2 * figure.series.size()));
  pls.scolbg(255, 255, 255);
  pls.scol0(kAxisColour, 0, 0, 0);
  pls.scol0(kGridColour, 210, 210, 210);
  for (std::size_t i = 0; i < figure.series.size(); ++i) {
    const auto& c = figure.series[i].rgb;
    pls.scol0a(bandSlot(i), c[0], c[1], c[2], 0.22);
    pls.scol0a(lineSlot(i), c[0], c[1], c[2], 1.0);
  }
  pls.spage(0, 0, 900, 600, 0, 0);
  pls.init();
  pls.col0(kAxisColour);
  pls.schr(0.0, 1.0);
  pls.env(figure.x_min, figure.x_max, figure.y_min, figure.y_max, 0, 0);
  pls.col0(kGridColour);
  pls.width(0.5);
  pls.box("g", 0.0, 0, "g", 0.0, 0);  // a light grid behind the data
  pls.col0(kAxisColour);
  pls.lab(plainText(figure.x_label).c_str(), plainText(figure.y_label).c_str(), plainText(figure.title).c_str());
  for (std::size_t i = 0; i < figure.series.size(); ++i) {
    const BandSeries& s = figure.series[i];
    if (s.x.empty()) continue;
    std::vector<PLFLT> px(s.x.begin(), s.x.end());
    std::vector<PLFLT> py(s.lower.begin(), s.lower.end());
    for (std::size_t k = s.x.size(); k-- > 0;) {
      px.push_back(s.x[k]);
      py.push_back(s.upper[k]);
    }
    pls.col0(bandSlot(i));
    pls.fill(static_cast<PLINT>(px.size()), px.data(), py.data());
  }
  for (std::size_t i = 0; i < figure.series.size(); ++i) {
    const BandSeries& s = figure.series[i];
    if (s.x.empty()) continue;
    std::vector<PLFLT> x(s.x.begin(), s.x.end());
    std::vector<PLFLT> y(s.mean.begin(), s.mean.end());
    pls.col0(lineSlot(i));
    pls.width(2.5);
    pls.line(static_cast<PLINT>(x.size()), x.data(), y.data());
  }
  // Legend in the lower right, where coverage curves (rising) leave room.
  const auto n = static_cast<PLINT>(figure.series.size());
  std::vector<PLINT> opts(figure.series.size(), PL_LEGEND_LINE);
  std::vector<PLINT> line_colours;
  std::vector<PLINT> line_styles(figure.series.size(), 1);
  std::vector<PLFLT> line_widths(figure.series.size(), 2.5);
  std::vector<std::string> labels;
  for (std::size_t i = 0; i < figure.series.size(); ++i) {
    line_colours.push_back(lineSlot(i));
    labels.push_back(figure.series[i].label);
  }
  const LegendTexts texts(labels);
  PLFLT width = 0.0;
  PLFLT height = 0.0;
  pls.width(1.0);
  pls.col0(kAxisColour);
  pls.legend(&width, &height, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX, PL_POSITION_RIGHT | PL_POSITION_BOTTOM |
             PL_POSITION_INSIDE, 0.02, 0.03, 0.08, 0, kAxisColour, 1, n, 1, n, opts.data(), 1.0, 0.9, 1.8, 0.0,
             texts.colours(), texts.texts(), nullptr, nullptr, nullptr, nullptr, line_colours.data(),
             line_styles.data(), line_widths.data(), nullptr, nullptr, nullptr, nullptr);
}

void drawBars(const StackedBars& bars, const char* device, const fs::path& file) {
  plstream pls;
  pls.sdev(device);
  pls.sfnam(file.c_str());
  pls.scmap0n(static_cast<PLINT>(3 + bars.parts.size()));
  pls.scolbg(255, 255, 255);
  pls.scol0(kAxisColour, 0, 0, 0);
  pls.scol0(kGridColour, 210, 210, 210);
  // Past Tol's 12 colours: greys and a brown, so that no two parts share a colour.
  static const std::array<std::array<int, 3>, 4> more{{{90, 90, 90}, {150, 150, 150}, {140, 90, 40}, {20, 20, 20}}};
  for (std::size_t i = 0; i < bars.parts.size(); ++i) {
    const auto c = i < 12 ? seriesColour(i) : more[(i - 12) % more.size()];
    pls.scol0(static_cast<PLINT>(3 + i), c[0], c[1], c[2]);
  }
  const auto rows = static_cast<PLINT>(bars.rows.size());
  pls.spage(0, 0, 900, 260 + 40 * rows, 0, 0);
  pls.init();
  double x_max = 0.0;
  for (const auto& row : bars.values) {
    double sum = 0.0;
    for (const double v : row) sum += v;
    x_max = std::max(x_max, sum);
  }
  pls.adv(0);
  pls.vpor(0.28, 0.72, 0.12, 0.88);  // room for the bar labels on the left, the legend on the right
  pls.wind(0.0, x_max > 0 ? 1.05 * x_max : 1.0, 0.0, static_cast<PLFLT>(rows));
  pls.col0(kGridColour);
  pls.box("g", 0.0, 0, "", 0.0, 0);
  pls.col0(kAxisColour);
  pls.box("bcnt", 0.0, 0, "bc", 0.0, 0);
  pls.lab(plainText(bars.x_label).c_str(), "", plainText(bars.title).c_str());
  for (PLINT r = 0; r < rows; ++r) {
    const PLFLT y0 = rows - r - 0.8;
    const PLFLT y1 = rows - r - 0.2;
    PLFLT x = 0.0;
    for (std::size_t p = 0; p < bars.parts.size() && p < bars.values[static_cast<std::size_t>(r)].size(); ++p) {
      const PLFLT w = bars.values[static_cast<std::size_t>(r)][p];
      if (!(w > 0)) continue;
      PLFLT xs[4] = {x, x + w, x + w, x};
      PLFLT ys[4] = {y0, y0, y1, y1};
      pls.col0(static_cast<PLINT>(3 + p));
      pls.fill(4, xs, ys);
      x += w;
    }
    pls.col0(kAxisColour);
    pls.mtex("lv", 0.8, (rows - r - 0.5) / static_cast<PLFLT>(rows), 1.0, plainText(bars.rows[static_cast<std::size_t>(r)]).c_str());
  }
  const auto n = static_cast<PLINT>(bars.parts.size());
  std::vector<PLINT> opts(bars.parts.size(), PL_LEGEND_COLOR_BOX);
  std::vector<PLINT> box_colours;
  std::vector<PLINT> box_patterns(bars.parts.size(), 0);
  std::vector<PLFLT> box_scales(bars.parts.size(), 0.8);
  std::vector<PLFLT> box_widths(bars.parts.size(), 1.0);
  for (std::size_t i = 0; i < bars.parts.size(); ++i) box_colours.push_back(static_cast<PLINT>(3 + i));
  const LegendTexts texts(bars.parts);
  PLFLT width = 0.0;
  PLFLT height = 0.0;
  pls.legend(&width, &height, PL_LEGEND_BACKGROUND, PL_POSITION_RIGHT | PL_POSITION_OUTSIDE, 0.02, 0.0, 0.05, 0,
             kAxisColour, 1, n, 1, n, opts.data(), 1.0, 0.8, 1.6, 0.0, texts.colours(), texts.texts(),
             box_colours.data(), box_patterns.data(), box_scales.data(), box_widths.data(), nullptr, nullptr, nullptr,
             nullptr, nullptr, nullptr, nullptr);
}

// Whether a figure PLplot wrote ends as its format ends: Cairo's PNG and SVG writers ignore a
// full disk, so a cut file would otherwise pass (PNG: the IEND chunk; SVG: the closing tag).
bool figureComplete(const fs::path& file, const char* device) {
  const std::string bytes = readFile(file);
  if (std::string_view(device) == "pngcairo") {
    static constexpr std::string_view kIend("\0\0\0\0IEND\xAE\x42\x60\x82", 12);
    return bytes.ends_with(kIend);
  }
  const std::size_t end = bytes.find_last_not_of(" \t\r\n");
  return end != std::string::npos && std::string_view(bytes).substr(0, end + 1).ends_with("</svg>");
}

// PLplot writes the file itself: draw into a temporary name beside the target, then rename.
template <class Figure>
void drawAtomically(const Figure& figure, const char* device, const fs::path& path) {
  std::error_code ec;
  // PLplot ends the process when it cannot open its file: find out first, with the real cause.
  requireWritableFile(path);
  const fs::path temp = path.parent_path() / fmt::format(".{}.tmp-{}", path.filename().string(), ::getpid());
  if constexpr (std::is_same_v<Figure, StackedBars>) {
    drawBars(figure, device, temp);
  } else {
    draw(figure, device, temp);
  }
  if (!fs::is_regular_file(temp, ec) || fs::file_size(temp, ec) == 0 || !figureComplete(temp, device)) {
    fs::remove(temp, ec);
    struct statvfs disk {};
    if (::statvfs(path.parent_path().c_str(), &disk) == 0 &&
        static_cast<unsigned long long>(disk.f_bavail) * disk.f_frsize < (1ULL << 20)) {
      throw InputError(fmt::format("{}: cannot write: no space left on the device", path.string()));
    }
    throw InputError(fmt::format("{}: PLplot's {} driver wrote nothing or a cut file (is plplot-driver-cairo "
                                 "installed? is the disk full?)",
                                 path.string(), device));
  }
  fs::rename(temp, path, ec);
  if (ec) {
    fs::remove(temp, ec);
    throw InputError(fmt::format("{}: cannot write: {}", path.string(), ec.message()));
  }
}

}  // namespace

std::array<int, 3> seriesColour(std::size_t i) {
  // Tol's bright scheme, then his muted one's darker colours for studies with many variants.
  static const std::array<std::array<int, 3>, 12> colours{{{68, 119, 170}, {238, 102, 119}, {34, 136, 51}, {204, 187, 68},
                                                          {102, 204, 238}, {170, 51, 119}, {187, 187, 187}, {51, 34, 136},
                                                          {17, 119, 51}, {153, 153, 51}, {136, 34, 85}, {68, 170, 153}}};
  return colours[i % colours.size()];
}

void writeBandFigure(const BandFigure& figure, const fs::path& png, const fs::path& svg) {
  drawAtomically(figure, "pngcairo", png);
  drawAtomically(figure, "svgcairo", svg);
}

void writeStackedBars(const StackedBars& bars, const fs::path& png, const fs::path& svg) {
  drawAtomically(bars, "pngcairo", png);
  drawAtomically(bars, "svgcairo", svg);
}

}  // namespace fruitcover::experiment
