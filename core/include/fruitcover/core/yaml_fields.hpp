#pragma once
/// @file
/// Checked reading of YAML configuration: every error names the file, the field path and what
/// was expected (e.g. "plant.yaml: leaves.length: expected a number > 0, got 'abc'").

#include "fruitcover/core/geometry.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace fruitcover {

/// A YAML node together with where it came from, for error messages.
class YamlField {
 public:
  /// Parses `path`; throws InputError naming the file and line on a syntax error.
  static YamlField loadFile(const std::filesystem::path& path);
  /// Wraps an in-memory document; `source` names it in messages.
  static YamlField fromString(const std::string& text, const std::string& source);

  YamlField(YAML::Node node, std::string source, std::string field);

  bool has(const std::string& key) const;
  /// Child map entry; throws if missing.
  YamlField operator[](const std::string& key) const;
  /// Child map entry or nullopt when missing.
  std::optional<YamlField> optional(const std::string& key) const;
  /// List elements; throws when the node is not a sequence.
  std::vector<YamlField> list() const;
  /// Keys of a map node; throws when the node is not a map.
  std::vector<std::string> keys() const;
  /// Throws when the map has a key outside `allowed` (catches typos in configs).
  void expectOnlyKeys(const std::vector<std::string>& allowed) const;

  double asDouble() const;
  /// A finite number within [lo, hi].
  double asDouble(double lo, double hi) const;
  long long asInt(long long lo, long long hi) const;
  bool asBool() const;
  std::string asString() const;
  /// A list of exactly `n` finite numbers.
  std::vector<double> asDoubles(std::size_t n) const;
  Vec3 asVec3() const;

  /// Value of `key` or `fallback` when missing; the range checks as above.
  double get(const std::string& key, double fallback, double lo, double hi) const;
  long long getInt(const std::string& key, long long fallback, long long lo, long long hi) const;
  bool getBool(const std::string& key, bool fallback) const;
  std::string getString(const std::string& key, const std::string& fallback) const;

  /// "file: field: message" as thrown by every accessor.
  [[noreturn]] void fail(const std::string& message) const;
  const std::string& source() const { return source_; }
  const std::string& field() const { return field_; }
  const YAML::Node& node() const { return node_; }

 private:
  std::string describeValue() const;

  YAML::Node node_;
  std::string source_;
  std::string field_;
};

/// "section.key=value" (as `run --set` takes it) as a one-key YAML document, so that it is read and
/// checked like a file's value; InputError naming `what` without a '=' after a key.
std::string assignmentAsYaml(const std::string& text, const std::string& what);

}  // namespace fruitcover
