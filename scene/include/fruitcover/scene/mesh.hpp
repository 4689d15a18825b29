#pragma once
/// @file
/// Triangle meshes with materials: the geometry every scene is made of.

#include "fruitcover/core/geometry.hpp"
#include "fruitcover/scene/texture.hpp"

#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace fruitcover::scene {

/// Surface appearance of a group of triangles. The name and texture name are what the
/// ground-truth fruit pattern is matched against.
struct Material {
  std::string name;
  std::string texture_name;                      ///< file name of the diffuse texture, empty if none
  Eigen::Vector3f diffuse{0.7f, 0.7f, 0.7f};     ///< RGB in [0, 1], used when there is no texture
  std::shared_ptr<const Texture> texture;        ///< may be null
};

/// Indexed triangle mesh in its own frame (metres), one material index per triangle.
/// `uvs` is either empty or holds one texture coordinate per position.
struct TriangleMesh {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector2f> uvs;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<std::uint32_t> triangle_materials;
  std::vector<Material> materials;

  std::size_t triangleCount() const { return triangles.size(); }
  bool hasUvs() const { return !uvs.empty(); }
  /// Bounds of the vertices that triangles use.
  Aabb bounds() const;
  /// Adds `other` (moved by `transform`) to this mesh, appending its materials.
  void append(const TriangleMesh& other, const Eigen::Affine3f& transform = Eigen::Affine3f::Identity());
  /// Adds a material and returns its index.
  std::uint32_t addMaterial(Material material);
  /// Adds a triangle from three new vertices (no sharing) with the given material.
  void addTriangle(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                   std::uint32_t material);
  /// Throws InputError("<source>: ...") if indices are out of range, coordinates are not finite,
  /// arrays disagree in size or there are no triangles.
  void validate(const std::string& source) const;
};

/// An axis-aligned box of the given full size centred at the origin (12 triangles).
TriangleMesh makeBox(const Vec3& size, const Material& material);
/// A cylinder along Z of the given radius and length centred at the origin.
TriangleMesh makeCylinder(double radius, double length, const Material& material, int segments = 32);
/// A UV sphere centred at the origin.
TriangleMesh makeSphere(double radius, const Material& material, int segments = 32, int rings = 16);
/// A rectangle of the given size in the plane through the origin with the given normal.
TriangleMesh makePlane(const Vec3& normal, double size_x, double size_y, const Material& material);

/// The neutral grey used for surfaces whose material cannot be resolved (Ogre scripts).
Material neutralGrey();

}  // namespace fruitcover::scene
