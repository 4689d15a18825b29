#pragma once
/// @file
/// RGBA textures read with stb_image (it reads the shared TGAs, which OpenCV cannot).

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

namespace fruitcover::scene {

/// An 8-bit RGBA image with bilinear, wrapping lookup in texture coordinates.
struct Texture {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;  ///< row-major, top row first, 4 bytes per texel

  /// Colour (RGBA in [0, 1]) at texture coordinates (u, v); v = 0 is the bottom row, as in
  /// Collada/OpenGL. Coordinates wrap (GL_REPEAT).
  Eigen::Vector4f sample(float u, float v) const;
  /// Mean RGB in [0, 1] over all texels.
  Eigen::Vector3f meanRgb() const;
};

/// Reads an image file (TGA, PNG, JPEG, BMP...) as RGBA; throws InputError naming the file.
std::shared_ptr<const Texture> loadTexture(const std::filesystem::path& path);

}  // namespace fruitcover::scene
