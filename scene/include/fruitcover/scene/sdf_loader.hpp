#pragma once
/// @file
/// Loading Gazebo SDF worlds (SDF 1.4–1.7) without Gazebo.

#include "fruitcover/scene/mesh_io.hpp"
#include "fruitcover/scene/scene.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace fruitcover::scene {

/// Where `model://NAME` URIs are looked up: the given folders first, then each folder of the
/// GAZEBO_MODEL_PATH environment variable (':'-separated), in order.
struct ModelPath {
  std::vector<std::filesystem::path> folders;

  /// `extra` folders followed by those of GAZEBO_MODEL_PATH.
  static ModelPath withEnvironment(const std::vector<std::filesystem::path>& extra);
  /// The folder of model NAME, or empty if no folder holds it.
  std::filesystem::path findModel(const std::string& name) const;
  /// "a, b, c" for error messages.
  std::string describe() const;
};

/// Reads an SDF file holding a <world> (or a single <model>) into a Scene.
///
/// Models may be inline or <include>d by URI; nested models are flattened with "parent::child"
/// names. Poses compose model ∘ link ∘ visual; a world's <state> block overrides model poses, as
/// Gazebo does on load. Geometry box, cylinder, sphere, plane and mesh (with <scale>) are
/// supported; visual meshes are loaded through `meshes`, collision meshes are kept unloaded.
/// Ogre material scripts cannot be resolved: one warning per file, then neutral grey.
/// A model counts as a plant when one of its visuals is a mesh.
///
/// Every problem throws InputError with the file, the line and the element: a missing file,
/// malformed XML, an unresolvable URI (naming it and the folders searched), a mesh without
/// triangles, a non-finite pose, an unknown geometry type.
Scene loadSdfWorld(const std::filesystem::path& path, const ModelPath& model_path, MeshLibrary& meshes);

}  // namespace fruitcover::scene
