#include "fruitcover/scene/ground_truth.hpp"

#include "fruitcover/core/error.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace fruitcover::scene {

FruitMaterialPattern::FruitMaterialPattern(const std::string& pattern) : pattern_(pattern) {
  try {
    regex_ = std::regex(pattern, std::regex::icase | std::regex::ECMAScript);
  } catch (const std::regex_error& e) {
    throw InputError(fmt::format("fruit material pattern '{}': not a valid regular expression: {}", pattern, e.what()));
  }
}

bool FruitMaterialPattern::matches(const Material& material) const {
  return std::regex_search(material.name, regex_) ||
         (!material.texture_name.empty() && std::regex_search(material.texture_name, regex_));
}

double Fruit::surfaceArea() const {
  double area = 0.0;
  for (const auto& t : triangles) {
    area += 0.5 * (t[1] - t[0]).cross(t[2] - t[0]).norm();
  }
  return area;
}

std::vector<VoxelIndex> Fruit::surfaceVoxels(double resolution) const {
  std::vector<VoxelIndex> voxels;
  const Vec3 half = Vec3::Constant(0.5 * resolution);
  for (const auto& t : triangles) {
    Aabb bounds;
    for (const Vec3& p : t) {
      bounds.extend(p);
    }
    const Eigen::Vector3i lo = (bounds.min / resolution).array().floor().cast<int>();
    const Eigen::Vector3i hi = (bounds.max / resolution).array().floor().cast<int>();
    for (int i = lo.x(); i <= hi.x(); ++i) {
      for (int j = lo.y(); j <= hi.y(); ++j) {
        for (int k = lo.z(); k <= hi.z(); ++k) {
          const Vec3 voxel_center = (Vec3(i, j, k) + Vec3::Constant(0.5)) * resolution;
          if (triangleIntersectsBox(t, voxel_center, half)) {
            voxels.emplace_back(i, j, k);
          }
        }
      }
    }
  }
  const auto less = [](const VoxelIndex& a, const VoxelIndex& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  };
  std::sort(voxels.begin(), voxels.end(), less);
  voxels.erase(std::unique(voxels.begin(), voxels.end()), voxels.end());
  return voxels;
}

std::vector<const Fruit*> GroundTruth::fruitsOf(const std::string& plant_name) const {
  std::vector<const Fruit*> result;
  for (const Fruit& fruit : fruits) {
    if (fruit.plant == plant_name) {
      result.push_back(&fruit);
    }
  }
  return result;
}

namespace {

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  std::size_t find(std::size_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void unite(std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a != b) {
      parent_[std::max(a, b)] = std::min(a, b);
    }
  }

 private:
  std::vector<std::size_t> parent_;
};

struct PositionKey {
  std::int64_t x, y, z;
  bool operator==(const PositionKey&) const = default;
};
struct PositionKeyHash {
  std::size_t operator()(const PositionKey& k) const {
    return std::hash<std::int64_t>()(k.x * 73856093LL ^ k.y * 19349663LL ^ k.z * 83492791LL);
  }
};

// Components of the fruit triangles of one mesh; vertices are welded at 1 µm in the world frame
// because Collada splits vertices along texture seams.
std::vector<std::vector<std::size_t>> fruitComponents(const VisualInstance& instance,
                                                      const std::vector<std::size_t>& fruit_triangles) {
  const TriangleMesh& mesh = *instance.mesh;
  std::unordered_map<PositionKey, std::size_t, PositionKeyHash> first_triangle;
  UnionFind sets(fruit_triangles.size());
  for (std::size_t k = 0; k < fruit_triangles.size(); ++k) {
    for (const std::uint32_t v : mesh.triangles[fruit_triangles[k]]) {
      const Vec3 p = instance.world_from_mesh * mesh.positions[v].cast<double>();
      const PositionKey key{std::llround(p.x() * 1e6), std::llround(p.y() * 1e6), std::llround(p.z() * 1e6)};
      const auto [it, inserted] = first_triangle.emplace(key, k);
      if (!inserted) {
        sets.unite(it->second, k);
      }
    }
  }
  std::vector<std::vector<std::size_t>> components;
  std::unordered_map<std::size_t, std::size_t> component_of_root;
  for (std::size_t k = 0; k < fruit_triangles.size(); ++k) {
    const std::size_t root = sets.find(k);
    const auto [it, inserted] = component_of_root.emplace(root, components.size());
    if (inserted) {
      components.emplace_back();
    }
    components[it->second].push_back(fruit_triangles[k]);
  }
  return components;
}

}  // namespace

