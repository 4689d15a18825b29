#pragma once
/// @file
/// RGBA textures read with stb_image (it reads the shared TGAs, which OpenCV cannot).

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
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

/// The largest texture accepted, per side and in texels (8192 × 8192: 256 MB as RGBA).
inline constexpr int kMaxTextureSide = 16384;
inline constexpr long long kMaxTextureTexels = 8192LL * 8192LL;

/// Reads an image file (TGA, PNG, JPEG, BMP...) as RGBA; throws InputError naming the file.
std::shared_ptr<const Texture> loadTexture(const std::filesystem::path& path);
/// Decodes image bytes; `source` names them in errors. Refuses sizes above the limits before
/// decoding (a 118-byte header must not allocate gigabytes) and files that end before their
/// pixels do (stb_image would fill the rest with zeros: a plant rendered black).
Texture decodeTexture(std::string_view bytes, const std::string& source);

}  // namespace fruitcover::scene
