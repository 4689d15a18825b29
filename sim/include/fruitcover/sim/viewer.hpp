#pragma once
/// @file
/// A trial (or a map) as one self-contained interactive 3D page: three.js and the data inlined, so
/// it opens from file:// anywhere with no server or network. It shows the occupied and ROI voxels,
/// the fruit instances' fitted shapes, the true fruit boxes coloured detected or missed, the camera
/// path with a frustum per viewpoint coloured by step kind, and the metrics against plan duration,
/// with a slider that steps through the trial motion by motion, the arm moving with it.

#include "fruitcover/fruits/fruit_map.hpp"
#include "fruitcover/robot/robot_model.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/scene/scene.hpp"

#include <filesystem>
#include <cstdint>
#include <string>
#include <unordered_map>

namespace fruitcover::sim {

/// What a page is made of; only the map is required.
struct ViewerInput {
  std::string title;
  const fruits::FruitMap* map = nullptr;
  const scene::GroundTruth* truth = nullptr;  ///< the true fruits, to colour detected and missed
  std::string metrics_csv;                    ///< a trial's metrics.csv (the curve and the slider)
  std::string trajectory_csv;                 ///< a trial's trajectory.csv (the camera path)
  /// The row after which each voxel was first occupied (TrialResult::voxel_first_row): the slider
  /// then shows the map as it grew; without it the final map stays up.
  const std::unordered_map<std::uint64_t, int>* voxel_first_row = nullptr;
  /// The robot in each aisle (one, unless its rail runs in both), to draw its base (pole, gantry
  /// travel or rails) and the arm's link capsules (the collision model the planner checks) at each
  /// trajectory row's configuration (the q columns, in the model of the row's aisle column).
  /// Empty: no robot drawn.
  std::vector<robot::RobotModel> robots;
  std::string metrics_source = "metrics.csv";       ///< names metrics_csv in errors (its path)
  std::string trajectory_source = "trajectory.csv";  ///< names trajectory_csv in errors
};

/// The folder holding three.min.js and examples/js/controls/OrbitControls.js: FRUITCOVER_THREE_DIR
/// when set, else Debian's libjs-three. InputError naming what to install when missing.
std::filesystem::path threeJsDir();

/// The page's HTML.
std::string viewerHtml(const ViewerInput& input);

}  // namespace fruitcover::sim
