#include "fruitcover/scene/texture.hpp"

#include "fruitcover/core/error.hpp"

#include <fmt/format.h>
#include <stb/stb_image.h>

#include <cmath>

namespace fruitcover::scene {
namespace {

float wrap01(float t) { return t - std::floor(t); }

}  // namespace

Eigen::Vector4f Texture::sample(float u, float v) const {
  if (width <= 0 || height <= 0) {
    return Eigen::Vector4f::Ones();
  }
  // Texel centres sit at (i + 0.5) / width; row 0 of `rgba` is the top (v = 1).
  const float x = wrap01(u) * static_cast<float>(width) - 0.5f;
  const float y = (1.0f - wrap01(v)) * static_cast<float>(height) - 0.5f;
  const float fx = std::floor(x);
  const float fy = std::floor(y);
  const float ax = x - fx;
  const float ay = y - fy;
  const int i0 = ((static_cast<int>(fx) % width) + width) % width;
  const int j0 = ((static_cast<int>(fy) % height) + height) % height;
  const int i1 = (i0 + 1) % width;
  const int j1 = (j0 + 1) % height;
  const auto at = [this](int i, int j, int c) {
    return static_cast<float>(rgba[(static_cast<std::size_t>(j) * static_cast<std::size_t>(width) +
                                    static_cast<std::size_t>(i)) * 4 + static_cast<std::size_t>(c)]);
  };
  float out[4];
  for (int c = 0; c < 4; ++c) {
    out[c] = ((1 - ay) * ((1 - ax) * at(i0, j0, c) + ax * at(i1, j0, c)) +
              ay * ((1 - ax) * at(i0, j1, c) + ax * at(i1, j1, c))) / 255.0f;
  }
  return {out[0], out[1], out[2], out[3]};
}

Eigen::Vector3f Texture::meanRgb() const {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  const std::size_t n = rgba.size() / 4;
  for (std::size_t i = 0; i < n; ++i) {
    sum += Eigen::Vector3d(rgba[4 * i], rgba[4 * i + 1], rgba[4 * i + 2]);
  }
  return n == 0 ? Eigen::Vector3f::Zero() : Eigen::Vector3f((sum / (255.0 * static_cast<double>(n))).cast<float>());
}

std::shared_ptr<const Texture> loadTexture(const std::filesystem::path& path) {
  int width = 0;
  int height = 0;
  int channels = 0;
  stbi_uc* pixels = stbi_load(path.c_str(), &width, &height, &channels, 4);
  if (pixels == nullptr) {
    throw InputError(fmt::format("{}: cannot read texture: {}", path.string(), stbi_failure_reason()));
  }
  auto texture = std::make_shared<Texture>();
  texture->width = width;
  texture->height = height;
  texture->rgba.assign(pixels, pixels + static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4);
  stbi_image_free(pixels);
  return texture;
}

}  // namespace fruitcover::scene
