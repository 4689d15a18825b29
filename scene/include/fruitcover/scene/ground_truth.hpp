#pragma once
/// @file
/// Ground-truth fruits: connected components of fruit-material triangles.

#include "fruitcover/core/geometry.hpp"
#include "fruitcover/scene/scene.hpp"

#include <array>
#include <cstdint>
#include <regex>
#include <string>
#include <vector>

namespace fruitcover::scene {

/// Decides which materials are fruit: a case-insensitive regular expression searched in the
/// material name and the texture file name (REFERENCE §1).
class FruitMaterialPattern {
 public:
  /// The default pattern matches frt1, frt2 (the shared red pepper textures), fruit and pepper;
  /// not frt0, the yellow fruit of the same plant library.
  static constexpr const char* kDefault = "frt1|frt2|fruit|pepper";

  explicit FruitMaterialPattern(const std::string& pattern = kDefault);
  bool matches(const Material& material) const;
  const std::string& pattern() const { return pattern_; }

 private:
  std::string pattern_;
  std::regex regex_;
};

/// Integer voxel index: voxel (i, j, k) covers [i·r, (i+1)·r) × … at resolution r, the same grid
/// as OctoMap's keys (key = index + 2^15).
using VoxelIndex = Eigen::Vector3i;

/// One fruit of the scene.
struct Fruit {
  int id = 0;                 ///< 1-based; the value in rendered label images
  std::string plant;          ///< name of the model it belongs to
  Aabb box;                   ///< world-frame bounds
  Vec3 center = Vec3::Zero();  ///< centre of `box`
  /// World position of its plant model's frame: the authors' evaluator voxelises each fruit in
  /// its plant's frame and shifts it by this position in whole voxels (REFERENCE §7).
  Vec3 plant_origin = Vec3::Zero();
  std::vector<std::array<Vec3, 3>> triangles;  ///< world-frame surface

  double surfaceArea() const;
  /// The voxels (at `resolution` metres) that the fruit's surface passes through, by an exact
  /// triangle/box overlap test; sorted and unique.
  std::vector<VoxelIndex> surfaceVoxels(double resolution) const;
};

/// All fruits of a scene, and which triangle of which visual belongs to which fruit.
struct GroundTruth {
  std::vector<Fruit> fruits;
  /// Per visual instance (order of Scene::visualInstances()), per triangle: fruit id or 0.
  std::vector<std::vector<std::uint16_t>> triangle_fruit;

  /// Fruits on plant `plant_name`.
  std::vector<const Fruit*> fruitsOf(const std::string& plant_name) const;
};

/// Finds the fruits: per plant visual, the triangles whose material matches `pattern`, split into
/// connected components (triangles sharing a vertex position within 1 µm). Fruits are numbered in
/// visual-instance order, then by the lowest triangle index of the component.
GroundTruth extractGroundTruth(const Scene& scene, const FruitMaterialPattern& pattern = FruitMaterialPattern());

/// Exact triangle / axis-aligned box overlap (separating-axis test, Akenine-Möller 2001).
bool triangleIntersectsBox(const std::array<Vec3, 3>& triangle, const Vec3& box_center, const Vec3& half_size);

}  // namespace fruitcover::scene
