// Meshes through assimp (scene::loadMesh): the first byte picks the format, the rest is the file.
#include "fuzz_support.hpp"
#include "fruitcover/scene/mesh_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const kExtensions[] = {".dae", ".obj", ".ply", ".stl"};
  const std::string name = std::string("mesh") + kExtensions[data[0] % 4];
  return fruitcover::fuzz::run(data + 1, size - 1, [&](std::string_view bytes) {
    const auto mesh = fruitcover::scene::loadMesh(fruitcover::fuzz::writeScratch(name, bytes));
    (void)mesh.triangleCount();
  });
}
