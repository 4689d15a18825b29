#include "fruitcover/fruits/fruit_map.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"

#include <fmt/format.h>

#include <chrono>
#include <unordered_map>

namespace fruitcover::fruits {

FruitMapParams FruitMapParams::fromYaml(const YamlField& node) { return readCheckedParams<FruitMapParams>(node); }

void FruitMapParams::validate(const std::string& what) const {
  MapParams::validate(what);
  if (!(shape_fit.min_axis < shape_fit.max_axis)) {
    throw InputError(fmt::format("{}: shape_min_axis/shape_max_axis: expected shape_min_axis < shape_max_axis", what));
  }
}

FruitMap::FruitMap(FruitMapParams params) : FruitMap(map::RoiMap(params), params) {}

FruitMap::FruitMap(map::RoiMap roi, FruitMapParams params)
    : params_(std::move(params)),
      roi_(std::move(roi)),
      tracker_(std::make_unique<FruitInstanceTracker>(params_.instances)),
      cache_(std::make_unique<InstanceCache>()) {
  params_.validate("map parameters");
}

FruitMap::~FruitMap() = default;
FruitMap::FruitMap(FruitMap&&) noexcept = default;
FruitMap& FruitMap::operator=(FruitMap&&) noexcept = default;

map::InsertStats FruitMap::insert(const LabelledScan& cloud) {
  map::InsertStats stats = roi_.insert(cloud);
  const auto start = std::chrono::steady_clock::now();
  tracker_->insert(roi_.tree(), cloud);
  stats.proximity_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

void FruitMap::clear() {
  roi_.clear();
  tracker_->clear();
}

std::vector<FruitInstance> FruitMap::fruitInstances() const {
  const std::lock_guard lock(cache_->mutex);
  const std::uint64_t identity = roi_.identity();
  const std::uint64_t revision = roi_.changes().revision();
  if (!cache_->instances || cache_->identity != identity || cache_->revision != revision) {
    cache_->instances = tracker_->instances(roi_.tree(), roi_.roiVoxels(), params_.shape_fit);
    cache_->identity = identity;
    cache_->revision = revision;
  }
  return *cache_->instances;
}

std::vector<FruitVoxel> FruitMap::fruitVoxels(const std::vector<FruitInstance>& fruits) const {
  std::unordered_map<map::Key, int, map::Key::KeyHash> instance_of;
  for (const FruitInstance& fruit : fruits) {
    for (const map::Key& key : fruit.voxels) instance_of[key] = fruit.id;
  }
  std::vector<FruitVoxel> voxels;
  for (const map::OccupiedVoxel& v : roi_.occupiedVoxels()) {
    const auto instance = instance_of.find(v.key);
    voxels.push_back({v.center, v.roi, instance == instance_of.end() ? 0 : instance->second});
  }
  return voxels;
}

void FruitMap::exportPly(const std::filesystem::path& path, const std::vector<FruitInstance>& fruits) const {
  struct Vertex {
    float x, y, z;
    std::uint8_t r, g, b;
    std::int32_t instance;
  };
  std::vector<Vertex> vertices;
  for (const FruitVoxel& v : fruitVoxels(fruits)) {
    const auto [r, g, b] = v.color();
    vertices.push_back({static_cast<float>(v.center.x()), static_cast<float>(v.center.y()), static_cast<float>(v.center.z()), r,
                        g, b, static_cast<std::int32_t>(v.instance)});
  }
  std::string bytes = fmt::format(
      "ply\nformat binary_little_endian 1.0\ncomment fruitcover ROI map: occupied voxel centres, ROI red\n"
      "element vertex {}\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty int instance\n"
      "element fruit {}\nproperty int id\nproperty float x\nproperty float y\nproperty float z\n"
      "property float axis_a\nproperty float axis_b\nproperty float axis_c\nproperty float epsilon1\nproperty float epsilon2\n"
      "property float volume\nproperty int voxels\nproperty float surface_seen\nend_header\n",
      vertices.size(), fruits.size());
  const auto append = [&bytes](const auto& value) { bytes.append(reinterpret_cast<const char*>(&value), sizeof(value)); };
  for (const Vertex& v : vertices) {
    append(v.x), append(v.y), append(v.z), append(v.r), append(v.g), append(v.b), append(v.instance);
  }
  for (const FruitInstance& f : fruits) {
    append(static_cast<std::int32_t>(f.id));
    for (int i = 0; i < 3; ++i) append(static_cast<float>(f.shape.center[i]));
    for (int i = 0; i < 3; ++i) append(static_cast<float>(f.shape.axes[i]));
    append(static_cast<float>(f.shape.epsilon1)), append(static_cast<float>(f.shape.epsilon2));
    append(static_cast<float>(f.volume)), append(static_cast<std::int32_t>(f.voxels.size())), append(static_cast<float>(f.surface_seen));
  }
  writeFileAtomic(path, bytes);
}

FruitMap FruitMap::load(const std::filesystem::path& path, FruitMapParams params) {
  map::RoiMap roi = map::RoiMap::load(path, params);
  params.resolution = roi.resolution();
  return FruitMap(std::move(roi), std::move(params));
}

}  // namespace fruitcover::fruits
