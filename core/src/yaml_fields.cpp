#include "fruitcover/core/yaml_fields.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"

#include <fmt/format.h>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace fruitcover {
namespace {

// Bounds of a document with its aliases expanded. yaml-cpp resolves an alias to the node it
// names, so `a: &x [*x]` is a list that holds itself (every walk recurses forever), ten levels of
// ten aliases ("billion laughs", 480 bytes) expand to 10^10 nodes, and yaml-cpp's own node builder
// spent minutes on a mutated one (found by fuzzing). No file of ours comes near either bound: the
// largest, a 100 m row's scene, holds a few ten thousand nodes.
constexpr std::size_t kMaxYamlDepth = 64;
constexpr std::size_t kMaxYamlNodes = 2'000'000;

// Reads the parser's events (linear in the text, before any node is built) and keeps, for every
// anchor, the size and height its node has with aliases expanded: an alias to an anchor still
// open holds itself, and the expanded total is bounded. Also counts the documents: a second one
// would be ignored by every reader.
class ExpansionBound final : public YAML::EventHandler {
 public:
  ExpansionBound(const std::string& source, const std::string& text) : source_(source), text_(text) {}

  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++documents_ == 1) return;
    // yaml-cpp starts a document at a `---` and also at text that follows a complete node
    // (`[1, 2] junk`): name which one this is.
    // The mark counts characters as the parser decoded them: with NUL bytes in the text (which
    // yaml-cpp may take for UTF-16; found by fuzzing) it can lie beyond the text's bytes.
    const auto pos = static_cast<std::size_t>(std::max(mark.pos, 0));
    if (pos < text_.size() && std::string_view(text_).substr(pos, 3) == "---") {
      throw InputError(fmt::format("{}: line {}: a second YAML document (after ---); one document is expected", source_,
                                   mark.line + 1));
    }
    throw InputError(fmt::format("{}: line {}, column {}: unexpected text after a complete YAML value (one document is "
                                 "expected; a missing `:` or comma?)",
                                 source_, mark.line + 1, mark.column + 1));
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override { leaf(mark, anchor); }
  void OnScalar(const YAML::Mark& mark, const std::string& /*tag*/, YAML::anchor_t anchor,
                const std::string& /*value*/) override {
    leaf(mark, anchor);
  }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    const auto it = done_.find(anchor);
    if (it == done_.end()) {
      throw InputError(fmt::format("{}: line {}: nested deeper than {} levels (an alias that holds itself?); refused",
                                   source_, mark.line + 1, kMaxYamlDepth));
    }
    add(mark, it->second.size, it->second.height);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string& /*tag*/, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value /*style*/) override {
    open(mark, anchor);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string& /*tag*/, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value /*style*/) override {
    open(mark, anchor);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Extent {
    std::size_t size = 1;    // nodes, aliases expanded
    std::size_t height = 1;  // levels, aliases expanded
  };
  struct Open {
    YAML::anchor_t anchor;
    Extent extent;
  };

  void leaf(const YAML::Mark& mark, YAML::anchor_t anchor) {
    add(mark, 1, 1);
    if (anchor != YAML::NullAnchor) done_[anchor] = Extent{};
  }
  void open(const YAML::Mark& mark, YAML::anchor_t anchor) {
    if (open_.size() >= kMaxYamlDepth) {
      throw InputError(fmt::format("{}: line {}: nested deeper than {} levels; refused", source_, mark.line + 1, kMaxYamlDepth));
    }
    count(mark, 1);
    open_.push_back(Open{anchor, Extent{}});
  }
  void close() {
    const Open closed = open_.back();
    open_.pop_back();
    if (closed.anchor != YAML::NullAnchor) done_[closed.anchor] = closed.extent;
    if (!open_.empty()) {
      Extent& parent = open_.back().extent;
      parent.size += closed.extent.size;
      parent.height = std::max(parent.height, closed.extent.height + 1);
    }
  }
  // A node of `size` nodes and `height` levels inside the innermost open container.
  void add(const YAML::Mark& mark, std::size_t size, std::size_t height) {
    if (open_.size() + height > kMaxYamlDepth + 1) {
      throw InputError(fmt::format("{}: line {}: nested deeper than {} levels (aliases of aliases?); refused", source_,
                                   mark.line + 1, kMaxYamlDepth));
    }
    count(mark, size);
    if (!open_.empty()) {
      Extent& parent = open_.back().extent;
      parent.size += size;
      parent.height = std::max(parent.height, height + 1);
    }
  }
  void count(const YAML::Mark& /*mark*/, std::size_t size) {
    expanded_ += size;
    if (expanded_ > kMaxYamlNodes) {
      throw InputError(fmt::format("{}: the document expands to more than {} nodes (aliases of aliases?); refused",
                                   source_, kMaxYamlNodes));
    }
  }

  const std::string& source_;
  const std::string& text_;
  int documents_ = 0;
  std::size_t expanded_ = 0;
  std::vector<Open> open_;
  std::unordered_map<YAML::anchor_t, Extent> done_;
};

