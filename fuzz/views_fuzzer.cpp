// Views files of the map command (one "ex ey ez tx ty tz" per line) and --look-at values.
#include "fuzz_support.hpp"
#include "fruitcover/core/text.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fruitcover::fuzz::run(data, size, [](std::string_view bytes) {
    (void)fruitcover::parseViews(bytes, "views.txt").size();
  });
}
