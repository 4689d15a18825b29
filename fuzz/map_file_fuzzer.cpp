// .ot and .bt map files (RoiOcTree::readBytes, what plan --map and every map reader use).
#include "fuzz_support.hpp"
#include "fruitcover/map/roi_octree.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fruitcover::fuzz::run(data, size, [](std::string_view bytes) {
    const auto tree = fruitcover::map::RoiOcTree::readBytes(bytes, "fuzz.ot");
    (void)tree->size();
  });
}
