#include "fruitcover/core/constants.hpp"
#include "fruitcover/testsupport/scratch_dir.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/core/rng.hpp"
#include "fruitcover/robot/workspace.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <numbers>

namespace fruitcover::robot {
namespace {

namespace fs = std::filesystem;
constexpr double kTenDegrees = kPi / 18.0;

double reachableShare(const RobotModel& robot, const Workspace& ws, std::uint64_t seed) {
  Rng rng(seed);
  int inside = 0;
  constexpr int kN = 2000;
  for (int n = 0; n < kN; ++n) {
    Configuration c(robot.dof());
    for (int i = 0; i < robot.dof(); ++i) {
      c[i] = rng.uniform(robot.lowerLimits()[i], robot.upperLimits()[i]);
    }
    inside += ws.contains(robot.cameraPose(c).translation()) ? 1 : 0;
  }
  return static_cast<double>(inside) / kN;
}

TEST(Workspace, StaticArmAtTwoCentimetres) {
  const RobotModel robot(UrParams::ur5(), BaseConfig::staticPole());
  const auto start = std::chrono::steady_clock::now();
  const Workspace ws = Workspace::compute(robot, 0.02, kTenDegrees);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  RecordProperty("compute_seconds", std::to_string(seconds));
  // Camera positions of random configurations fall into sampled voxels: 10° steps leave a few
  // holes at the rim of the reach.
  const double share = reachableShare(robot, ws, 1);
  RecordProperty("reachable_share", std::to_string(share));
  EXPECT_GT(share, 0.9);
  // Far away, nothing; just above the base, the arm folded.
  EXPECT_FALSE(ws.contains(Vec3(2.0, 0.0, 0.86)));
  EXPECT_FALSE(ws.contains(Vec3(0.0, 0.0, -0.5)));
  EXPECT_FALSE(ws.contains(Vec3(std::nan(""), 0, 0)));
  EXPECT_TRUE(ws.contains(robot.cameraPose(robot.base().start).translation()));
}

TEST(Workspace, GantrySweepsTheTravel) {
  const RobotModel robot(UrParams::ur5(), BaseConfig::ceilingGantry());
  const Workspace ws = Workspace::compute(robot, 0.1, kTenDegrees);
  EXPECT_GT(reachableShare(robot, ws, 2), 0.97);
  EXPECT_TRUE(ws.contains(Vec3(0.75, 0.75, 0.5))) << "above a plant corner of world19";
  EXPECT_FALSE(ws.contains(Vec3(3.5, 0.0, 1.0)));
}

TEST(Workspace, CacheRoundTripAndBadFiles) {
  const fs::path dir = ::fruitcover::testing::scratchDir("ws_cache");
  fs::remove_all(dir);
  const RobotModel robot(UrParams::ur5(), BaseConfig::ceilingGantry());
  const Workspace first = Workspace::loadOrCompute(robot, 0.1, kTenDegrees, dir);
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) {
    ++files;
  }
  EXPECT_EQ(files, 1);
  const Workspace second = Workspace::loadOrCompute(robot, 0.1, kTenDegrees, dir);
  EXPECT_EQ(first.voxelCount(), second.voxelCount());
  std::ofstream(dir / "bad.bin") << "nonsense";
  EXPECT_THROW(Workspace::load(dir / "bad.bin"), InputError);
  EXPECT_THROW(Workspace::load(dir / "missing.bin"), InputError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fruitcover::robot
