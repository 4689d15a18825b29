#pragma once
/// @file
/// Parameters declared once. Every parameter set is a plain struct whose defaults are its member
/// initialisers and which lists its fields, with a one-line description and their limits, in one
/// member template (after Drake's `Serialize(Archive*)` with `DRAKE_NVP`):
///
///     template <class Archive>
///     void serialize(Archive& a) {
///       a.visit("resolution", resolution, "voxel edge length (m)", Range{0.001, 1.0});
///       a.visit("roi", roi, "how scans change the ROI value");  // a nested parameter set
///     }
///
/// The archives below walk that list: `ConfigReader` reads YAML (errors name the file, the field
/// path and what was expected; unknown keys are errors), `ConfigWriter` gives the values as a tree
/// that prints as YAML (with the descriptions as comments), as JSON (sim) and as the documentation
/// table. Nothing else reads or writes parameters, so a field cannot be documented but ignored.
///
/// Supported field types: floating point and integer numbers (with a Range), bool, std::string
/// (optionally restricted to Choices), std::filesystem::path, enums that declare their names (see
/// EnumName), Vec3, Aabb, std::optional of those (null = not set), std::vector of strings, paths
/// or nested parameter sets (a list of sections; an element type with a static
/// `fromShorthand(const YamlField&)` also reads from a scalar, e.g. "paper-1" for a scenario),
/// KeyValueList (a map whose keys the user of the set checks), and nested parameter sets.

#include "fruitcover/core/error.hpp"
#include "fruitcover/core/geometry.hpp"
#include "fruitcover/core/parameters.hpp"
#include "fruitcover/core/text.hpp"
#include "fruitcover/core/yaml_fields.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

namespace fruitcover {

/// A map of names to one value or a list of values, in the order given, each value one entry
/// (`{set: [a=1, b=2], ig: single-ray}` is three entries). Its keys are not declared: the set that
/// holds it checks them (an experiment's planner options are the `fruitcover run` flags).
struct KeyValueList : std::vector<std::pair<std::string, std::string>> {
  using std::vector<std::pair<std::string, std::string>>::vector;
};

namespace config {

template <class E>
concept NamedEnum = std::is_enum_v<E> && requires(E e) { enumNames(e); };

template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};

template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};

/// A list element written as a scalar in YAML, or as the section.
template <class T>
concept HasShorthand = requires(const YamlField& field) {
  { T::fromShorthand(field) } -> std::same_as<T>;
};

/// Types a list holds as strings (a StringList node), not as sections.
template <class T>
inline constexpr bool kTextElement = std::is_same_v<T, std::string> || std::is_same_v<T, std::filesystem::path>;

/// What an unset optional parameter reads into and writes as its type's value: zeros for Eigen's
/// vectors (which their default constructor leaves uninitialised), the default otherwise.
template <class T>
T unsetValue() {
  if constexpr (std::is_base_of_v<Eigen::MatrixBase<T>, T>) {
    return T::Zero();
  } else {
    return T{};
  }
}

}  // namespace config

/// A node of the tree `ConfigWriter` makes: a map of named children, or one value.
struct ConfigNode {
  using Scalar = std::variant<std::monostate, double, long long, unsigned long long, bool, std::string>;
  /// Map: a section (children are its fields); SectionList: a list of sections (items are the
  /// entries, children the fields an entry declares, with an entry's defaults); Dictionary: a
  /// KeyValueList (children are its keys, each a Scalar or a StringList).
  enum class Kind { Map, Scalar, Vector3, Box, StringList, SectionList, Dictionary };

  std::string name;                ///< the field's name in its parent map
  Kind kind = Kind::Map;
  Scalar scalar;                   ///< Kind::Scalar (monostate = null, i.e. an optional not set)
  std::vector<double> numbers;     ///< Kind::Vector3 (3) and Kind::Box (6), empty when not set
  std::vector<std::string> strings;  ///< Kind::StringList
  std::string doc;                 ///< the field's one-line description
  std::string type;                ///< "number", "integer", "bool", "string", "choice", ...
  std::optional<Range> range;      ///< numbers
  bool single_precision = false;   ///< a float: written with the digits a float needs
  std::vector<std::string> choices;  ///< choices and enums
  std::vector<ConfigNode> children;  ///< Kind::Map, in declaration order (see Kind)
  std::vector<ConfigNode> items;     ///< Kind::SectionList: the entries, each a Map

  /// The child called `key`, or null.
  const ConfigNode* find(std::string_view key) const;
  /// The node at a dotted path ("map.resolution"), or null.
  const ConfigNode* findPath(std::string_view path) const;
  /// A leaf's value as YAML text ("0.3", "true", "\"paper-1\"", "[0, 1, 2]", "~").
  std::string text() const;
};

