#pragma once
/// @file
/// A report as data: headings, paragraphs, tables, lists and figures in order, built once and
/// written by two small writers, one for Markdown and one for self-contained HTML.

#include <functional>
#include <string>
#include <vector>

namespace fruitcover::experiment {

/// A table kept as cells, so that Markdown and HTML come from the same data. A cell that starts
/// and ends with "**" is bold. The first two columns are labels (left-aligned), the rest numbers.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

/// One block of a report.
struct ReportBlock {
  enum class Kind {
    Heading,    ///< `text` as a section heading
    Paragraph,  ///< `text`, plain
    Command,    ///< "Made by `text`."
    Markdown,   ///< `text` is the user's Markdown (notes): as it is in Markdown, paragraphs in HTML
    Table,      ///< `table`
    List,       ///< `items` as a bulleted list, after `text` as its lead-in paragraph
    Figure,     ///< a PNG figure `figure` (a path relative to the report) with alt text `text`
    Viewers,    ///< links to trials' viewer pages (`items`: relative paths), the first embedded; `text` leads in
  };
  Kind kind = Kind::Paragraph;
  std::string text;
  Table table;
  std::vector<std::string> items;
  std::string figure;
};

/// A whole report.
struct ReportDocument {
  std::string title;
  std::vector<ReportBlock> blocks;

  void heading(std::string text) { blocks.push_back({ReportBlock::Kind::Heading, std::move(text), {}, {}, {}}); }
  void paragraph(std::string text) { blocks.push_back({ReportBlock::Kind::Paragraph, std::move(text), {}, {}, {}}); }
  void table(Table t) { blocks.push_back({ReportBlock::Kind::Table, {}, std::move(t), {}, {}}); }
};

/// A table as Markdown (a header row, the alignment row, the rows).
std::string markdownTable(const Table& table);
/// The document as Markdown.
std::string renderMarkdown(const ReportDocument& document);
/// The document as one HTML page; `png_bytes(path)` gives each figure's bytes, inlined as data URIs
/// so the page opens anywhere without its folder.
std::string renderHtml(const ReportDocument& document, const std::function<std::string(const std::string&)>& png_bytes);

}  // namespace fruitcover::experiment
