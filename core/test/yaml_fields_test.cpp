#include "fruitcover/core/yaml_fields.hpp"

#include "fruitcover/core/error.hpp"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <chrono>
#include <functional>

namespace fruitcover {
namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(YamlField, ReadsCheckedValues) {
  const YamlField doc = YamlField::fromString("a: 1.5\nb: [1, 2, 3]\nc: {d: true}\n", "test.yaml");
  EXPECT_DOUBLE_EQ(doc["a"].asDouble(0, 2), 1.5);
  EXPECT_EQ(doc["b"].asVec3(), Vec3(1, 2, 3));
  EXPECT_TRUE(doc["c"]["d"].asBool());
  EXPECT_DOUBLE_EQ(doc.get("missing", 4.0, 0, 10), 4.0);
}

TEST(YamlField, ErrorsNameFileAndField) {
  const YamlField doc = YamlField::fromString("leaves: {length: abc, count: 3.5}\nlist: [1, 2]\n", "plant.yaml");
  EXPECT_EQ(errorOf([&] { doc["leaves"]["length"].asDouble(); }),
            "plant.yaml: leaves.length: expected a finite number, got 'abc'");
  EXPECT_EQ(errorOf([&] { doc["leaves"]["count"].asInt(0, 10); }),
            "plant.yaml: leaves.count: expected a whole number, got '3.5'");
  EXPECT_EQ(errorOf([&] { doc["list"].asVec3(); }), "plant.yaml: list: expected a list of 3 numbers, got a list");
  EXPECT_EQ(errorOf([&] { doc["nope"]; }), "plant.yaml: nope: required field is missing");
  EXPECT_EQ(errorOf([&] { doc.get("leaves", 0, 0, 1); }), "plant.yaml: leaves: expected a number, got a map");
  EXPECT_NE(errorOf([&] { doc.expectOnlyKeys({"leaves"}); }).find("list: unknown field"), std::string::npos);
}

TEST(YamlField, RangeChecked) {
  const YamlField doc = YamlField::fromString("x: 5\ny: .nan\n", "t.yaml");
  EXPECT_EQ(errorOf([&] { doc["x"].asDouble(0, 1); }), "t.yaml: x: expected a number in [0, 1], got 5");
  EXPECT_EQ(errorOf([&] { doc["y"].asDouble(); }), "t.yaml: y: expected a finite number, got '.nan'");
}

TEST(YamlField, SyntaxErrorNamesLine) {
  const std::string message = errorOf([] { YamlField::fromString("a: 1\nb: [1, 2\n", "bad.yaml"); });
  EXPECT_NE(message.find("bad.yaml: line"), std::string::npos) << message;
}

TEST(YamlField, MissingFile) {
  EXPECT_EQ(errorOf([] { YamlField::loadFile("/nonexistent/x.yaml"); }), "/nonexistent/x.yaml: file not found");
}

// Issue 35, item 1: an alias that holds itself recursed without end (SIGSEGV) in every reader, and
// ten levels of ten aliases ran for more than 30 s; both are refused at once, naming the source.
TEST(YamlField, RecursiveAliasesAndAliasBombsAreRefused) {
  for (const char* recursive : {"a: &x [*x]\n", "&x {a: *x}\n", "a: &x {b: [1, *x]}\n"}) {
    const std::string message = errorOf([&] { YamlField::fromString(recursive, "a.yaml"); });
    EXPECT_NE(message.find("a.yaml"), std::string::npos) << recursive << ": " << message;
    EXPECT_NE(message.find("nested deeper than"), std::string::npos) << recursive << ": " << message;
  }
  std::string laughs = "a: &a [x, x, x, x, x, x, x, x, x, x]\n";
  for (char level = 'b'; level <= 'j'; ++level) {
    const char below = static_cast<char>(level - 1);
    laughs += fmt::format("{0}: &{0} [*{1}, *{1}, *{1}, *{1}, *{1}, *{1}, *{1}, *{1}, *{1}, *{1}]\n", level, below);
  }
  ASSERT_LT(laughs.size(), 600U);
  const auto start = std::chrono::steady_clock::now();
  const std::string message = errorOf([&] { YamlField::fromString(laughs, "laughs.yaml"); });
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
  EXPECT_NE(message.find("laughs.yaml: the document expands to more than"), std::string::npos) << message;
  // Aliases that expand to little are fine (YAML users share anchors legitimately).
  const YamlField shared = YamlField::fromString("base: &b {x: 1}\none: *b\ntwo: *b\n", "ok.yaml");
  EXPECT_DOUBLE_EQ(shared["two"]["x"].asDouble(), 1.0);
}

// Issue 35, item 10: a second document after `---` was ignored by every reader.
TEST(YamlField, ASecondDocumentIsRefused) {
  const std::string message = errorOf([] { YamlField::fromString("a: 1\n---\na: 2\n", "two.yaml"); });
  EXPECT_NE(message.find("two.yaml: line 2: a second YAML document"), std::string::npos) << message;  // the `---` line
  EXPECT_NO_THROW(YamlField::fromString("---\na: 1\n", "one.yaml"));
  EXPECT_NO_THROW(YamlField::fromString("", "empty.yaml"));
  // Text after a complete value starts a document too in yaml-cpp; it is named as what it is.
  const std::string junk = errorOf([] { YamlField::fromString("[1, 2] junk\n", "junk.yaml"); });
  EXPECT_NE(junk.find("junk.yaml: line 1, column 8: unexpected text after a complete YAML value"), std::string::npos) << junk;
  EXPECT_EQ(junk.find("second YAML document"), std::string::npos) << junk;
  // With NUL bytes in the text the parser's marks can count past its bytes; the check for `---`
  // must not read there (found by fuzzing: fuzz/regressions/plant_params/mark-past-the-text.yaml).
  const std::string nul_text(
      "\012\000!\000\012stem_count: [2, 2]\012fork_height: [0.1, 0.12]\012leaf_length: [0.1, 0.12]"
      "\012fruit_count: [2, 3]\012fruit_size: [0.05, 0.06]\012fruit_zone: [0.2, 8.45]\012occluded_"
      "fraction: 0.5\012leaf_skip: 0.2\012s\012\000!\000\000",
      187);
  const std::string nul = errorOf([&] { YamlField::fromString(nul_text, "nul.yaml"); });
  EXPECT_NE(nul.find("nul.yaml"), std::string::npos) << nul;
}

}  // namespace
}  // namespace fruitcover