/// YAML text of a tree; with `comments`, each field's description precedes it as a comment.
std::string toYaml(const ConfigNode& node, bool comments = true);
/// Markdown table rows "| `path` | default | allowed | description |" of every leaf under `node`,
/// paths prefixed by `prefix`.
std::string toMarkdownRows(const ConfigNode& node, const std::string& prefix);
/// Every leaf's dotted path under `node`.
std::vector<std::string> leafPaths(const ConfigNode& node, const std::string& prefix = "");
/// Formats a number the way the writer does: the shortest text that reads back as the same double.
std::string formatNumber(double value);
/// "DOC (default D; range [lo, hi])" or "...; one of a, b": a field's description for a
/// command-line flag that sets it; `key` (if given) is named as the field the flag sets.
std::string declarationHelp(const ConfigNode& node, const std::string& key = "");

/// Reads the fields a parameter set visits from one YAML map; fields that are absent keep their
/// current value (so reading files and overrides one after another layers them).
class ConfigReader {
 public:
  explicit ConfigReader(const YamlField& node);

  template <class T, class Limit = std::monostate>
  void visit(const char* name, T& value, const char* /*doc*/, const Limit& limit = {}) {
    known_.emplace_back(name);
    const std::optional<YamlField> child = node_.optional(name);
    if (child) read(*child, value, limit);
  }
  /// Throws when the map has a key no visit asked for.
  void finish() const;

  /// Reads `set` from `node`: every field it visits, and no unknown key.
  template <class T>
  static void read(const YamlField& node, T& set) {
    if (!node.node().IsMap()) node.fail("expected a map of parameters");
    ConfigReader reader(node);
    set.serialize(reader);
    reader.finish();
  }

 private:
  static void checkRange(const YamlField& field, double value, const Range& range);

  template <class T, class Limit>
  static void read(const YamlField& field, T& value, const Limit& limit) {
    if constexpr (config::IsOptional<T>::value) {
      if (field.node().IsNull()) {
        value.reset();
      } else {
        typename T::value_type inner = value ? *value : config::unsetValue<typename T::value_type>();
        read(field, inner, limit);
        value = inner;
      }
    } else if constexpr (std::is_same_v<T, bool>) {
      value = field.asBool();
    } else if constexpr (std::is_floating_point_v<T>) {
      const double v = field.asDouble();
      if constexpr (std::is_same_v<Limit, Range>) checkRange(field, v, limit);
      value = static_cast<T>(v);
    } else if constexpr (std::is_integral_v<T>) {
      value = readInteger<T>(field, limit);
    } else if constexpr (std::is_same_v<T, std::string>) {
      value = field.asString();
      if constexpr (std::is_same_v<Limit, Choices>) checkChoice(field, value, limit);
    } else if constexpr (config::NamedEnum<T>) {
      value = readEnum<T>(field);
    } else if constexpr (std::is_same_v<T, Vec3>) {
      value = field.asVec3();
    } else if constexpr (std::is_same_v<T, Aabb>) {
      value = readBox(field);
    } else if constexpr (std::is_same_v<T, std::filesystem::path>) {
      value = field.asString();
    } else if constexpr (std::is_same_v<T, KeyValueList>) {
      value = readKeyValues(field);
    } else if constexpr (config::IsVector<T>::value) {
      value.clear();
      for (const YamlField& item : field.list()) value.push_back(readElement<typename T::value_type>(item));
    } else {
      ConfigReader::read(field, value);
    }
  }

  template <class E>
  static E readElement(const YamlField& item) {
    if constexpr (config::HasShorthand<E>) {
      if (item.node().IsScalar()) return E::fromShorthand(item);
    }
    E element{};
    read(item, element, std::monostate{});
    return element;
  }
  static KeyValueList readKeyValues(const YamlField& field);

  template <class T, class Limit>
  static T readInteger(const YamlField& field, const Limit& limit) {
    Range range{static_cast<double>(std::numeric_limits<T>::lowest()), static_cast<double>(std::numeric_limits<T>::max())};
    if constexpr (std::is_same_v<Limit, Range>) range = limit;
    if constexpr (std::is_unsigned_v<T>) {
      return static_cast<T>(readUnsigned(field, range));
    } else {
      return static_cast<T>(field.asInt(static_cast<long long>(range.lo), static_cast<long long>(range.hi)));
    }
  }
  static unsigned long long readUnsigned(const YamlField& field, const Range& range);
  static void checkChoice(const YamlField& field, const std::string& value, const Choices& choices);
  static Aabb readBox(const YamlField& field);

  template <class E>
  static E readEnum(const YamlField& field) {
    const std::string text = field.asString();
    std::vector<std::string> names;
    for (const EnumName<E>& entry : enumNames(E{})) {
      if (text == entry.name) return entry.value;
      names.emplace_back(entry.name);
    }
    field.fail(fmt::format("expected one of {}, got '{}'", fmt::join(names, ", "), text));
  }

