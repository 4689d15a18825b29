// The ROS nodes' parameters: declared once, unknown and mistyped ones refused naming the
// parameter, the documented string form of list parameters accepted, docs/ros.md's tables current.

#include "fruitcover/ros_bridge/node_params.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace fruitcover::ros_bridge {
namespace {

std::string plannerError(const ParamList& params) {
  try {
    (void)readPlannerNodeParams("/fruitcover_planner", params);
  } catch (const ParamError& e) {
    return e.what();
  }
  return "";
}

TEST(NodeParams, DefaultsAndGivenValues) {
  const PlannerNodeParams defaults = readPlannerNodeParams("/p", {});
  EXPECT_EQ(defaults.trajectory_topic, "scaled_pos_joint_traj_controller/command");
  EXPECT_TRUE(defaults.auto_start);
  const PlannerNodeParams p = readPlannerNodeParams(
      "/p", {{"dry_run", true}, {"observation_timeout", 2}, {"settle_time", 0.25}, {"overrides", std::vector<std::string>{"a.b=1"}},
             {"world_frame", std::string("map")}});
  EXPECT_TRUE(p.dry_run);
  EXPECT_EQ(p.observation_timeout, 2.0);  // an int is taken for a number
  EXPECT_EQ(p.settle_time, 0.25);
  EXPECT_EQ(p.overrides, (std::vector<std::string>{"a.b=1"}));
  EXPECT_EQ(p.world_frame, "map");
}

TEST(NodeParams, OverridesAsTheDocumentedStringForm) {
  const PlannerNodeParams p =
      readPlannerNodeParams("/p", {{"overrides", std::string("['trial.budget=30', 'global_planner.alpha=0.3']")}});
  EXPECT_EQ(p.overrides, (std::vector<std::string>{"trial.budget=30", "global_planner.alpha=0.3"}));
  EXPECT_NE(plannerError({{"overrides", std::string("[unclosed")}}).find("overrides: expected a list of strings"), std::string::npos);
  EXPECT_NE(plannerError({{"overrides", std::string("just text")}}).find("overrides"), std::string::npos);
}

// The defects of issue 35 item 7: each was silently ignored before.
TEST(NodeParams, UnknownAndMistypedParametersAreRefusedNamingThem) {
  EXPECT_NE(plannerError({{"dryrun", true}}).find("/fruitcover_planner: dryrun: unknown field"), std::string::npos);
  EXPECT_NE(plannerError({{"auto_strat", false}}).find("auto_strat: unknown field"), std::string::npos);
  EXPECT_NE(plannerError({{"observation_timeout", std::string("abc")}}).find("observation_timeout: expected a finite number"),
            std::string::npos);
  EXPECT_NE(plannerError({{"dry_run", std::string("maybe")}}).find("dry_run"), std::string::npos);
  EXPECT_NE(plannerError({{"trajectory_period", 5.0}}).find("trajectory_period: expected a number in [0.001, 1]"),
            std::string::npos);
  EXPECT_NE(plannerError({{"world_frame", std::vector<std::string>{"a"}}}).find("world_frame"), std::string::npos);
  try {
    (void)readSimNodeParams("/sim", {{"clock", std::string("gps")}});
    ADD_FAILURE() << "clock gps was taken";
  } catch (const ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("/sim: clock: expected one of wall, sim"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)readSimNodeParams("/sim", {{"joint_state_rate", 10.0}, {"rgbd_rate", 15.0}}), ParamError);
}

std::string section(const std::string& doc, const std::string& marker) {
  const std::string begin = "<!-- generated: " + marker + " -->\n";
  const std::size_t from = doc.find(begin);
  const std::size_t to = doc.find("<!-- end of generated part -->", from);
  if (from == std::string::npos || to == std::string::npos) return "(no generated part '" + marker + "')";
  return doc.substr(from + begin.size(), to - from - begin.size());
}

TEST(NodeParams, DocumentationTablesAreTheDeclarations) {
  std::ifstream in(std::filesystem::path(FRUITCOVER_SOURCE_DIR) / "docs" / "ros.md");
  std::stringstream doc;
  doc << in.rdbuf();
  EXPECT_EQ(section(doc.str(), "fruitcover_ros_planner --params-markdown"), plannerNodeParamsMarkdown())
      << "regenerate docs/ros.md's table: build/ros/nodes/fruitcover_ros_planner --params-markdown";
  EXPECT_EQ(section(doc.str(), "fruitcover_ros_sim --params-markdown"), simNodeParamsMarkdown())
      << "regenerate docs/ros.md's table: build/ros/nodes/fruitcover_ros_sim --params-markdown";
}

}  // namespace
}  // namespace fruitcover::ros_bridge
