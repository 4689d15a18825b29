// The declaration archives on the field types a parameter set may hold: lists of sections (with
// a scalar shorthand), key-value lists and paths, read, written, checked and documented.
#include "fruitcover/core/config.hpp"

#include <gtest/gtest.h>

namespace fruitcover {
namespace {

struct Entry {
  std::string name;
  double weight = 1.0;
  KeyValueList options;

  static Entry fromShorthand(const YamlField& field) { return Entry{field.asString(), 1.0, {}}; }

  template <class Archive>
  void serialize(Archive& a) {
    a.visit("name", name, "entry name");
    a.visit("weight", weight, "entry weight", Range{0.0, 10.0});
    a.visit("options", options, "free options");
  }
};

struct Study {
  std::vector<Entry> entries;
  std::vector<std::filesystem::path> folders;
  std::filesystem::path out = "results";

  template <class Archive>
  void serialize(Archive& a) {
    a.visit("entries", entries, "the entries");
    a.visit("folders", folders, "folders");
    a.visit("out", out, "output folder");
  }
};

Study readStudy(const std::string& text) {
  Study study;
  ConfigReader::read(YamlField::fromString(text, "study.yaml"), study);
  return study;
}

std::string studyError(const std::string& text) {
  try {
    readStudy(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ConfigArchives, ListsOfSectionsReadTheShorthandAndTheFullForm) {
  const Study study = readStudy("entries: [plain, {name: heavy, weight: 2.5, options: {set: [a=1, b=2], ig: ray}}]\n"
                           "folders: [/tmp, rel]\nout: /x/y\n");
  ASSERT_EQ(study.entries.size(), 2U);
  EXPECT_EQ(study.entries[0].name, "plain");
  EXPECT_EQ(study.entries[0].weight, 1.0);
  EXPECT_EQ(study.entries[1].weight, 2.5);
  // A list value is one entry per item, in the order given.
  EXPECT_EQ(study.entries[1].options,
            (KeyValueList{{"set", "a=1"}, {"set", "b=2"}, {"ig", "ray"}}));
  EXPECT_EQ(study.folders, (std::vector<std::filesystem::path>{"/tmp", "rel"}));
  EXPECT_EQ(study.out, std::filesystem::path("/x/y"));
}

TEST(ConfigArchives, WrittenYamlReadsBackAsTheSameValues) {
  const Study study = readStudy("entries: [plain, {name: heavy, weight: 2.5, options: {set: [a=1, b=2], ig: ray}}]\n"
                           "folders: [\"/with space\"]\n");
  const std::string yaml = toYaml(ConfigWriter::tree(study), false);
  EXPECT_EQ(yaml,
            "entries:\n"
            "  - name: \"plain\"\n"
            "    weight: 1\n"
            "    options: {}\n"
            "  - name: \"heavy\"\n"
            "    weight: 2.5\n"
            "    options:\n"
            "      set: [\"a=1\", \"b=2\"]\n"
            "      ig: \"ray\"\n"
            "folders: [\"/with space\"]\n"
            "out: \"results\"\n");
  EXPECT_EQ(toYaml(ConfigWriter::tree(readStudy(yaml)), false), yaml);
  EXPECT_EQ(toYaml(ConfigWriter::tree(Study{}), false), "entries: []\nfolders: []\nout: \"results\"\n");
}

TEST(ConfigArchives, ErrorsNameTheEntry) {
  EXPECT_NE(studyError("entries: [a, {name: b, wieght: 2}]\n").find("study.yaml: entries[1]"), std::string::npos)
      << studyError("entries: [a, {name: b, wieght: 2}]\n");
  EXPECT_NE(studyError("entries: [a, {name: b, wieght: 2}]\n").find("wieght"), std::string::npos);
  EXPECT_NE(studyError("entries: [{weight: 11}]\n").find("entries[0].weight"), std::string::npos);
  EXPECT_NE(studyError("entries: [{options: {k: {deep: 1}}}]\n").find("entries[0].options.k"), std::string::npos);
  EXPECT_NE(studyError("entries: {name: a}\n").find("entries"), std::string::npos);
  // Set in code, checked by the checker with the entry's index.
  Study study;
  study.entries = {Entry{"a", 1.0, {}}, Entry{"b", -1.0, {}}};
  try {
    ConfigChecker::check(study, "code");
    ADD_FAILURE() << "a weight out of range must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("code: entries[1].weight: expected a number in [0, 10]"), std::string::npos)
        << e.what();
  }
}

TEST(ConfigArchives, DocumentationListsAnEntrysFieldsOnce) {
  const std::string rows = toMarkdownRows(ConfigWriter::tree(Study{}), "");
  EXPECT_NE(rows.find("| `entries` | `[]` | list of sections | the entries |"), std::string::npos) << rows;
  EXPECT_NE(rows.find("| `entries[].weight` | `1` | number [0, 10] | entry weight |"), std::string::npos) << rows;
  EXPECT_NE(rows.find("| `entries[].options` | `{}` | map of names to values | free options |"), std::string::npos) << rows;
  EXPECT_NE(rows.find("| `out` | `\"results\"` | path | output folder |"), std::string::npos) << rows;
}

}  // namespace
}  // namespace fruitcover
