#include "fruitcover/outputs/metrics_table.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <limits>

namespace fruitcover::outputs {
namespace {

// The row type the declarations are listed from.
struct MetricsRow : StepValues {
  MetricValues metrics;
};

}  // namespace

const std::vector<DeclaredColumn>& metricsCsvColumns() {
  static const std::vector<DeclaredColumn> columns = [] {
    ColumnList list;
    const MetricsRow row{};
    visitMetricsRow(row, list);
    return list.columns;
  }();
  return columns;
}

const std::vector<DeclaredColumn>& metricColumns() {
  static const std::vector<DeclaredColumn> columns = [] {
    ColumnList list;
    const MetricValues values{};
    MetricValues::visitColumns(values, list);
    return list.columns;
  }();
  return columns;
}

CsvTable parseMetricsCsv(std::string_view text, const std::string& source) {
  CsvTable table = CsvTable::parse(text, source);
  for (const char* name : {"step", "kind", "plan_duration_s"}) (void)table.requireColumn(name);
  const std::vector<DeclaredColumn>& declared = metricsCsvColumns();
  for (std::size_t c = 0; c < table.header().size(); ++c) {
    const auto it = std::find_if(declared.begin(), declared.end(),
                                 [&](const DeclaredColumn& d) { return d.column.name == table.header()[c]; });
    if (it == declared.end()) {
      throw InputError(fmt::format("{}: column '{}' is not one of metrics.csv's (docs/metrics.md)", source, table.header()[c]));
    }
    for (std::size_t row = 0; row < table.rowCount(); ++row) {
      if (it->type == ColumnType::Integer) {
        (void)table.integer(row, c, std::numeric_limits<long long>::lowest(), std::numeric_limits<long long>::max());
      } else if (it->type == ColumnType::Number) {
        (void)table.number(row, c);
      } else if (table.cell(row, c).empty()) {
        table.fail(row, c, "expected text, got an empty cell");
      }
    }
  }
  return table;
}

CsvTable readMetricsCsv(const std::filesystem::path& path) { return parseMetricsCsv(readFile(path), path.string()); }

}  // namespace fruitcover::outputs
