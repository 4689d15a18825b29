#include "fruitcover/experiment/report_document.hpp"

#include "fruitcover/core/text.hpp"

#include <fmt/format.h>

#include <sstream>

namespace fruitcover::experiment {
namespace {

std::string joinCells(const std::vector<std::string>& cells) {
  std::string text;
  for (std::size_t i = 0; i < cells.size(); ++i) text += (i ? " | " : "") + cells[i];
  return text;
}

bool isBold(const std::string& cell) { return cell.size() >= 4 && cell.rfind("**", 0) == 0; }

std::string htmlTable(const Table& table) {
  std::string text = "<table>\n<tr>";
  for (const std::string& h : table.header) text += "<th>" + htmlEscape(h) + "</th>";
  text += "</tr>\n";
  for (const auto& row : table.rows) {
    text += "<tr>";
    for (const std::string& cell : row) {
      text += isBold(cell) ? "<td><b>" + htmlEscape(cell.substr(2, cell.size() - 4)) + "</b></td>"
                           : "<td>" + htmlEscape(cell) + "</td>";
    }
    text += "</tr>\n";
  }
  return text + "</table>\n";
}

// The user's Markdown as HTML paragraphs (blank lines separate them), escaped.
std::string htmlParagraphs(const std::string& markdown) {
  std::string html;
  std::istringstream lines(markdown);
  std::string line;
  std::string paragraph;
  const auto flush = [&] {
    if (!paragraph.empty()) html += "<p>" + htmlEscape(paragraph) + "</p>\n";
    paragraph.clear();
  };
  while (std::getline(lines, line)) {
    if (line.empty()) {
      flush();
    } else {
      paragraph += (paragraph.empty() ? "" : " ") + line;
    }
  }
  flush();
  return html;
}

constexpr const char* kStyle =
    "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em}table{border-collapse:collapse;margin:1em 0}"
    "td,th{border:1px solid #bbb;padding:4px 8px;text-align:right}td:first-child,td:nth-child(2),th{text-align:left}"
    "img{max-width:100%}figure{display:inline-block;width:49%;margin:0}code{background:#eee}";

}  // namespace

std::string markdownTable(const Table& table) {
  std::string text = "| " + joinCells(table.header) + " |\n|";
  for (std::size_t i = 0; i < table.header.size(); ++i) text += i < 2 ? "---|" : "---:|";
  text += "\n";
  for (const auto& row : table.rows) text += "| " + joinCells(row) + " |\n";
  return text;
}

std::string renderMarkdown(const ReportDocument& document) {
  std::string md = "# " + document.title + "\n\n";
  bool in_figures = false;  // consecutive figures stand on consecutive lines
  for (const ReportBlock& block : document.blocks) {
    if (in_figures && block.kind != ReportBlock::Kind::Figure) md += "\n";
    in_figures = block.kind == ReportBlock::Kind::Figure;
    switch (block.kind) {
      case ReportBlock::Kind::Heading: md += "## " + block.text + "\n\n"; break;
      case ReportBlock::Kind::Paragraph: md += block.text + "\n\n"; break;
      case ReportBlock::Kind::Command: md += fmt::format("Made by `{}`.\n\n", block.text); break;
      case ReportBlock::Kind::Markdown: md += block.text + (block.text.back() == '\n' ? "\n" : "\n\n"); break;
      case ReportBlock::Kind::Table: md += markdownTable(block.table) + "\n"; break;
      case ReportBlock::Kind::List:
        md += block.text + "\n\n";
        for (const std::string& item : block.items) md += "- " + item + "\n";
        md += "\n";
        break;
      case ReportBlock::Kind::Figure: md += fmt::format("![{}]({})\n", block.text, block.figure); break;
      case ReportBlock::Kind::Viewers:
        md += block.text + "\n\n";
        for (const std::string& item : block.items) md += fmt::format("- [{}]({})\n", item, item);
        md += "\n";
        break;
    }
  }
  return md;
}

std::string renderHtml(const ReportDocument& document, const std::function<std::string(const std::string&)>& png_bytes) {
  std::string html = fmt::format("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{0}</title><style>{1}</style>"
                                 "</head><body>\n<h1>{0}</h1>\n",
                                 htmlEscape(document.title), kStyle);
  for (const ReportBlock& block : document.blocks) {
    switch (block.kind) {
      case ReportBlock::Kind::Heading: html += "<h2>" + htmlEscape(block.text) + "</h2>\n"; break;
      case ReportBlock::Kind::Paragraph: html += "<p>" + htmlEscape(block.text) + "</p>\n"; break;
      case ReportBlock::Kind::Command: html += "<p>Made by <code>" + htmlEscape(block.text) + "</code>.</p>\n"; break;
      case ReportBlock::Kind::Markdown: html += htmlParagraphs(block.text); break;
      case ReportBlock::Kind::Table: html += htmlTable(block.table); break;
      case ReportBlock::Kind::List:
        html += "<p>" + htmlEscape(block.text) + "</p><ul>\n";
        for (const std::string& item : block.items) html += "<li>" + htmlEscape(item) + "</li>\n";
        html += "</ul>\n";
        break;
      case ReportBlock::Kind::Figure:
        html += fmt::format("<figure><img alt=\"{}\" src=\"data:image/png;base64,{}\"></figure>\n", htmlEscape(block.text),
                            base64(png_bytes(block.figure)));
        break;
      case ReportBlock::Kind::Viewers:
        // The pages stay in their trial folders (several MB each): linked, and the first embedded.
        html += "<p>" + htmlEscape(block.text) + "</p><ul>\n";
        for (const std::string& item : block.items) {
          html += fmt::format("<li><a href=\"{0}\">{0}</a></li>\n", htmlEscape(item));
        }
        html += "</ul>\n";
        if (!block.items.empty()) {
          html += fmt::format("<iframe src=\"{}\" style=\"width:100%;height:640px;border:1px solid #ccc\"></iframe>\n",
                              htmlEscape(block.items.front()));
        }
        break;
    }
  }
  return html + "</body></html>\n";
}

}  // namespace fruitcover::experiment
