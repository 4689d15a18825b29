// Gazebo SDF worlds (scene::loadScene on a .world file), with a model folder beside it so that
// model:// includes, model.config and meshes resolve: model "box" (model.sdf, a box) and model
// "plant" (model.config naming plant.sdf, an OBJ mesh).
#include "fuzz_support.hpp"
#include "fruitcover/scene/scenarios.hpp"

namespace {

void writeModels() {
  using fruitcover::fuzz::writeScratch;
  writeScratch("models/box/model.sdf", "<sdf version='1.6'><model name='box'><link name='l'><visual name='v'><geometry>"
                                       "<box><size>0.1 0.1 0.1</size></box></geometry></visual></link></model></sdf>");
  writeScratch("models/plant/model.config", "<model><name>plant</name><sdf version='1.6'>plant.sdf</sdf></model>");
  writeScratch("models/plant/plant.sdf", "<sdf version='1.6'><model name='plant'><link name='l'><visual name='v'><geometry>"
                                         "<mesh><uri>model://plant/leaf.obj</uri></mesh></geometry></visual></link></model></sdf>");
  writeScratch("models/plant/leaf.obj", "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool models = (writeModels(), true);
  (void)models;
  return fruitcover::fuzz::run(data, size, [](std::string_view bytes) {
    fruitcover::scene::SceneRequest request;
    request.file = fruitcover::fuzz::writeScratch("fuzz.world", bytes);
    request.model_path = {fruitcover::fuzz::scratch() / "models"};
    fruitcover::scene::MeshLibrary meshes;
    const fruitcover::scene::Scene scene = fruitcover::scene::loadScene(request, meshes);
    (void)scene.triangleCount();
  });
}
