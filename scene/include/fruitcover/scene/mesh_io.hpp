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
/// assimp writes every file of the export (e.g. .obj + .mtl) into memory; each is then written
/// atomically (core::writeFileAtomic: every write, the fsync and the close checked), the side
/// files before the mesh that names them, so a full disk is an error, never a cut file.
void exportMesh(const TriangleMesh& mesh, const std::filesystem::path& path);

/// Throws InputError naming `path` when exportMesh could not write there: an unsupported
/// extension, or the file (or an OBJ's .mtl, a glTF's .bin beside it) not writable — a folder,
/// a device, a FIFO. Checked before the work.
void requireWritableMesh(const std::filesystem::path& path);

/// Loads each mesh file once and shares it between the scene's instances (one world has the same
/// plant mesh four times). Not thread-safe; owned by whoever builds a scene.
class MeshLibrary {
 public:
  std::shared_ptr<const TriangleMesh> load(const std::filesystem::path& path);

 private:
  std::map<std::filesystem::path, std::shared_ptr<const TriangleMesh>> meshes_;
};

}  // namespace fruitcover::scene
