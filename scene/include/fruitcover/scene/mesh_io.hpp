#pragma once
/// @file
/// Reading meshes with assimp (Collada, OBJ, PLY, STL, glTF) and writing them back out.

#include "fruitcover/scene/mesh.hpp"

#include <filesystem>
#include <map>
#include <memory>

namespace fruitcover::scene {

/// Loads a mesh file as one TriangleMesh in metres: the file's unit and every node matrix are
/// applied; a Collada Z-up file is *not* rotated to Y-up (the shared plants are Z-up, like Gazebo).
/// Textures are read relative to the mesh file with stb_image. Throws InputError naming the file
/// when it cannot be read or holds no triangles.
TriangleMesh loadMesh(const std::filesystem::path& path);

/// Writes `mesh` in the format its extension names (.obj, .gltf, .glb, .ply, .stl) through assimp.
/// All files of the export (e.g. .obj + .mtl) appear at once: they are written into a temporary
/// folder beside `path` and renamed into place.
void exportMesh(const TriangleMesh& mesh, const std::filesystem::path& path);

/// Loads each mesh file once and shares it between the scene's instances (one world has the same
/// plant mesh four times). Not thread-safe; owned by whoever builds a scene.
class MeshLibrary {
 public:
  std::shared_ptr<const TriangleMesh> load(const std::filesystem::path& path);

 private:
  std::map<std::filesystem::path, std::shared_ptr<const TriangleMesh>> meshes_;
};

}  // namespace fruitcover::scene
