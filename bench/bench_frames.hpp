#pragma once
// Frames shared by the map and planning benchmarks: ten views of a shared world's fruit plants.

#include "fruitcover/perception/scan_builder.hpp"

#include <string>
#include <vector>

namespace fruitcover::bench {

struct Frames {
  std::vector<LabelledScan> clouds;  // voxel-filtered at 1 cm, as the planner inserts them
  Aabb plants;                                    // the plants' visual bounds
};

// Ten views around the fruit plants of ../shared/gazebo/worlds/<world_name>.world, at 0.4–0.6 m;
// rendered once per world and process. Exits with status 2 when the shared data is missing.
const Frames& frames(const std::string& world_name);

}  // namespace fruitcover::bench
