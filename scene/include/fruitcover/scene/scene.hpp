#pragma once
/// @file
/// A static scene: models placed in the world, each with visual geometry (what cameras see) and
/// collision geometry (what the robot must avoid).

#include "fruitcover/core/geometry.hpp"
#include "fruitcover/scene/mesh.hpp"

#include <memory>
#include <string>
#include <vector>

namespace fruitcover::scene {

/// Which robot base a scene is laid out for (REFERENCE §3).
enum class BaseKind { Unspecified, StaticPole, CeilingGantry, Rail };

std::string toString(BaseKind base);
/// Parses "static" or "gantry"; throws InputError naming `what` otherwise.
BaseKind parseBaseKind(const std::string& text, const std::string& what);

/// Primitive shapes as SDF describes them.
enum class ShapeKind { Box, Cylinder, Sphere, Plane, Mesh };

/// A shape in its own frame; `mesh` holds the tessellated or loaded triangles before `scale`.
struct Shape {
  ShapeKind kind = ShapeKind::Box;
  Vec3 size = Vec3::Zero();   ///< box full size; plane size in x, y
  double radius = 0.0;        ///< cylinder, sphere
  double length = 0.0;        ///< cylinder
  Vec3 normal = Vec3::UnitZ();  ///< plane
  Vec3 scale = Vec3::Ones();  ///< mesh scale (SDF <scale>)
  std::string uri;            ///< mesh URI as written in the file
  std::shared_ptr<const TriangleMesh> mesh;  ///< null for collision meshes (not loaded)
};

/// One visual or collision element of a model, posed in the model frame.
struct Element {
  std::string name;
  Pose model_from_element = Pose::Identity();
  Shape shape;
};

/// A placed model: a plant, a wall, the floor.
struct Model {
  std::string name;
  Pose world_from_model = Pose::Identity();
  bool is_static = true;
  bool is_plant = false;  ///< plants are the models made of meshes; primitives are structure
  std::vector<Element> visuals;
  std::vector<Element> collisions;
};

/// One visual mesh placed in the world: what the renderer and the ground truth iterate over.
struct VisualInstance {
  std::size_t model_index = 0;
  std::size_t visual_index = 0;
  Eigen::Affine3d world_from_mesh = Eigen::Affine3d::Identity();  ///< includes the mesh scale
  std::shared_ptr<const TriangleMesh> mesh;
};

/// A whole scene, as loaded from an SDF world, a YAML scene or a built-in scenario.
struct Scene {
  std::string name;
  std::string source;  ///< file or scenario it came from
  BaseKind base = BaseKind::Unspecified;
  /// Aisles a rail base runs in beside the plants: 1 (the −y side) or 2 (a rail on each side,
  /// the `row-N-both` rows). A trial's robot.aisles overrides it.
  int aisles = 1;
  Eigen::Vector3f background{0.7f, 0.7f, 0.7f};  ///< colour of rays that hit nothing
  Eigen::Vector3f ambient{0.4f, 0.4f, 0.4f};
  std::vector<Model> models;

  /// Every visual with a mesh, in model then visual order (stable: labels index into it).
  std::vector<VisualInstance> visualInstances() const;
  std::size_t triangleCount() const;
  std::size_t plantCount() const;
  /// World bounds of the plants' visual geometry.
  Aabb plantBounds() const;
  /// Index of the model called `name`, or -1.
  int findModel(const std::string& name) const;
};

/// Checks what every loader must guarantee: model names are unique, and every visual lies within
/// the world (finite, within ±kMaxWorldCoordinate of the origin) and is not collapsed to a point
/// (a scale or unit of 0). Throws InputError naming the scene's source, the model and the visual.
void validateScene(const Scene& scene);

/// Builds the visual mesh of a primitive shape (box, cylinder, sphere, plane) with `material`.
std::shared_ptr<const TriangleMesh> tessellate(const Shape& shape, const Material& material);

}  // namespace fruitcover::scene
