#pragma once
/// @file
/// The one reader of fruitcover's CSV outputs (metrics.csv, timing.csv, trajectory.csv, fruits.csv):
/// a header of column names and rows of cells, checked as they are read, so that a cut row, a
/// stray "abc" or "nan" in a number column or bytes that are not UTF-8 are refused with the
/// file, line and column instead of slipping into a report or a page.
///
/// fruitcover writes plain CSV (no quoting: no field holds a comma), so the reader takes the same
/// dialect; no CSV library in Debian is worth a dependency for it.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace fruitcover {

/// A whole CSV file in memory. Every row has as many cells as the header; rows are numbered from
/// 0 (the file's line 2) and columns by their header position.
class CsvTable {
 public:
  /// Parses `text`; `source` names it in errors. Throws InputError "<source>: line N: ..." for a
  /// row whose cell count differs from the header's, bytes that are not UTF-8, an empty or
  /// duplicate column name, or no header at all. Blank lines are skipped.
  static CsvTable parse(std::string_view text, std::string source);
  /// Reads and parses a file (InputError naming it when it cannot be read).
  static CsvTable read(const std::filesystem::path& path);

  const std::string& source() const { return source_; }
  const std::vector<std::string>& header() const { return header_; }
  std::size_t rowCount() const { return rows_.size(); }

  /// The column called `name`, or nothing.
  std::optional<std::size_t> column(std::string_view name) const;
  /// The column called `name`; InputError "<source>: no column 'name'" when there is none.
  std::size_t requireColumn(std::string_view name) const;

  /// The cell's text.
  const std::string& cell(std::size_t row, std::size_t column) const { return rows_[row][column]; }
  /// The cell as a finite number (strtod syntax, the whole cell); InputError naming the file, the
  /// line and the column otherwise.
  double number(std::size_t row, std::size_t column) const;
  /// The cell as a whole number in [lo, hi]; InputError naming the file, line and column otherwise.
  long long integer(std::size_t row, std::size_t column, long long lo, long long hi) const;
  /// The file's line number of a row (for messages of the caller's own checks).
  std::size_t lineOf(std::size_t row) const { return lines_[row]; }
  /// Throws InputError "<source>: line L: column 'name': <message>".
  [[noreturn]] void fail(std::size_t row, std::size_t column, std::string_view message) const;

 private:
  std::string source_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<std::size_t> lines_;
};

}  // namespace fruitcover
