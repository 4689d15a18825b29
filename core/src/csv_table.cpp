#include "fruitcover/core/csv_table.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/core/text.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <set>

namespace fruitcover {
namespace {

std::vector<std::string> splitCells(std::string_view line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    cells.emplace_back(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) return cells;
    start = comma + 1;
  }
}

}  // namespace

CsvTable CsvTable::parse(std::string_view text, std::string source) {
  CsvTable table;
  table.source_ = std::move(source);
  if (!isValidUtf8(text)) throw InputError(fmt::format("{}: not UTF-8 text", table.source_));
  std::size_t line_number = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty()) continue;
    std::vector<std::string> cells = splitCells(line);
    if (table.header_.empty()) {
      std::set<std::string> seen;
      for (const std::string& name : cells) {
        if (name.empty()) throw InputError(fmt::format("{}: line {}: an empty column name", table.source_, line_number));
        if (!seen.insert(name).second) {
          throw InputError(fmt::format("{}: line {}: column '{}' appears twice", table.source_, line_number, name));
        }
      }
      table.header_ = std::move(cells);
      continue;
    }
    if (cells.size() != table.header_.size()) {
      throw InputError(fmt::format("{}: line {}: {} cells, the header has {} (a cut or malformed row)", table.source_,
                                   line_number, cells.size(), table.header_.size()));
    }
    table.rows_.push_back(std::move(cells));
    table.lines_.push_back(line_number);
  }
  if (table.header_.empty()) throw InputError(fmt::format("{}: no header line (an empty file?)", table.source_));
  return table;
}

CsvTable CsvTable::read(const std::filesystem::path& path) { return parse(readFile(path), path.string()); }

std::optional<std::size_t> CsvTable::column(std::string_view name) const {
  const auto it = std::find(header_.begin(), header_.end(), name);
  if (it == header_.end()) return std::nullopt;
  return static_cast<std::size_t>(it - header_.begin());
}

std::size_t CsvTable::requireColumn(std::string_view name) const {
  const std::optional<std::size_t> c = column(name);
  if (!c) throw InputError(fmt::format("{}: no column '{}'", source_, name));
  return *c;
}

double CsvTable::number(std::size_t row, std::size_t column) const {
  const std::string& text = cell(row, column);
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);  // out of range gives ±inf, refused below
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(value)) {
    fail(row, column, fmt::format("expected a finite number, got '{}'", text));
  }
  return value;
}

long long CsvTable::integer(std::size_t row, std::size_t column, long long lo, long long hi) const {
  const std::string& text = cell(row, column);
  char* end = nullptr;
  errno = 0;
  const long long value = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || value < lo || value > hi) {
    fail(row, column, fmt::format("expected a whole number in [{}, {}], got '{}'", lo, hi, text));
  }
  return value;
}

void CsvTable::fail(std::size_t row, std::size_t column, std::string_view message) const {
  throw InputError(fmt::format("{}: line {}: column '{}': {}", source_, lines_[row], header_[column], message));
}

}  // namespace fruitcover
