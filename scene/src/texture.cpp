#include "fruitcover/scene/texture.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"

#include <fmt/format.h>
#include <stb/stb_image.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace fruitcover::scene {
namespace {

float wrap01(float t) { return t - std::floor(t); }

// i modulo size in [0, size). The texel lookups below ask for -1 … size - 1 but for rounding,
// so the integer division (most of a lookup's time) is left for the rest.
int wrapIndex(int i, int size) {
  if (i >= 0 && i < size) {
    return i;
  }
  if (i == -1) {
    return size - 1;
  }
  return ((i % size) + size) % size;
}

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
  const int i0 = wrapIndex(static_cast<int>(fx), width);
  const int j0 = wrapIndex(static_cast<int>(fy), height);
  const int i1 = i0 + 1 < width ? i0 + 1 : 0;
  const int j1 = j0 + 1 < height ? j0 + 1 : 0;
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

namespace {

// stb_image reads through these callbacks so that a read past the end of the bytes is noticed:
// stb_image itself answers it with zeros and decodes a truncated file as if it were whole.
struct ByteSource {
  std::string_view bytes;
  std::size_t pos = 0;
  bool read_past_end = false;
};

int readBytes(void* user, char* out, int size) {
  auto& source = *static_cast<ByteSource*>(user);
  const std::size_t n = std::min(static_cast<std::size_t>(std::max(size, 0)), source.bytes.size() - source.pos);
  if (n == 0 && size > 0) source.read_past_end = true;
  std::memcpy(out, source.bytes.data() + source.pos, n);
  source.pos += n;
  return static_cast<int>(n);
}

void skipBytes(void* user, int n) {
  auto& source = *static_cast<ByteSource*>(user);
  if (n < 0) {
    source.pos -= std::min(source.pos, static_cast<std::size_t>(-static_cast<long long>(n)));
  } else if (static_cast<std::size_t>(n) > source.bytes.size() - source.pos) {
    source.read_past_end = true;
    source.pos = source.bytes.size();
  } else {
    source.pos += static_cast<std::size_t>(n);
  }
}

int atEnd(void* user) {
  auto& source = *static_cast<ByteSource*>(user);
  return source.pos >= source.bytes.size() ? 1 : 0;
}

const stbi_io_callbacks kCallbacks{readBytes, skipBytes, atEnd};

}  // namespace

Texture decodeTexture(std::string_view bytes, const std::string& source) {
  int width = 0;
  int height = 0;
  int channels = 0;
  ByteSource info{bytes};
  if (stbi_info_from_callbacks(&kCallbacks, &info, &width, &height, &channels) == 0) {
    throw InputError(fmt::format("{}: cannot read texture: {}", source, stbi_failure_reason()));
  }
  if (width <= 0 || height <= 0 || width > kMaxTextureSide || height > kMaxTextureSide ||
      static_cast<long long>(width) * height > kMaxTextureTexels) {
    throw InputError(fmt::format("{}: texture of {}×{} texels is outside the limits (sides up to {}, {} texels)", source,
                                 width, height, kMaxTextureSide, kMaxTextureTexels));
  }
  ByteSource data{bytes};
  stbi_uc* pixels = stbi_load_from_callbacks(&kCallbacks, &data, &width, &height, &channels, 4);
  if (pixels == nullptr) {
    throw InputError(fmt::format("{}: cannot read texture: {}", source, stbi_failure_reason()));
  }
  Texture texture;
  texture.width = width;
  texture.height = height;
  texture.rgba.assign(pixels, pixels + static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4);
  stbi_image_free(pixels);
  if (data.read_past_end) {
    throw InputError(fmt::format("{}: truncated texture: the file ends before its {}×{} texels do", source, width, height));
  }
  return texture;
}

std::shared_ptr<const Texture> loadTexture(const std::filesystem::path& path) {
  return std::make_shared<const Texture>(decodeTexture(readFile(path), path.string()));
}

}  // namespace fruitcover::scene
