#include "fruitcover/core/error.hpp"
#include "fruitcover/outputs/metrics_table.hpp"

#include <gtest/gtest.h>

#include <set>

namespace fruitcover::outputs {
namespace {

std::string errorOf(std::string_view text) {
  try {
    (void)parseMetricsCsv(text, "trial/metrics.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(MetricsTable, DeclaresEveryColumnOnceWithTheStepFirst) {
  const std::vector<DeclaredColumn>& columns = metricsCsvColumns();
  std::set<std::string_view> names;
  for (const DeclaredColumn& c : columns) {
    EXPECT_TRUE(names.insert(c.column.name).second) << c.column.name << " declared twice";
    EXPECT_FALSE(c.column.description.empty()) << c.column.name;
    // A unit is the name's suffix, so that a reader of the CSV alone sees it.
    if (c.column.unit == "m" || c.column.unit == "s") {
      EXPECT_TRUE(c.column.name.ends_with(std::string("_") + std::string(c.column.unit))) << c.column.name;
    }
  }
  ASSERT_GE(columns.size(), 3U);
  EXPECT_EQ(columns[0].column.name, "step");
  EXPECT_EQ(columns[0].type, ColumnType::Integer);
  EXPECT_EQ(columns[1].column.name, "kind");
  EXPECT_EQ(columns[1].type, ColumnType::Text);
  // The metrics follow the step's columns, in MetricValues' order.
  const std::vector<DeclaredColumn>& metrics = metricColumns();
  ASSERT_LT(metrics.size(), columns.size());
  for (std::size_t k = 0; k < metrics.size(); ++k) {
    EXPECT_EQ(columns[columns.size() - metrics.size() + k].column.name, metrics[k].column.name);
  }
}

TEST(MetricsTable, TheHeaderListsTheDeclaredColumns) {
  ColumnList list;
  struct Row : StepValues {
    MetricValues metrics;
  };
  const Row row{};
  visitMetricsRow(row, list);
  EXPECT_EQ(list.csvHeader().substr(0, 40), "step,kind,motion_duration_s,motion_lengt");
  EXPECT_EQ(list.columns.size(), metricsCsvColumns().size());
}

TEST(MetricsTable, ReadsBackWhatTheDeclarationWrites) {
  struct Row : StepValues {
    MetricValues metrics;
  };
  Row row;
  row.step = 3;
  row.kind = "m2s";
  row.plan_duration_s = 12.5;
  row.metrics.detected_rois = 7;
  row.metrics.roi_voxels_outside = 123456789012;
  row.metrics.mean_instance_volume_error = 0.125;
  ColumnList list;
  visitMetricsRow(row, list);
  std::string csv = list.csvHeader() + "\n";
  visitMetricsRow(row, CsvRowWriter(csv));
  csv += "\n";
  const CsvTable table = parseMetricsCsv(csv, "m.csv");
  ASSERT_EQ(table.rowCount(), 1U);
  EXPECT_EQ(table.cell(0, table.requireColumn("kind")), "m2s");
  EXPECT_EQ(table.cell(0, table.requireColumn("plan_duration_s")), "12.500000");  // six decimals
  EXPECT_EQ(table.cell(0, table.requireColumn("roi_voxels_outside")), "123456789012");
  EXPECT_EQ(table.number(0, table.requireColumn("mean_instance_volume_error")), 0.125);
  EXPECT_EQ(table.integer(0, table.requireColumn("detected_rois"), 0, 100), 7);
}

TEST(MetricsTable, RefusesCorruptFilesNamingFileLineAndColumn) {
  EXPECT_EQ(errorOf("step,kind,plan_duration_s\n0,start,abc\n"),
            "trial/metrics.csv: line 2: column 'plan_duration_s': expected a finite number, got 'abc'");
  EXPECT_EQ(errorOf("step,kind,plan_duration_s\n0,start,nan\n"),
            "trial/metrics.csv: line 2: column 'plan_duration_s': expected a finite number, got 'nan'");
  EXPECT_EQ(errorOf("step,kind,plan_duration_s\n0.5,start,1\n"),
            "trial/metrics.csv: line 2: column 'step': expected a whole number in [-9223372036854775808, "
            "9223372036854775807], got '0.5'");
  EXPECT_EQ(errorOf("step,kind,plan_duration_s\n0,,1\n"), "trial/metrics.csv: line 2: column 'kind': expected text, got an empty cell");
  EXPECT_EQ(errorOf("step,kind,plan_duration_s\n0,start,1\n1,ro"),
            "trial/metrics.csv: line 3: 2 cells, the header has 3 (a cut or malformed row)");
  EXPECT_EQ(errorOf("step,kind\n0,start\n"), "trial/metrics.csv: no column 'plan_duration_s'");
  EXPECT_EQ(errorOf("step,kind,plan_duration_s,bogus\n0,start,1,2\n"),
            "trial/metrics.csv: column 'bogus' is not one of metrics.csv's (docs/metrics.md)");
  // Older trials, from before the instance columns, still load.
  EXPECT_EQ(errorOf("step,kind,plan_duration_s,detected_rois\n0,start,0.000000,0\n"), "");
}

}  // namespace
}  // namespace fruitcover::outputs
