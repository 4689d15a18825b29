#include "fruitcover/scene/mesh.hpp"
#include "fruitcover/core/constants.hpp"

#include "fruitcover/core/error.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fruitcover::scene {

Aabb TriangleMesh::bounds() const {
  Aabb box;
  for (const auto& tri : triangles) {
    for (const std::uint32_t i : tri) {
      box.extend(positions[i].cast<double>());
    }
  }
  return box;
}

std::uint32_t TriangleMesh::addMaterial(Material material) {
  materials.push_back(std::move(material));
  return static_cast<std::uint32_t>(materials.size() - 1);
}

void TriangleMesh::append(const TriangleMesh& other, const Eigen::Affine3f& transform) {
  const auto vertex_offset = static_cast<std::uint32_t>(positions.size());
  const auto material_offset = static_cast<std::uint32_t>(materials.size());
  if (hasUvs() != other.hasUvs()) {
    // Keep the invariant "no uvs or one per vertex" by padding with zeros.
    uvs.resize(positions.size(), Eigen::Vector2f::Zero());
  }
  for (const auto& p : other.positions) {
    positions.push_back(transform * p);
  }
  if (other.hasUvs()) {
    uvs.insert(uvs.end(), other.uvs.begin(), other.uvs.end());
  } else if (!uvs.empty()) {
    uvs.resize(positions.size(), Eigen::Vector2f::Zero());
  }
  for (const auto& tri : other.triangles) {
    triangles.push_back({tri[0] + vertex_offset, tri[1] + vertex_offset, tri[2] + vertex_offset});
  }
  for (const std::uint32_t m : other.triangle_materials) {
    triangle_materials.push_back(m + material_offset);
  }
  materials.insert(materials.end(), other.materials.begin(), other.materials.end());
}

void TriangleMesh::addTriangle(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                               std::uint32_t material) {
  const auto base = static_cast<std::uint32_t>(positions.size());
  positions.insert(positions.end(), {a, b, c});
  if (hasUvs()) {
    uvs.insert(uvs.end(), 3, Eigen::Vector2f::Zero());
  }
  triangles.push_back({base, base + 1, base + 2});
  triangle_materials.push_back(material);
}

void TriangleMesh::validate(const std::string& source) const {
  if (triangles.empty()) {
    throw InputError(fmt::format("{}: mesh has no triangles", source));
  }
  if (triangle_materials.size() != triangles.size()) {
    throw InputError(fmt::format("{}: {} triangles but {} material indices", source, triangles.size(),
                                 triangle_materials.size()));
  }
  if (!uvs.empty() && uvs.size() != positions.size()) {
    throw InputError(fmt::format("{}: {} vertices but {} texture coordinates", source, positions.size(), uvs.size()));
  }
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (const std::uint32_t i : triangles[t]) {
      if (i >= positions.size()) {
        throw InputError(fmt::format("{}: triangle {} uses vertex {} of {}", source, t, i, positions.size()));
      }
    }
    if (triangle_materials[t] >= materials.size()) {
      throw InputError(fmt::format("{}: triangle {} uses material {} of {}", source, t, triangle_materials[t],
                                   materials.size()));
    }
  }
  for (std::size_t i = 0; i < positions.size(); ++i) {
    if (!positions[i].allFinite()) {
      throw InputError(fmt::format("{}: vertex {} has a non-finite coordinate", source, i));
    }
  }
  // A mesh whose triangles all have no area draws nothing and has no surface to find fruit on
  // (assimp makes such a "skeleton" stand-in for a file without geometry).
  const bool any_area = std::any_of(triangles.begin(), triangles.end(), [&](const std::array<std::uint32_t, 3>& t) {
    const Eigen::Vector3d a = positions[t[0]].cast<double>();
    return (positions[t[1]].cast<double>() - a).cross(positions[t[2]].cast<double>() - a).squaredNorm() > 0.0;
  });
  if (!any_area) {
    throw InputError(fmt::format("{}: mesh has no triangle with an area ({} degenerate ones)", source, triangles.size()));
  }
}

namespace {

// Adds a quad (a, b, c, d counter-clockwise seen from outside) as two triangles sharing vertices.
void addQuad(TriangleMesh& mesh, const std::array<Eigen::Vector3f, 4>& corners) {
  const auto base = static_cast<std::uint32_t>(mesh.positions.size());
  mesh.positions.insert(mesh.positions.end(), corners.begin(), corners.end());
  mesh.triangles.push_back({base, base + 1, base + 2});
  mesh.triangles.push_back({base, base + 2, base + 3});
  mesh.triangle_materials.insert(mesh.triangle_materials.end(), 2, 0);
}

}  // namespace

