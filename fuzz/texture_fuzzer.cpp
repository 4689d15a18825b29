// Texture images (TGA, PNG, ...) through stb_image (scene::decodeTexture).
#include "fuzz_support.hpp"
#include "fruitcover/scene/texture.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fruitcover::fuzz::run(data, size, [](std::string_view bytes) {
    const fruitcover::scene::Texture texture = fruitcover::scene::decodeTexture(bytes, "fuzz.tga");
    (void)texture.meanRgb();
  });
}
