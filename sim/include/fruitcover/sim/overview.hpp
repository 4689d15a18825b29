#pragma once
/// @file
/// The trial's overview picture: the plants from above and from the side (orthographic, shaded),
/// the camera path with each viewpoint coloured by its step kind, and the detected fruit boxes
/// against the true ones.

#include "fruitcover/eval/metrics.hpp"
#include "fruitcover/fruits/fruit_map.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/scene/scene.hpp"
#include "fruitcover/sim/trial.hpp"

#include <opencv2/core.hpp>

namespace fruitcover::sim {

/// Draws the overview (two panels side by side, 1600 × 700 px, BGR) of `result` on `scene`, with
/// the clusters of `map` and the boxes of `truth`.
cv::Mat drawOverview(const scene::Scene& scene, const scene::GroundTruth& truth, const TrialResult& result,
                     const fruits::FruitMap& map, const eval::MetricParams& metric_params = {});

}  // namespace fruitcover::sim
