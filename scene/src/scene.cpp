#include "fruitcover/scene/scene.hpp"

#include "fruitcover/core/error.hpp"
#include "fruitcover/core/text.hpp"

#include <fmt/format.h>

#include <set>

namespace fruitcover::scene {

std::string toString(BaseKind base) {
  switch (base) {
    case BaseKind::StaticPole:
      return "static";
    case BaseKind::CeilingGantry:
      return "gantry";
    case BaseKind::Rail:
      return "rail";
    case BaseKind::Unspecified:
      break;
  }
  return "unspecified";
}

BaseKind parseBaseKind(const std::string& text, const std::string& what) {
  if (text == "static") {
    return BaseKind::StaticPole;
  }
  if (text == "gantry") {
    return BaseKind::CeilingGantry;
  }
  if (text == "rail") {
    return BaseKind::Rail;
  }
  throw InputError(fmt::format("{}: expected 'static', 'gantry' or 'rail', got '{}'", what, text));
}

std::vector<VisualInstance> Scene::visualInstances() const {
  std::vector<VisualInstance> instances;
  for (std::size_t m = 0; m < models.size(); ++m) {
    const Model& model = models[m];
    for (std::size_t v = 0; v < model.visuals.size(); ++v) {
      const Element& visual = model.visuals[v];
      if (!visual.shape.mesh) {
        continue;
      }
      VisualInstance instance;
      instance.model_index = m;
      instance.visual_index = v;
      instance.world_from_mesh = Eigen::Affine3d(model.world_from_model * visual.model_from_element);
      if (visual.shape.kind == ShapeKind::Mesh) {
        instance.world_from_mesh = instance.world_from_mesh * Eigen::Scaling(visual.shape.scale);
      }
      instance.mesh = visual.shape.mesh;
      instances.push_back(std::move(instance));
    }
  }
  return instances;
}

std::size_t Scene::triangleCount() const {
  std::size_t count = 0;
  for (const VisualInstance& instance : visualInstances()) {
    count += instance.mesh->triangleCount();
  }
  return count;
}

std::size_t Scene::plantCount() const {
  std::size_t count = 0;
  for (const Model& model : models) {
    count += model.is_plant ? 1 : 0;
  }
  return count;
}

Aabb Scene::plantBounds() const {
  Aabb box;
  for (const VisualInstance& instance : visualInstances()) {
    if (!models[instance.model_index].is_plant) {
      continue;
    }
    for (const auto& tri : instance.mesh->triangles) {
      for (const std::uint32_t i : tri) {
        box.extend(instance.world_from_mesh * instance.mesh->positions[i].cast<double>());
      }
    }
  }
  return box;
}

void validateScene(const Scene& scene) {
  std::set<std::string> names;
  for (const Model& model : scene.models) {
    if (!names.insert(model.name).second) {
      throw InputError(fmt::format("{}: model '{}' is defined twice (model names must be unique)", scene.source, model.name));
    }
    if (!isValidPose(model.world_from_model, 1e-6)) {
      throw InputError(fmt::format("{}: model '{}': its pose is not a finite rigid transform", scene.source, model.name));
    }
  }
  for (const VisualInstance& instance : scene.visualInstances()) {
    const Model& model = scene.models[instance.model_index];
    const std::string& visual = model.visuals[instance.visual_index].name;
    Aabb box;
    for (const Eigen::Vector3f& p : instance.mesh->positions) box.extend(instance.world_from_mesh * p.cast<double>());
    if (!box.min.allFinite() || !box.max.allFinite() || box.min.cwiseAbs().maxCoeff() > kMaxWorldCoordinate ||
        box.max.cwiseAbs().maxCoeff() > kMaxWorldCoordinate) {
      throw InputError(fmt::format("{}: model '{}', visual '{}': its geometry reaches beyond the world (±{} m; a scale, "
                                   "unit or pose too large?)",
                                   scene.source, model.name, visual, kMaxWorldCoordinate));
    }
    if (!(box.size().maxCoeff() > 1e-6)) {
      throw InputError(fmt::format("{}: model '{}', visual '{}': its geometry collapses to a point (a scale or unit of 0?)",
                                   scene.source, model.name, visual));
    }
  }
}

int Scene::findModel(const std::string& model_name) const {
  for (std::size_t i = 0; i < models.size(); ++i) {
    if (models[i].name == model_name) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

std::shared_ptr<const TriangleMesh> tessellate(const Shape& shape, const Material& material) {
  switch (shape.kind) {
    case ShapeKind::Box:
      return std::make_shared<const TriangleMesh>(makeBox(shape.size, material));
    case ShapeKind::Cylinder:
      return std::make_shared<const TriangleMesh>(makeCylinder(shape.radius, shape.length, material));
    case ShapeKind::Sphere:
      return std::make_shared<const TriangleMesh>(makeSphere(shape.radius, material));
    case ShapeKind::Plane:
      return std::make_shared<const TriangleMesh>(makePlane(shape.normal, shape.size.x(), shape.size.y(), material));
    case ShapeKind::Mesh:
      break;
  }
  return nullptr;
}

}  // namespace fruitcover::scene
