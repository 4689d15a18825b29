#pragma once
/// @file
/// What a planner session on an arm runs, wherever the arm is: the planner, seed and budget, the
/// arm, the camera, the motion planner and every planner parameter. A trial adds its scene and
/// what the simulated camera adds (`sim::TrialConfig`); the ROS planner node and the Python
/// package read the same sections from the same files, so each parameter is declared once.

#include "fruitcover/core/config.hpp"
#include "fruitcover/planning/planner.hpp"
#include "fruitcover/planning/planner_registry.hpp"
#include "fruitcover/robot/collision.hpp"
#include "fruitcover/robot/motion_planner.hpp"
#include "fruitcover/sensor/camera.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace fruitcover::session {

/// The arm and its base (the `robot` section).
struct RobotConfig {
  std::string arm = "ur5";      ///< ur5 | ur5e
  std::string base = "scene";   ///< static | gantry | rail | scene (what the scene asks for, else static)
  /// Rail base: where the rail starts on the floor; it runs along world +x. Not set: a trial
  /// lays it beside the scene's plants (robot::railBesidePlants); a real robot must set it.
  std::optional<Vec3> rail_start;
  std::optional<double> rail_length;  ///< m of travel; not set: the row's length plus 0.5 m at each end
  double rail_height = robot::kRailHeight;  ///< height of the arm base above the rail (m)
  /// Rail base: the aisles the trolley works in, 1 (the rail above) or 2 (a second rail on the
  /// row's other side, the trolley facing −y there). Not set: the scene's (row-N-both: 2).
  std::optional<int> aisles;
  /// Two aisles: where the far aisle's rail starts on the floor, running along +x like the first.
  /// Not set: a trial lays it beside the plants' +y side, mirroring the first.
  std::optional<Vec3> far_rail_start;
  /// Two aisles: plan duration a change of aisle takes (s), beside the arm's own motions: the
  /// trolley driven out of one aisle and into the other (at a real row's head end) — counted as
  /// rail time.
  double transfer_time = 30.0;

  template <class Archive>
  void serialize(Archive& a) {
    a.visit("arm", arm, "UR model", Choices{robot::UrParams::names()});
    std::vector<std::string> bases = baseNames();
    bases.emplace_back("scene");
    a.visit("base", base, "robot base; scene = what the scene asks for, else static", Choices{bases});
    a.visit("rail_start", rail_start,
            "rail base: the rail's start on the floor [x, y, z], running along +x; ~ = beside the scene's plants");
    a.visit("rail_length", rail_length, "rail base: travel (m); ~ = the row's length plus 0.5 m at each end",
            Range{0.1, 1e4});
    a.visit("rail_height", rail_height, "rail base: height of the arm base above the rail (m)", Range{0.1, 2.0});
    a.visit("aisles", aisles, "rail base: aisles the trolley works in, 1 or 2 (a rail on each side of the row); ~ = the scene's",
            Range{1, 2});
    a.visit("far_rail_start", far_rail_start,
            "two aisles: the far aisle's rail start [x, y, z], running along +x; ~ = mirroring the first beside the plants");
    a.visit("transfer_time", transfer_time, "two aisles: plan duration of a change of aisle (s), counted as rail time",
            Range{0.0, 1e5});
  }

  /// The aisles these settings give the arm (1 unless a rail base has aisles: 2).
  int aisleCount() const { return base == "rail" ? aisles.value_or(1) : 1; }

  /// The base these settings describe in `aisle` (0, or 1 with two aisles), `base` being a base's
  /// name (not "scene"); a rail needs rail_start and rail_length, its far aisle far_rail_start.
  /// Throws InputError naming `what` otherwise.
  robot::BaseConfig baseConfig(const std::string& what, int aisle = 0) const;
};

/// How long a session runs and what it keeps (the `trial` section).
struct TrialSettings {
  std::string planner = "combined";  ///< a registered planner
  std::string planner_name;          ///< the name reports group the trial by ("" = the planner)
  std::uint64_t seed = 1;            ///< every random choice of the trial flows from it
  double budget = 120.0;             ///< plan duration at which the trial ends (s)
  /// When set, the budget is this plan duration per metre of row (s/m) times the row's length
  /// (the plants' extent along x, the rail's direction): rows of any length get the same care.
  std::optional<double> budget_per_metre;
  /// Consecutive steps without a motion before the trial ends early (the map has nothing left
  /// worth a move, or nothing is reachable); the metrics then stay as they are to the budget.
  int max_idle_steps = 10;
  bool views = false;                ///< keep the colour image at every viewpoint (views/)
  bool viewer = true;                ///< write viewer.html, the trial as an interactive 3D page

  template <class Archive>
  void serialize(Archive& a) {
    a.visit("planner", planner, "planner, one of the registered ones (fruitcover run --help lists them)",
            Choices{planning::plannerNames()});
    a.visit("planner_name", planner_name, "name reports group the trial by (\"\" = the planner)");
    a.visit("seed", seed, "seed of every random choice", Range{0, 4.611686018427388e18});
    a.visit("budget", budget, "plan duration at which the trial ends (s)", Range{0.1, 1e6});
    a.visit("budget_per_metre", budget_per_metre,
            "when set, the budget is this plan duration (s) per metre of row (the plants' extent along x)",
            Range{0.01, 1e5});
    a.visit("max_idle_steps", max_idle_steps, "steps without a motion in a row before the trial ends early",
            Range{1, 100000});
    a.visit("views", views, "keep the colour image at every viewpoint in views/");
    a.visit("viewer", viewer, "write viewer.html, the trial as a self-contained interactive 3D page (three.js)");
  }
};

/// The sections every planner session reads, in the order config.yaml writes them.
struct RunConfig {
  TrialSettings trial;
  RobotConfig robot;
  sensor::CameraIntrinsics camera = sensor::CameraIntrinsics::paperCamera();  ///< renderer and planner alike
  robot::PlannerSettings motion;
  planning::PlannerParams planner;

  template <class Archive>
  void serialize(Archive& a) {
    a.visit("trial", trial, "the planner, seed and budget");
    a.visit("robot", robot, "the arm and its base");
    a.visit("camera", camera, "intrinsics of the RGB-D camera and the array cameras (renderer and planner)");
    a.visit("motion", motion, "the motion planner");
    a.visit("map", planner.map, "the ROI octree");
    a.visit("detector", planner.detector, "the fruit detector of the RGB-D frames the map takes");
    a.visit("segmentation", planner.segmentation, "how each frame's fruit pixels are split into fruits for the map's instances");
    a.visit("global_planner", planner.global, "the global viewpoint planner");
    a.visit("move_to_see", planner.move_to_see, "3D Move to See");
    a.visit("random", planner.random, "the random baseline planner");
    a.visit("sweep", planner.sweep, "the fixed sweep, a row's no-planning baseline (its stations are the row planner's too)");
    a.visit("row", planner.row, "the row planner: its stretches, when it leaves one and its pacing");
    a.visit("vmp", planner.vmp, "the VMP peer: its segments, view graph and search");
  }

  /// Checks the values that must fit together (each section's validate); throws InputError naming
  /// `source` and the field.
  void validate(const std::string& source) const;
};

}  // namespace fruitcover::session
