#include "fruitcover/core/csv_table.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/core/text.hpp"

#include <gtest/gtest.h>

namespace fruitcover {
namespace {

std::string errorOf(std::string_view text) {
  try {
    (void)CsvTable::parse(text, "t.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CsvTable, ReadsHeaderRowsAndNumbers) {
  const CsvTable table = CsvTable::parse("step,kind,x\n0,start,1.5\n\n1,roi,-2e-3\n", "t.csv");
  ASSERT_EQ(table.header(), (std::vector<std::string>{"step", "kind", "x"}));
  ASSERT_EQ(table.rowCount(), 2U);
  EXPECT_EQ(table.cell(1, 1), "roi");
  EXPECT_EQ(table.number(0, 2), 1.5);
  EXPECT_EQ(table.number(1, 2), -2e-3);
  EXPECT_EQ(table.integer(1, 0, 0, 10), 1);
  EXPECT_EQ(table.lineOf(1), 4U);  // the blank line counts as a line of the file
  EXPECT_EQ(table.column("kind"), 1U);
  EXPECT_FALSE(table.column("y"));
}

TEST(CsvTable, RefusesCutRowsAndBadNumbersNamingLineAndColumn) {
  EXPECT_EQ(errorOf("a,b\n1,2\n3\n"), "t.csv: line 3: 1 cells, the header has 2 (a cut or malformed row)");
  EXPECT_EQ(errorOf(""), "t.csv: no header line (an empty file?)");
  EXPECT_EQ(errorOf("a,,b\n"), "t.csv: line 1: an empty column name");
  EXPECT_EQ(errorOf("a,a\n"), "t.csv: line 1: column 'a' appears twice");
  EXPECT_EQ(errorOf("a\n\xff\n"), "t.csv: not UTF-8 text");
  const CsvTable table = CsvTable::parse("a,b\n1,abc\nnan,7\n,1e999\n", "t.csv");
  const auto message = [&](std::size_t row, std::size_t column) {
    try {
      (void)table.number(row, column);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message(0, 1), "t.csv: line 2: column 'b': expected a finite number, got 'abc'");
  EXPECT_EQ(message(1, 0), "t.csv: line 3: column 'a': expected a finite number, got 'nan'");
  EXPECT_EQ(message(2, 0), "t.csv: line 4: column 'a': expected a finite number, got ''");
  EXPECT_EQ(message(2, 1), "t.csv: line 4: column 'b': expected a finite number, got '1e999'");
  EXPECT_THROW((void)table.integer(1, 1, 0, 5), InputError);
  EXPECT_EQ(table.integer(1, 1, 0, 7), 7);
  EXPECT_THROW((void)table.requireColumn("c"), InputError);
}

TEST(Utf8, AcceptsWellFormedAndRefusesMalformedSequences) {
  EXPECT_TRUE(isValidUtf8("plain"));
  EXPECT_TRUE(isValidUtf8("\xc2\xb1 \xe2\x80\x93 \xf0\x9f\x8d\x85"));  // ±, –, 🍅
  EXPECT_FALSE(isValidUtf8("\xc0\xaf"));          // overlong '/'
  EXPECT_FALSE(isValidUtf8("\xed\xa0\x80"));      // a surrogate
  EXPECT_FALSE(isValidUtf8("\xf4\x90\x80\x80"));  // past U+10FFFF
  EXPECT_FALSE(isValidUtf8("\xe2\x80"));          // cut
  EXPECT_FALSE(isValidUtf8("\x80"));              // a lone continuation byte
}

}  // namespace
}  // namespace fruitcover
