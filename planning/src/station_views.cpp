#include "fruitcover/planning/station_views.hpp"

#include "fruitcover/planning/viewpoint.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace fruitcover::planning {

std::vector<Pose> stationViews(const Aabb& region, const SweepPlannerParams& p, double x_min, double x_max, int aisle) {
  const double length = std::max(0.0, x_max - x_min);
  const auto stations = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(length / p.station_spacing - 1e-9)));
  const double step = length / static_cast<double>(stations);
  const double height = region.max.z() - region.min.z();
  const double eye_y = aisle == 0 ? region.min.y() - p.view_distance : region.max.y() + p.view_distance;
  const double across = aisle == 0 ? 1.0 : -1.0;
  std::vector<Pose> views;
  for (std::size_t s = 0; s < stations; ++s) {
    const double x = x_min + step * (static_cast<double>(s) + 0.5);
    for (int k = 0; k < p.levels; ++k) {
      const int level = s % 2 == 0 ? k : p.levels - 1 - k;  // serpentine over the height
      const double z = region.min.z() + height * (static_cast<double>(level) + 0.5) / static_cast<double>(p.levels);
      views.push_back(uprightView(Vec3(x, eye_y, z), Vec3(x, eye_y + across, z)));
    }
  }
  return views;
}

}  // namespace fruitcover::planning
