#include "fruitcover/core/output_columns.hpp"

namespace fruitcover {

std::string_view columnTypeName(ColumnType type) {
  switch (type) {
    case ColumnType::Integer:
      return "integer";
    case ColumnType::Number:
      return "number";
    case ColumnType::Text:
      break;
  }
  return "text";
}

std::string ColumnList::csvHeader() const {
  std::string header;
  for (const DeclaredColumn& c : columns) {
    if (!header.empty()) header += ',';
    header += c.column.name;
  }
  return header;
}

namespace {

// A table cell's text: '|' would end the cell.
std::string markdownCell(std::string_view text) {
  std::string out;
  for (const char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

}  // namespace

std::string columnMarkdownTable(const std::vector<DeclaredColumn>& columns) {
  std::string table = "| column | unit | type | description |\n|---|---|---|---|\n";
  for (const DeclaredColumn& c : columns) {
    table += fmt::format("| `{}` | {} | {} | {} |\n", c.column.name, c.column.unit.empty() ? "–" : c.column.unit,
                         columnTypeName(c.type),
                         markdownCell(c.column.description));
  }
  return table;
}

}  // namespace fruitcover
