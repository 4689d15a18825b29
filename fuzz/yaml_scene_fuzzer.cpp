// fruitcover YAML scenes (scene::loadScene on a .yaml file), generated plants included.
#include "fuzz_support.hpp"
#include "fruitcover/scene/scenarios.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fruitcover::fuzz::run(data, size, [](std::string_view bytes) {
    fruitcover::scene::SceneRequest request;
    request.file = fruitcover::fuzz::writeScratch("scene.yaml", bytes);
    fruitcover::scene::MeshLibrary meshes;
    (void)fruitcover::scene::loadScene(request, meshes);
  });
}
