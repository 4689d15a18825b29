// Plant generator parameter files (scene::PlantParams), then the plant they describe.
#include "fuzz_support.hpp"
#include "fruitcover/core/yaml_fields.hpp"
#include "fruitcover/scene/plant_generator.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fruitcover::fuzz::run(data, size, [](std::string_view bytes) {
    const fruitcover::YamlField doc = fruitcover::YamlField::fromString(std::string(bytes), "plant.yaml");
    if (doc.node().IsNull()) return;
    const fruitcover::scene::PlantParams params = fruitcover::scene::PlantParams::fromYaml(doc);
    (void)fruitcover::scene::generatePlant(params, 1).triangleCount();
  });
}