GroundTruth extractGroundTruth(const Scene& scene, const FruitMaterialPattern& pattern) {
  GroundTruth truth;
  const std::vector<VisualInstance> instances = scene.visualInstances();
  truth.triangle_fruit.resize(instances.size());
  for (std::size_t n = 0; n < instances.size(); ++n) {
    const VisualInstance& instance = instances[n];
    const TriangleMesh& mesh = *instance.mesh;
    truth.triangle_fruit[n].assign(mesh.triangleCount(), 0);
    const Model& model = scene.models[instance.model_index];
    if (!model.is_plant) {
      continue;
    }
    std::vector<bool> fruit_material(mesh.materials.size());
    for (std::size_t m = 0; m < mesh.materials.size(); ++m) {
      fruit_material[m] = pattern.matches(mesh.materials[m]);
    }
    std::vector<std::size_t> fruit_triangles;
    for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
      if (fruit_material[mesh.triangle_materials[t]]) {
        fruit_triangles.push_back(t);
      }
    }
    for (const std::vector<std::size_t>& component : fruitComponents(instance, fruit_triangles)) {
      if (truth.fruits.size() >= 65535) {
        throw InputError(fmt::format("{}: more than 65535 fruits; labels are 16-bit", scene.source));
      }
      Fruit fruit;
      fruit.id = static_cast<int>(truth.fruits.size()) + 1;
      fruit.plant = model.name;
      fruit.plant_origin = model.world_from_model.translation();
      for (const std::size_t t : component) {
        std::array<Vec3, 3> tri;
        for (int c = 0; c < 3; ++c) {
          tri[static_cast<std::size_t>(c)] =
              instance.world_from_mesh * mesh.positions[mesh.triangles[t][static_cast<std::size_t>(c)]].cast<double>();
          fruit.box.extend(tri[static_cast<std::size_t>(c)]);
        }
        fruit.triangles.push_back(tri);
        truth.triangle_fruit[n][t] = static_cast<std::uint16_t>(fruit.id);
      }
      fruit.center = fruit.box.center();
      truth.fruits.push_back(std::move(fruit));
    }
  }
  return truth;
}

namespace {

bool axisSeparates(const Vec3& axis, const std::array<Vec3, 3>& v, const Vec3& h) {
  if (axis.squaredNorm() < 1e-24) {
    return false;  // degenerate axis from parallel edges: not a separating axis
  }
  const double p0 = axis.dot(v[0]);
  const double p1 = axis.dot(v[1]);
  const double p2 = axis.dot(v[2]);
  const double r = h.x() * std::abs(axis.x()) + h.y() * std::abs(axis.y()) + h.z() * std::abs(axis.z());
  return std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r;
}

}  // namespace

bool triangleIntersectsBox(const std::array<Vec3, 3>& triangle, const Vec3& box_center, const Vec3& half_size) {
  const std::array<Vec3, 3> v = {triangle[0] - box_center, triangle[1] - box_center, triangle[2] - box_center};
  const std::array<Vec3, 3> edges = {v[1] - v[0], v[2] - v[1], v[0] - v[2]};
  // The box's face normals.
  for (int a = 0; a < 3; ++a) {
    const double lo = std::min({v[0][a], v[1][a], v[2][a]});
    const double hi = std::max({v[0][a], v[1][a], v[2][a]});
    if (lo > half_size[a] || hi < -half_size[a]) {
      return false;
    }
  }
  // The triangle's normal.
  if (axisSeparates(edges[0].cross(edges[1]), v, half_size)) {
    return false;
  }
  // The nine edge × axis cross products.
  for (const Vec3& e : edges) {
    for (int a = 0; a < 3; ++a) {
      if (axisSeparates(Vec3::Unit(a).cross(e), v, half_size)) {
        return false;
      }
    }
  }
  return true;
}

}  // namespace fruitcover::scene
