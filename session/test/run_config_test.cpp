// The sections a planner session reads: read from YAML like every configuration (unknown keys and
// bad values are errors naming the field), written back exactly, and checked as a whole.

#include "fruitcover/core/error.hpp"
#include "fruitcover/session/run_config.hpp"

#include <gtest/gtest.h>

namespace fruitcover::session {
namespace {

RunConfig readText(const std::string& text) {
  RunConfig config;
  ConfigReader::read(YamlField::fromString(text, "test.yaml"), config);
  config.validate("test.yaml");
  return config;
}

TEST(RunConfig, ReadsTheSectionsAndWritesThemBackExactly) {
  const RunConfig read = readText("trial:\n  planner: global\n  seed: 7\nrobot:\n  arm: ur5e\nglobal_planner:\n  alpha: 0.5\n");
  EXPECT_EQ(read.trial.planner, "global");
  EXPECT_EQ(read.trial.seed, 7U);
  EXPECT_EQ(read.robot.arm, "ur5e");
  EXPECT_DOUBLE_EQ(read.planner.global.alpha, 0.5);
  EXPECT_EQ(read.camera.width, 640);  // untouched sections keep their defaults
  const std::string yaml = toYaml(ConfigWriter::tree(read));
  EXPECT_EQ(toYaml(ConfigWriter::tree(readText(yaml))), yaml);
}

TEST(RunConfig, BadValuesNameTheFileAndTheField) {
  const auto message = [](const std::string& text) {
    try {
      readText(text);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("trial:\n  planner: nonsense\n").find("trial.planner"), std::string::npos);
  EXPECT_NE(message("robot:\n  wheels: 4\n").find("wheels"), std::string::npos);
  EXPECT_NE(message("camera:\n  fx: -1\n").find("test.yaml"), std::string::npos);
  // The simulator's sections are not a session's: a file meant for a trial names them.
  EXPECT_NE(message("scene:\n  scenario: paper-1\n").find("scene"), std::string::npos);
}

}  // namespace
}  // namespace fruitcover::session