  YamlField node_;
  std::vector<std::string> known_;
};

/// Reads a parameter set (one with serialize() and validate(what)) from `node`: unknown keys,
/// types and ranges by its declaration, then the values that must fit together; every error
/// names the source and the field.
template <class Params>
Params readCheckedParams(const YamlField& node) {
  Params params;
  ConfigReader::read(node, params);
  params.validate(node.field().empty() ? node.source() : fmt::format("{}: {}", node.source(), node.field()));
  return params;
}

/// Records the fields a parameter set visits, with their values, descriptions and limits.
class ConfigWriter {
 public:
  template <class T, class Limit = std::monostate>
  void visit(const char* name, const T& value, const char* doc, const Limit& limit = {}) {
    ConfigNode node;
    write(node, value, limit);
    node.doc = doc;
    node.name = name;
    root_.children.push_back(std::move(node));
  }

  /// The tree of `set` (taken by value: serialize is a non-const member).
  template <class T>
  static ConfigNode tree(T set) {
    ConfigWriter writer;
    set.serialize(writer);
    return std::move(writer.root_);
  }

 private:
  template <class T, class Limit>
  static void write(ConfigNode& node, const T& value, const Limit& limit) {
    if constexpr (config::IsOptional<T>::value) {
      write(node, value ? *value : config::unsetValue<typename T::value_type>(), limit);
      if (!value) {
        node.scalar = std::monostate{};
        node.numbers.clear();
      }
      node.type = "optional " + node.type;
    } else if constexpr (std::is_same_v<T, bool>) {
      node.kind = ConfigNode::Kind::Scalar;
      node.scalar = value;
      node.type = "bool";
    } else if constexpr (std::is_floating_point_v<T>) {
      node.kind = ConfigNode::Kind::Scalar;
      node.scalar = static_cast<double>(value);
      node.single_precision = std::is_same_v<T, float>;
      node.type = "number";
      if constexpr (std::is_same_v<Limit, Range>) node.range = limit;
    } else if constexpr (std::is_integral_v<T>) {
      node.kind = ConfigNode::Kind::Scalar;
      if constexpr (std::is_unsigned_v<T>) {
        node.scalar = static_cast<unsigned long long>(value);
      } else {
        node.scalar = static_cast<long long>(value);
      }
      node.type = "integer";
      if constexpr (std::is_same_v<Limit, Range>) node.range = limit;
    } else if constexpr (std::is_same_v<T, std::string>) {
      node.kind = ConfigNode::Kind::Scalar;
      node.scalar = value;
      node.type = "string";
      if constexpr (std::is_same_v<Limit, Choices>) {
        node.choices = limit.values;
        node.type = "choice";
      }
    } else if constexpr (config::NamedEnum<T>) {
      node.kind = ConfigNode::Kind::Scalar;
      node.scalar = enumToString(value);
      node.type = "choice";
      for (const EnumName<T>& entry : enumNames(T{})) node.choices.emplace_back(entry.name);
    } else if constexpr (std::is_same_v<T, Vec3>) {
      node.kind = ConfigNode::Kind::Vector3;
      node.numbers = {value.x(), value.y(), value.z()};
      node.type = "[x, y, z]";
    } else if constexpr (std::is_same_v<T, Aabb>) {
      node.kind = ConfigNode::Kind::Box;
      node.numbers = {value.min.x(), value.min.y(), value.min.z(), value.max.x(), value.max.y(), value.max.z()};
      node.type = "[xmin, ymin, zmin, xmax, ymax, zmax]";
    } else if constexpr (std::is_same_v<T, std::filesystem::path>) {
      node.kind = ConfigNode::Kind::Scalar;
      node.scalar = value.string();
      node.type = "path";
    } else if constexpr (std::is_same_v<T, KeyValueList>) {
      writeKeyValues(node, value);
    } else if constexpr (config::IsVector<T>::value) {
      if constexpr (config::kTextElement<typename T::value_type>) {
        node.kind = ConfigNode::Kind::StringList;
        for (const auto& item : value) node.strings.emplace_back(std::filesystem::path(item).string());
        node.type = std::is_same_v<typename T::value_type, std::string> ? "list of strings" : "list of paths";
      } else {
        node.kind = ConfigNode::Kind::SectionList;
        for (const auto& item : value) node.items.push_back(tree(item));
        node.children = tree(typename T::value_type{}).children;
        node.type = "list of sections";
      }
    } else {
      node = tree(value);
      node.type = "section";
    }
  }
  static void writeKeyValues(ConfigNode& node, const KeyValueList& values);

  ConfigNode root_;
};