TriangleMesh makeBox(const Vec3& size, const Material& material) {
  TriangleMesh mesh;
  mesh.materials.push_back(material);
  const Eigen::Vector3f h = (0.5 * size).cast<float>();
  const auto corner = [&](int sx, int sy, int sz) {
    return Eigen::Vector3f(static_cast<float>(sx) * h.x(), static_cast<float>(sy) * h.y(),
                           static_cast<float>(sz) * h.z());
  };
  addQuad(mesh, {corner(1, -1, -1), corner(1, 1, -1), corner(1, 1, 1), corner(1, -1, 1)});
  addQuad(mesh, {corner(-1, 1, -1), corner(-1, -1, -1), corner(-1, -1, 1), corner(-1, 1, 1)});
  addQuad(mesh, {corner(1, 1, -1), corner(-1, 1, -1), corner(-1, 1, 1), corner(1, 1, 1)});
  addQuad(mesh, {corner(-1, -1, -1), corner(1, -1, -1), corner(1, -1, 1), corner(-1, -1, 1)});
  addQuad(mesh, {corner(-1, -1, 1), corner(1, -1, 1), corner(1, 1, 1), corner(-1, 1, 1)});
  addQuad(mesh, {corner(-1, 1, -1), corner(1, 1, -1), corner(1, -1, -1), corner(-1, -1, -1)});
  return mesh;
}

TriangleMesh makeCylinder(double radius, double length, const Material& material, int segments) {
  TriangleMesh mesh;
  mesh.materials.push_back(material);
  const auto r = static_cast<float>(radius);
  const auto hz = static_cast<float>(0.5 * length);
  const auto ring = [&](int i, float z) {
    const double a = 2.0 * kPi * i / segments;
    return Eigen::Vector3f(r * static_cast<float>(std::cos(a)), r * static_cast<float>(std::sin(a)), z);
  };
  for (int i = 0; i < segments; ++i) {
    addQuad(mesh, {ring(i, -hz), ring(i + 1, -hz), ring(i + 1, hz), ring(i, hz)});
    mesh.addTriangle(Eigen::Vector3f(0, 0, hz), ring(i, hz), ring(i + 1, hz), 0);
    mesh.addTriangle(Eigen::Vector3f(0, 0, -hz), ring(i + 1, -hz), ring(i, -hz), 0);
  }
  return mesh;
}

TriangleMesh makeSphere(double radius, const Material& material, int segments, int rings) {
  TriangleMesh mesh;
  mesh.materials.push_back(material);
  const auto point = [&](int i, int j) {
    const double theta = kPi * j / rings;
    const double phi = 2.0 * kPi * i / segments;
    return Eigen::Vector3f(static_cast<float>(radius * std::sin(theta) * std::cos(phi)),
                           static_cast<float>(radius * std::sin(theta) * std::sin(phi)),
                           static_cast<float>(radius * std::cos(theta)));
  };
  for (int j = 0; j < rings; ++j) {
    for (int i = 0; i < segments; ++i) {
      if (j > 0) {
        mesh.addTriangle(point(i, j), point(i + 1, j), point(i + 1, j + 1), 0);
      }
      if (j + 1 < rings) {
        mesh.addTriangle(point(i, j), point(i + 1, j + 1), point(i, j + 1), 0);
      }
    }
  }
  return mesh;
}

TriangleMesh makePlane(const Vec3& normal, double size_x, double size_y, const Material& material) {
  TriangleMesh mesh;
  mesh.materials.push_back(material);
  const Vec3 n = normal.normalized();
  const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), n);
  const auto corner = [&](double sx, double sy) {
    return Eigen::Vector3f((q * Vec3(0.5 * sx * size_x, 0.5 * sy * size_y, 0.0)).cast<float>());
  };
  addQuad(mesh, {corner(-1, -1), corner(1, -1), corner(1, 1), corner(-1, 1)});
  return mesh;
}

Material neutralGrey() {
  Material grey;
  grey.name = "neutral_grey";
  grey.diffuse = Eigen::Vector3f(0.6f, 0.6f, 0.6f);
  return grey;
}

}  // namespace fruitcover::scene