// yaml-cpp keeps a map's duplicate keys and answers lookups with the first, so a key given twice
// would be silently half-ignored: refuse it, naming the line and the field. (Bounded: the
// document passed ExpansionBound.)
void rejectDuplicateKeys(const YAML::Node& node, const std::string& source, const std::string& field) {
  if (node.IsMap()) {
    std::vector<std::string> seen;
    for (const auto& entry : node) {
      const std::string key = entry.first.IsScalar() ? entry.first.Scalar() : std::string("(complex key)");
      const std::string child = field.empty() ? key : field + "." + key;
      if (std::find(seen.begin(), seen.end(), key) != seen.end()) {
        throw InputError(fmt::format("{}: line {}: {}: the key is given twice", source, entry.first.Mark().line + 1, child));
      }
      seen.push_back(key);
      rejectDuplicateKeys(entry.second, source, child);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) rejectDuplicateKeys(node[i], source, fmt::format("{}[{}]", field, i));
  }
}

YAML::Node checkedLoad(const std::string& text, const std::string& source) {
  {
    std::istringstream stream(text);
    YAML::Parser parser(stream);
    ExpansionBound bound(source, text);
    while (parser.HandleNextDocument(bound)) {
    }
  }
  YAML::Node node = YAML::Load(text);
  rejectDuplicateKeys(node, source, "");
  return node;
}

}  // namespace

YamlField YamlField::loadFile(const std::filesystem::path& path) {
  const std::string text = readFile(path);
  try {
    return YamlField(checkedLoad(text, path.string()), path.string(), "");
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}: line {}: invalid YAML: {}", path.string(), e.mark.line + 1, e.msg));
  }
}

YamlField YamlField::fromString(const std::string& text, const std::string& source) {
  try {
    return YamlField(checkedLoad(text, source), source, "");
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}: line {}: invalid YAML: {}", source, e.mark.line + 1, e.msg));
  }
}

YamlField::YamlField(YAML::Node node, std::string source, std::string field)
    : node_(std::move(node)), source_(std::move(source)), field_(std::move(field)) {}

void YamlField::fail(const std::string& message) const {
  const std::string where = field_.empty() ? std::string("(document)") : field_;
  throw InputError(fmt::format("{}: {}: {}", source_, where, message));
}

std::string YamlField::describeValue() const {
  if (!node_.IsDefined() || node_.IsNull()) {
    return "nothing";
  }
  if (node_.IsScalar()) {
    return fmt::format("'{}'", node_.Scalar());
  }
  return node_.IsSequence() ? "a list" : "a map";
}

bool YamlField::has(const std::string& key) const { return node_.IsMap() && node_[key].IsDefined(); }

YamlField YamlField::operator[](const std::string& key) const {
  const std::string child = field_.empty() ? key : field_ + "." + key;
  if (!node_.IsMap()) {
    fail(fmt::format("expected a map with key '{}', got {}", key, describeValue()));
  }
  const YAML::Node value = node_[key];
  if (!value.IsDefined()) {
    YamlField(value, source_, child).fail("required field is missing");
  }
  return YamlField(value, source_, child);
}

std::optional<YamlField> YamlField::optional(const std::string& key) const {
  if (!has(key)) {
    return std::nullopt;
  }
  return (*this)[key];
}

std::vector<YamlField> YamlField::list() const {
  if (!node_.IsSequence()) {
    fail(fmt::format("expected a list, got {}", describeValue()));
  }
  std::vector<YamlField> items;
  for (std::size_t i = 0; i < node_.size(); ++i) {
    items.emplace_back(node_[i], source_, fmt::format("{}[{}]", field_, i));
  }
  return items;
}