/// Checks every field of a parameter set against its declaration, however it was set (YAML,
/// command-line flags, code): numbers finite and within their Range, strings among their
/// Choices. The first violation throws InputError "<source>: <field path>: expected ...".
class ConfigChecker {
 public:
  ConfigChecker(std::string source, std::string prefix) : source_(std::move(source)), prefix_(std::move(prefix)) {}

  template <class T, class Limit = std::monostate>
  void visit(const char* name, const T& value, const char* /*doc*/, const Limit& limit = {}) {
    const std::string path = prefix_.empty() ? name : prefix_ + "." + name;
    if constexpr (config::IsOptional<T>::value) {
      if (value) check(path, *value, limit);
    } else {
      check(path, value, limit);
    }
  }

  /// Checks `set` (by value: serialize is a non-const member); fields are named from `prefix`.
  template <class T>
  static void check(T set, const std::string& source, const std::string& prefix = "") {
    ConfigChecker checker(source, prefix);
    set.serialize(checker);
  }

 private:
  template <class T, class Limit>
  void check(const std::string& path, const T& value, const Limit& limit) const {
    if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, std::filesystem::path> ||
                  std::is_same_v<T, KeyValueList> || config::NamedEnum<T>) {
      return;
    } else if constexpr (config::IsVector<T>::value) {
      if constexpr (!config::kTextElement<typename T::value_type>) {
        for (std::size_t i = 0; i < value.size(); ++i) ConfigChecker::check(value[i], source_, fmt::format("{}[{}]", path, i));
      }
    } else if constexpr (std::is_arithmetic_v<T>) {
      const double v = static_cast<double>(value);
      Range range;
      if constexpr (std::is_same_v<Limit, Range>) range = limit;
      if (!std::isfinite(v) || v < range.lo || v > range.hi || !integerWithin(value, range)) {
        const auto text = [](double x) {
          return std::is_integral_v<T> && std::abs(x) < 1e19 ? fmt::format("{:.0f}", x) : formatNumber(x);
        };
        fail(path, fmt::format("expected a number in [{}, {}], got {}", text(range.lo), text(range.hi),
                               std::is_integral_v<T> ? fmt::format("{}", value)
                               : std::isfinite(v) ? text(v) : fmt::format("{}", v)));
      }
    } else if constexpr (std::is_same_v<T, std::string>) {
      // Every text value ends up in config.yaml and summary.json, which are UTF-8 (JSON needs it).
      if (!isValidUtf8(value)) fail(path, "expected UTF-8 text, got bytes that are not");
      if constexpr (std::is_same_v<Limit, Choices>) {
        if (!limit.values.empty() && std::find(limit.values.begin(), limit.values.end(), value) == limit.values.end()) {
          fail(path, fmt::format("expected one of {}, got '{}'", fmt::join(limit.values, ", "), value));
        }
      }
    } else if constexpr (std::is_same_v<T, Vec3>) {
      if (!value.allFinite()) fail(path, "expected finite numbers");
    } else if constexpr (std::is_same_v<T, Aabb>) {
      if (!value.min.allFinite() || !value.max.allFinite() || !(value.max.array() > value.min.array()).all()) {
        fail(path, "expected [xmin, ymin, zmin, xmax, ymax, zmax], finite, with each max > min");
      }
    } else {
      ConfigChecker::check(value, source_, path);
    }
  }
  // Integers against their range as integers: as doubles, 2^62 + 1 passes a bound of 2^62.
  template <class T>
  static bool integerWithin(const T& value, const Range& range) {
    if constexpr (std::is_integral_v<T>) {
      using Wide = std::conditional_t<std::is_unsigned_v<T>, unsigned long long, long long>;
      const auto bound = [](double x) {
        constexpr double lowest = static_cast<double>(std::numeric_limits<Wide>::lowest());
        constexpr double highest = static_cast<double>(std::numeric_limits<Wide>::max());
        if (x <= lowest) return std::numeric_limits<Wide>::lowest();
        if (x >= highest) return std::numeric_limits<Wide>::max();
        return static_cast<Wide>(x);
      };
      const Wide v = static_cast<Wide>(value);
      return v >= bound(range.lo) && v <= bound(range.hi);
    } else {
      return true;
    }
  }
  [[noreturn]] void fail(const std::string& path, const std::string& message) const {
    throw InputError(fmt::format("{}: {}: {}", source_, path, message));
  }

  std::string source_;
  std::string prefix_;
};

/// Reads a whole parameter set from a YAML file (every key checked); throws InputError naming the
/// file and the field.
template <class T>
T loadConfigFile(const std::filesystem::path& path, T defaults = {}) {
  ConfigReader::read(YamlField::loadFile(path), defaults);
  return defaults;
}

}  // namespace fruitcover
