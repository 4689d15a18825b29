#pragma once
/// @file
/// Output tables declared once, as parameters are (config.hpp): a row type lists its columns in
/// one member template, in file order,
///
///     template <class Row, class Visitor>
///     static void visitColumns(Row& row, Visitor&& visit) {
///       visit(OutputColumn{"step", "", "motion number (0: the start view)"}, row.step);
///     }
///
/// and everything that writes or describes the table walks that list: the CSV header and rows
/// (CsvRowWriter), JSON objects, the documentation table (columnMarkdownTable) and the readers'
/// type checks (ColumnTypes). A column added to the list appears on every surface.

#include <fmt/format.h>

#include <cstddef>
#include <cstdint>
#include <iterator>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace fruitcover {

/// One column of an output table.
struct OutputColumn {
  std::string_view name;         ///< CSV column and JSON key; a unit, where there is one, is its suffix (…_m, …_s)
  std::string_view unit;         ///< "m", "s", "rad", "m³"; "" for counts, shares and text
  std::string_view description;  ///< one sentence for the documentation table
};

/// What a column holds, as readers check it.
enum class ColumnType { Integer, Number, Text };

/// "integer", "number" or "text": the type's name in the documentation and in Python.
std::string_view columnTypeName(ColumnType type);

/// The type of a column's member.
template <class T>
constexpr ColumnType columnTypeOf() {
  if constexpr (std::is_integral_v<T>) {
    return ColumnType::Integer;
  } else if constexpr (std::is_floating_point_v<T>) {
    return ColumnType::Number;
  } else {
    static_assert(std::is_convertible_v<T, std::string_view>, "output columns are numbers or text");
    return ColumnType::Text;
  }
}

/// A column's declaration with its type: what ColumnList collects.
struct DeclaredColumn {
  OutputColumn column;
  ColumnType type = ColumnType::Text;
};

/// Collects a row type's columns: `Row::visitColumns(Row{}, list)`.
struct ColumnList {
  std::vector<DeclaredColumn> columns;

  template <class T>
  void operator()(const OutputColumn& column, const T& /*value*/) {
    columns.push_back({column, columnTypeOf<std::remove_cvref_t<T>>()});
  }
  /// The columns' names joined by commas: the CSV header line (without its newline).
  std::string csvHeader() const;
};

/// Appends one row's cells to `out` as CSV: whole numbers as they are, real numbers with six
/// decimals (metrics.csv's fixed format: the same run gives the same bytes), text as it is.
class CsvRowWriter {
 public:
  explicit CsvRowWriter(std::string& out) : out_(out) {}

  template <class T>
  void operator()(const OutputColumn& /*column*/, const T& value) {
    if (!first_) out_ += ',';
    first_ = false;
    if constexpr (std::is_floating_point_v<T>) {
      fmt::format_to(std::back_inserter(out_), "{:.6f}", value);
    } else {
      fmt::format_to(std::back_inserter(out_), "{}", value);
    }
  }

 private:
  std::string& out_;
  bool first_ = true;
};

/// The Markdown table "| column | unit | type | description |" of `columns`, one row each, with
/// its header: the generated part of docs/metrics.md.
std::string columnMarkdownTable(const std::vector<DeclaredColumn>& columns);

}  // namespace fruitcover
