#include "fruitcover/core/config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>

namespace fruitcover {

const ConfigNode* ConfigNode::find(std::string_view key) const {
  for (const ConfigNode& child : children) {
    if (child.name == key) return &child;
  }
  return nullptr;
}

const ConfigNode* ConfigNode::findPath(std::string_view path) const {
  const ConfigNode* node = this;
  while (node != nullptr && !path.empty()) {
    const std::size_t dot = path.find('.');
    node = node->find(path.substr(0, dot));
    path = dot == std::string_view::npos ? std::string_view() : path.substr(dot + 1);
  }
  return node;
}

std::string formatNumber(double value) { return fmt::format("{}", value); }

namespace {

std::string plainOrQuoted(const std::string& text, bool plain) {
  YAML::Emitter out;
  if (!plain) out << YAML::DoubleQuoted;
  out << text;
  return out.c_str();
}

std::string numberList(const std::vector<double>& numbers) {
  std::string text = "[";
  for (std::size_t i = 0; i < numbers.size(); ++i) text += (i ? ", " : "") + formatNumber(numbers[i]);
  return text + "]";
}

// The YAML text of a leaf's value.
std::string valueText(const ConfigNode& node) {
  switch (node.kind) {
    case ConfigNode::Kind::Vector3:
    case ConfigNode::Kind::Box:
      return node.numbers.empty() ? "~" : numberList(node.numbers);
    case ConfigNode::Kind::StringList: {
      std::string text = "[";
      for (std::size_t i = 0; i < node.strings.size(); ++i) text += (i ? ", " : "") + plainOrQuoted(node.strings[i], false);
      return text + "]";
    }
    case ConfigNode::Kind::Scalar:
      break;
    case ConfigNode::Kind::SectionList:
      return node.items.empty() ? "[]" : fmt::format("[{} entries]", node.items.size());
    case ConfigNode::Kind::Dictionary: {
      std::string text = "{";
      for (std::size_t i = 0; i < node.children.size(); ++i) {
        text += (i ? ", " : "") + node.children[i].name + ": " + valueText(node.children[i]);
      }
      return text + "}";
    }
    case ConfigNode::Kind::Map:
      return "{}";
  }
  return std::visit(
      [&](const auto& v) -> std::string {
        using V = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<V, std::monostate>) {
          return "~";
        } else if constexpr (std::is_same_v<V, double>) {
          return node.single_precision ? fmt::format("{}", static_cast<float>(v)) : formatNumber(v);
        } else if constexpr (std::is_same_v<V, bool>) {
          return v ? "true" : "false";
        } else if constexpr (std::is_same_v<V, std::string>) {
          return plainOrQuoted(v, !node.choices.empty());
        } else {
          return std::to_string(v);
        }
      },
      node.scalar);
}

void appendYaml(const ConfigNode& node, int indent, bool comments, std::string& out);

// A list of sections in block style: each entry's fields, the first after "- ".
void appendSectionList(const ConfigNode& list, int indent, std::string& out) {
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  for (const ConfigNode& item : list.items) {
    std::string fields;
    appendYaml(item, 0, false, fields);
    bool first = true;
    std::size_t start = 0;
    while (start < fields.size()) {
      const std::size_t end = fields.find('\n', start);
      out += pad + (first ? "- " : "  ") + fields.substr(start, end - start) + "\n";
      first = false;
      start = end == std::string::npos ? fields.size() : end + 1;
    }
    if (first) out += pad + "- {}\n";
  }
}

void appendYaml(const ConfigNode& node, int indent, bool comments, std::string& out) {
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  for (const ConfigNode& child : node.children) {
    const std::string& key = child.name;
    if (comments && !child.doc.empty()) out += pad + "# " + child.doc + "\n";
    const bool nested = child.kind == ConfigNode::Kind::Map || child.kind == ConfigNode::Kind::Dictionary;
    if (nested && !child.children.empty()) {
      out += pad + key + ":\n";
      appendYaml(child, indent + 2, comments && child.kind == ConfigNode::Kind::Map, out);
    } else if (child.kind == ConfigNode::Kind::SectionList && !child.items.empty()) {
      out += pad + key + ":\n";
      appendSectionList(child, indent + 2, out);
    } else {
      out += pad + key + ": " + valueText(child) + "\n";
    }
  }
}

std::string escapeCell(std::string text) {
  std::string out;
  for (const char c : text) {
    if (c == '|') out += "\\";
    out += c;
  }
  return out;
}

std::string allowedText(const ConfigNode& node) {
  if (!node.choices.empty()) {
    std::string text;
    for (const std::string& c : node.choices) text += (text.empty() ? "" : ", ") + ("`" + c + "`");
    return text;
  }
  if (node.range) {
    const bool integer = node.type == "integer" || node.type == "optional integer";
    const auto bound = [integer](double v) {
      if (v <= -std::numeric_limits<double>::max()) return std::string("−∞");
      if (v >= std::numeric_limits<double>::max()) return std::string("∞");
      return integer && std::abs(v) < 1e19 ? fmt::format("{:.0f}", v) : formatNumber(v);
    };
    return fmt::format("{} [{}, {}]", node.type, bound(node.range->lo), bound(node.range->hi));
  }
  return node.type;
}

}  // namespace

std::string ConfigNode::text() const { return valueText(*this); }

std::string toYaml(const ConfigNode& node, bool comments) {
  std::string out;
  appendYaml(node, 0, comments, out);
  return out;
}

