// A model folder's model.config (which SDF file a model:// include reads), through a world that
// includes the model.
#include "fuzz_support.hpp"
#include "fruitcover/scene/scenarios.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using fruitcover::fuzz::writeScratch;
  static const bool files = [] {
    writeScratch("w.world", "<sdf version='1.6'><world name='w'><include><uri>model://m</uri></include></world></sdf>");
    writeScratch("models/m/model.sdf", "<sdf version='1.6'><model name='m'><link name='l'><visual name='v'><geometry>"
                                       "<sphere><radius>0.1</radius></sphere></geometry></visual></link></model></sdf>");
    return true;
  }();
  (void)files;
  return fruitcover::fuzz::run(data, size, [](std::string_view bytes) {
    writeScratch("models/m/model.config", bytes);
    fruitcover::scene::SceneRequest request;
    request.file = fruitcover::fuzz::scratch() / "w.world";
    request.model_path = {fruitcover::fuzz::scratch() / "models"};
    fruitcover::scene::MeshLibrary meshes;
    (void)fruitcover::scene::loadScene(request, meshes);
  });
}
