#pragma once
/// @file
/// The simulated cell a planner runs in, built in one place for trials (runTrial) and the
/// step-by-step environment (CoverageEnvironment): the arm on its base with its own motion
/// planner, the renderer, the cameras and the planner, all from one resolved configuration and one
/// seed. The ROS simulator node's cell (ros_bridge::SimulatedCell) renders with the same
/// renderOptionsFor and moves the same trialRobot.

#include "fruitcover/planning/viewpoint_planner.hpp"
#include "fruitcover/renderer/renderer.hpp"
#include "fruitcover/sim/simulated_robot.hpp"
#include "fruitcover/sim/trial.hpp"

#include <cstdint>

namespace fruitcover::sim {

/// The renderer's options a resolved configuration gives: its camera intrinsics and the
/// simulator's depth noise, the noise seeded by `seed` (the trial's seed).
sensor::RenderOptions renderOptionsFor(const TrialConfig& config, std::uint64_t seed);

/// The arm, renderer, cameras and planner of one trial or episode. Not movable: the cameras hold
/// the renderer and the arm.
struct TrialCell {
  /// `config` resolved against `scene` (resolveTrialConfig); `models` and `workspaces` are the arm
  /// in each aisle it names (trialRobots, trialWorkspaces); every random choice flows from `seed`.
  TrialCell(const scene::Scene& scene, const scene::GroundTruth& truth, const TrialConfig& config,
            std::vector<robot::RobotModel> models, std::vector<robot::Workspace> workspaces, std::uint64_t seed);
  TrialCell(const TrialCell&) = delete;
  TrialCell& operator=(const TrialCell&) = delete;

  SimulatedRobot robot;
  sensor::Renderer renderer;
  SimulatedCameras cameras;
  planning::ViewpointPlanner planner;
};

}  // namespace fruitcover::sim