std::vector<std::string> leafPaths(const ConfigNode& node, const std::string& prefix) {
  std::vector<std::string> paths;
  for (const ConfigNode& child : node.children) {
    const std::string& key = child.name;
    const std::string path = prefix.empty() ? key : prefix + "." + key;
    if (child.kind == ConfigNode::Kind::Map) {
      for (std::string& p : leafPaths(child, path)) paths.push_back(std::move(p));
    } else {
      paths.push_back(path);
    }
  }
  return paths;
}

std::string toMarkdownRows(const ConfigNode& node, const std::string& prefix) {
  std::string rows;
  for (const ConfigNode& child : node.children) {
    const std::string& key = child.name;
    const std::string path = prefix.empty() ? key : prefix + "." + key;
    if (child.kind == ConfigNode::Kind::Map) {
      rows += toMarkdownRows(child, path);
      continue;
    }
    rows += fmt::format("| `{}` | `{}` | {} | {} |\n", path, escapeCell(valueText(child)), escapeCell(allowedText(child)),
                        escapeCell(child.doc));
    // A list's entries declare their own fields: documented once, with an entry's defaults.
    if (child.kind == ConfigNode::Kind::SectionList) rows += toMarkdownRows(child, path + "[]");
  }
  return rows;
}

ConfigReader::ConfigReader(const YamlField& node) : node_(node) {}

void ConfigReader::finish() const { node_.expectOnlyKeys(known_); }

void ConfigReader::checkRange(const YamlField& field, double value, const Range& range) {
  if (value < range.lo || value > range.hi) {
    field.fail(fmt::format("expected a number in [{}, {}], got {}", formatNumber(range.lo), formatNumber(range.hi),
                           formatNumber(value)));
  }
}

unsigned long long ConfigReader::readUnsigned(const YamlField& field, const Range& range) {
  // yaml-cpp's unsigned conversion accepts "-1" and wraps it; parse the digits ourselves.
  const std::string text = field.node().IsScalar() ? field.node().Scalar() : std::string();
  unsigned long long value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) {
    field.fail(fmt::format("expected a whole number in [{:.0f}, {:.0f}], got {}", range.lo, range.hi,
                           text.empty() ? std::string("nothing") : "'" + text + "'"));
  }
  // Compared as integers where the bound is one: 2^62 + 1 and 2^62 are the same double.
  const bool above = range.hi < 1.8e19 ? value > static_cast<unsigned long long>(range.hi) : false;
  if (static_cast<double>(value) < range.lo || above) {
    field.fail(fmt::format("expected a whole number in [{:.0f}, {:.0f}], got {}", range.lo, range.hi, value));
  }
  return value;
}

void ConfigReader::checkChoice(const YamlField& field, const std::string& value, const Choices& choices) {
  if (!choices.values.empty() && std::find(choices.values.begin(), choices.values.end(), value) == choices.values.end()) {
    field.fail(fmt::format("expected one of {}, got '{}'", fmt::join(choices.values, ", "), value));
  }
}

KeyValueList ConfigReader::readKeyValues(const YamlField& field) {
  if (!field.node().IsMap()) field.fail("expected a map of names to values");
  KeyValueList values;
  for (const std::string& key : field.keys()) {
    const YamlField value = field[key];
    const std::vector<YamlField> entries = value.node().IsSequence() ? value.list() : std::vector{value};
    for (const YamlField& entry : entries) {
      if (!entry.node().IsScalar()) entry.fail("expected a value (a number or text) or a list of them");
      values.emplace_back(key, entry.asString());
    }
  }
  return values;
}

void ConfigWriter::writeKeyValues(ConfigNode& node, const KeyValueList& values) {
  node.kind = ConfigNode::Kind::Dictionary;
  node.type = "map of names to values";
  for (const auto& [key, value] : values) {
    auto it = std::find_if(node.children.begin(), node.children.end(), [&](const ConfigNode& c) { return c.name == key; });
    if (it == node.children.end()) {
      ConfigNode entry;
      entry.name = key;
      entry.kind = ConfigNode::Kind::Scalar;
      entry.type = "string";
      entry.scalar = value;
      node.children.push_back(std::move(entry));
    } else if (it->kind == ConfigNode::Kind::Scalar) {
      it->kind = ConfigNode::Kind::StringList;
      it->type = "list of strings";
      it->strings = {std::get<std::string>(it->scalar), value};
      it->scalar = std::monostate{};
    } else {
      it->strings.push_back(value);
    }
  }
}

std::string declarationHelp(const ConfigNode& node, const std::string& key) {
  std::string allowed;
  if (!node.choices.empty()) {
    allowed = fmt::format("; one of {}", fmt::join(node.choices, ", "));
  } else if (node.range && node.type.ends_with("integer")) {
    allowed = fmt::format("; range [{:.0f}, {:.0f}]", node.range->lo, node.range->hi);
  } else if (node.range) {
    allowed = fmt::format("; range [{}, {}]", formatNumber(node.range->lo), formatNumber(node.range->hi));
  }
  return fmt::format("{} ({}default {}{})", node.doc, key.empty() ? "" : key + "; ", node.text(), allowed);
}

Aabb ConfigReader::readBox(const YamlField& field) {
  const std::vector<double> v = field.asDoubles(6);
  const Aabb box{Vec3(v[0], v[1], v[2]), Vec3(v[3], v[4], v[5])};
  if (!(box.max.array() > box.min.array()).all()) {
    field.fail("expected [xmin, ymin, zmin, xmax, ymax, zmax] with each max > min");
  }
  return box;
}

}  // namespace fruitcover
