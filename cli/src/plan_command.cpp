#include "common.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/map/roi_map.hpp"
#include "fruitcover/robot/motion_planner.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <iostream>

namespace fruitcover::cli {
namespace {

// The trajectory sampled every `dt` seconds and at its end: time, every coordinate, camera position.
std::string trajectoryCsv(const robot::Trajectory& t, const robot::RobotModel& robot, double dt) {
  std::string csv = "t";
  for (int i = 0; i < robot.dof(); ++i) {
    csv += fmt::format(",q{}", i + 1);
  }
  csv += ",camera_x,camera_y,camera_z\n";
  const auto row = [&](double time) {
    const robot::Configuration q = t.position(time);
    const Vec3 c = robot.cameraPose(q).translation();
    csv += fmt::format("{:.4f}", time);
    for (int i = 0; i < q.size(); ++i) {
      csv += fmt::format(",{:.6f}", q[i]);
    }
    csv += fmt::format(",{:.5f},{:.5f},{:.5f}\n", c.x(), c.y(), c.z());
  };
  const int steps = static_cast<int>(t.duration() / dt);
  for (int k = 0; k <= steps; ++k) {
    row(k * dt);
  }
  if (steps * dt < t.duration()) {
    row(t.duration());
  }
  return csv;
}

}  // namespace

CommandRunner addPlanCommand(CLI::App& app) {
  CLI::App* command = app.add_subcommand(
      "plan", "Plan a collision-free arm motion from the start pose to a camera pose (exit 3 when there is none)");
  auto options = std::make_shared<SceneOptions>();
  auto base = std::make_shared<std::string>();
  auto arm = std::make_shared<std::string>("ur5");
  auto look_at = std::make_shared<std::string>();
  auto map_file = std::make_shared<std::string>();
  auto trajectory = std::make_shared<std::string>();
  auto seed = std::make_shared<std::uint64_t>(1);
  auto straight = std::make_shared<bool>(false);
  auto json = std::make_shared<bool>(false);
  options->add(*command);
  command->add_option("--base", *base, "static | gantry | rail (default: what the scene asks for, else static)")
      ->check(CLI::IsMember(robot::BaseConfig::names()));
  command->add_option("--arm", *arm, fmt::format("{}", fmt::join(robot::UrParams::names(), " | ")))
      ->capture_default_str()
      ->check(CLI::IsMember(robot::UrParams::names()));
  command->add_option("--look-at", *look_at, "goal camera \"ex ey ez tx ty tz\" (eye and target, image upright)")
      ->required();
  command->add_option("--map", *map_file, "ROI octree (.ot) whose occupied voxels are obstacles");
  command->add_option("--trajectory", *trajectory, "write the timed trajectory as CSV (every 20 ms)");
  command->add_option("--seed", *seed, "seed of the motion planner")->capture_default_str()->check(seedRange());
  command->add_flag("--straight", *straight, "move the camera on a straight line (falls back to planning)");
  command->add_flag("--json", *json, "print the result as JSON");
  return [=]() {
    // Outputs first: a trajectory that cannot be written must not follow a printed "ok": true.
    if (!trajectory->empty()) requireWritableFile(*trajectory);
    const Pose goal = parseLookAt(*look_at, "--look-at");
    scene::MeshLibrary meshes;
    const scene::Scene s = scene::loadScene(options->request(), meshes);
    const robot::RobotModel robot(robot::UrParams::byName(*arm, "--arm"), robot::baseForScene(s, *base));
    robot::ObstacleGrid obstacles = robot::structureObstacles(s, robot);
    if (!map_file->empty()) {
      obstacles.addOccupiedVoxels(map::RoiMap::load(*map_file));
    }
    robot::MotionPlanner planner(robot, {}, *seed);
    planner.setObstacles(&obstacles);
    const robot::Configuration start = robot.base().start;
    const robot::MotionPlan plan = *straight ? planner.straightCameraMove(start, goal) : planner.planToCamera(start, goal);
    const std::string base_name = robot.base().name();
    if (*json) {
      nlohmann::json out = {{"base", base_name},
                            {"arm", *arm},
                            {"ok", plan.ok()},
                            {"failure", robot::toString(plan.failure)},
                            {"message", plan.message},
                            {"planning_s", plan.planning_seconds}};
      if (plan.ok()) {
        out["duration_s"] = plan.trajectory.duration();
        out["joint_length_rad"] = plan.trajectory.jointLength();
        out["waypoints"] = plan.trajectory.waypoints().size();
        const robot::Configuration q = plan.goal();
        out["goal"] = std::vector<double>(q.data(), q.data() + q.size());
      }
      std::cout << out.dump(2) << "\n";
    } else if (plan.ok()) {
      fmt::print("{} base, {}: planned in {:.1f} ms; duration {:.3f} s, joint length {:.3f} rad, {} waypoints\n",
                 base_name, *arm, plan.planning_seconds * 1e3, plan.trajectory.duration(), plan.trajectory.jointLength(),
                 plan.trajectory.waypoints().size());
    } else {
      fmt::print("{} base, {}: no motion: {} ({})\n", base_name, *arm, robot::toString(plan.failure), plan.message);
    }
    if (!plan.ok()) {
      return 3;
    }
    if (!trajectory->empty()) {
      writeFileAtomic(*trajectory, trajectoryCsv(plan.trajectory, robot, 0.02));
      spdlog::info("wrote {}", *trajectory);
    }
    return 0;
  };
}

}  // namespace fruitcover::cli