std::vector<std::string> YamlField::keys() const {
  if (!node_.IsMap()) {
    fail(fmt::format("expected a map, got {}", describeValue()));
  }
  std::vector<std::string> result;
  for (const auto& entry : node_) {
    // A key may be any YAML node (`[1, 2]: x`, `? {a: b}`); ours are names.
    if (!entry.first.IsScalar()) {
      fail("expected plain names as keys, got a list or map as a key");
    }
    result.push_back(entry.first.Scalar());
  }
  return result;
}

void YamlField::expectOnlyKeys(const std::vector<std::string>& allowed) const {
  for (const std::string& key : keys()) {
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      const std::string child = field_.empty() ? key : field_ + "." + key;
      YamlField(node_[key], source_, child)
          .fail(fmt::format("unknown field (expected one of: {})", fmt::join(allowed, ", ")));
    }
  }
}

double YamlField::asDouble() const {
  if (!node_.IsScalar()) {
    fail(fmt::format("expected a number, got {}", describeValue()));
  }
  double value = 0.0;
  if (!YAML::convert<double>::decode(node_, value) || !std::isfinite(value)) {
    fail(fmt::format("expected a finite number, got {}", describeValue()));
  }
  return value;
}

double YamlField::asDouble(double lo, double hi) const {
  const double value = asDouble();
  if (value < lo || value > hi) {
    fail(fmt::format("expected a number in [{}, {}], got {}", lo, hi, value));
  }
  return value;
}

long long YamlField::asInt(long long lo, long long hi) const {
  long long value = 0;
  if (!node_.IsScalar() || !YAML::convert<long long>::decode(node_, value)) {
    fail(fmt::format("expected a whole number, got {}", describeValue()));
  }
  if (value < lo || value > hi) {
    fail(fmt::format("expected a whole number in [{}, {}], got {}", lo, hi, value));
  }
  return value;
}

bool YamlField::asBool() const {
  bool value = false;
  if (!node_.IsScalar() || !YAML::convert<bool>::decode(node_, value)) {
    fail(fmt::format("expected true or false, got {}", describeValue()));
  }
  return value;
}

std::string YamlField::asString() const {
  if (!node_.IsScalar()) {
    fail(fmt::format("expected a string, got {}", describeValue()));
  }
  return node_.Scalar();
}

std::vector<double> YamlField::asDoubles(std::size_t n) const {
  if (!node_.IsSequence() || node_.size() != n) {
    fail(fmt::format("expected a list of {} numbers, got {}", n, describeValue()));
  }
  std::vector<double> values;
  for (const YamlField& item : list()) {
    values.push_back(item.asDouble());
  }
  return values;
}

Vec3 YamlField::asVec3() const {
  const std::vector<double> v = asDoubles(3);
  return {v[0], v[1], v[2]};
}

double YamlField::get(const std::string& key, double fallback, double lo, double hi) const {
  return has(key) ? (*this)[key].asDouble(lo, hi) : fallback;
}

long long YamlField::getInt(const std::string& key, long long fallback, long long lo, long long hi) const {
  return has(key) ? (*this)[key].asInt(lo, hi) : fallback;
}

bool YamlField::getBool(const std::string& key, bool fallback) const {
  return has(key) ? (*this)[key].asBool() : fallback;
}

std::string YamlField::getString(const std::string& key, const std::string& fallback) const {
  return has(key) ? (*this)[key].asString() : fallback;
}

std::string assignmentAsYaml(const std::string& text, const std::string& what) {
  const auto equals = text.find('=');
  if (equals == std::string::npos || equals == 0) {
    throw InputError(fmt::format("{} '{}': expected SECTION.KEY=VALUE, e.g. global_planner.alpha=0.3", what, text));
  }
  const std::string path = text.substr(0, equals);
  std::string yaml;
  std::string indent;
  std::size_t begin = 0;
  for (std::size_t dot = path.find('.'); dot != std::string::npos; dot = path.find('.', begin)) {
    yaml += indent + path.substr(begin, dot - begin) + ":\n";
    indent += "  ";
    begin = dot + 1;
  }
  return yaml + indent + path.substr(begin) + ": " + text.substr(equals + 1) + "\n";
}

}  // namespace fruitcover
