#include "fruitcover/core/text.hpp"

#include "fruitcover/core/error.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <sstream>

namespace fruitcover {

ParsedNumbers parseFiniteNumbers(std::string_view text) {
  ParsedNumbers result;
  std::istringstream stream{std::string(text)};
  std::string token;
  while (stream >> token) {
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0' || !std::isfinite(v)) {
      result.bad_token = token;
      return result;
    }
    result.values.push_back(v);
  }
  return result;
}

Pose parseLookAt(std::string_view text, const std::string& what) {
  const ParsedNumbers parsed = parseFiniteNumbers(text);
  if (parsed.bad_token) {
    throw InputError(fmt::format("{} '{}': '{}' is not a finite number", what, text, *parsed.bad_token));
  }
  const std::vector<double>& values = parsed.values;
  if (values.size() != 6) {
    throw InputError(fmt::format("{} '{}': expected 6 numbers \"ex ey ez tx ty tz\" (eye, then target), got {}", what,
                                 text, values.size()));
  }
  for (const double v : values) {
    if (std::abs(v) > kMaxWorldCoordinate) {
      throw InputError(fmt::format("{} '{}': {} is outside the world (coordinates within ±{} m)", what, text, v,
                                   kMaxWorldCoordinate));
    }
  }
  const Vec3 eye(values[0], values[1], values[2]);
  const Vec3 target(values[3], values[4], values[5]);
  if ((target - eye).norm() < 1e-6) {
    throw InputError(fmt::format("{} '{}': eye and target must differ", what, text));
  }
  return lookAtPose(eye, target);
}

std::vector<Pose> parseViews(std::string_view text, const std::string& source) {
  std::vector<Pose> views;
  std::size_t begin = 0;
  for (int number = 1; begin <= text.size(); ++number) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(begin, end - begin);
    begin = end + 1;
    const std::size_t start = line.find_first_not_of(" \t\r");
    if (start == std::string_view::npos || line[start] == '#') {
      continue;
    }
    views.push_back(parseLookAt(line, fmt::format("{}:{}", source, number)));
  }
  if (views.empty()) {
    throw InputError(fmt::format("{}: no views (expected lines \"ex ey ez tx ty tz\")", source));
  }
  return views;
}

std::string htmlEscape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// Hand-written: none of the chosen libraries exposes a base64 encoder (OpenCV's is internal to its
// persistence code), and the RFC's table is a few lines.
std::string base64(std::string_view bytes) {
  static constexpr std::string_view kTable = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const auto byte = [&](std::size_t k) { return k < bytes.size() ? static_cast<unsigned char>(bytes[k]) : 0U; };
    const unsigned v = (byte(i) << 16U) | (byte(i + 1) << 8U) | byte(i + 2);
    out += kTable[(v >> 18U) & 63U];
    out += kTable[(v >> 12U) & 63U];
    out += i + 1 < bytes.size() ? kTable[(v >> 6U) & 63U] : '=';
    out += i + 2 < bytes.size() ? kTable[v & 63U] : '=';
  }
  return out;
}

bool isValidUtf8(std::string_view text) {
  std::size_t i = 0;
  while (i < text.size()) {
    const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
    const unsigned char lead = byte(i);
    std::size_t length = 0;
    std::uint32_t code = 0;
    if (lead < 0x80U) {
      ++i;
      continue;
    } else if ((lead & 0xE0U) == 0xC0U) {
      length = 2;
      code = lead & 0x1FU;
    } else if ((lead & 0xF0U) == 0xE0U) {
      length = 3;
      code = lead & 0x0FU;
    } else if ((lead & 0xF8U) == 0xF0U) {
      length = 4;
      code = lead & 0x07U;
    } else {
      return false;  // a continuation byte or 0xF8..0xFF where a character starts
    }
    if (i + length > text.size()) return false;
    for (std::size_t k = 1; k < length; ++k) {
      if ((byte(i + k) & 0xC0U) != 0x80U) return false;
      code = (code << 6U) | (byte(i + k) & 0x3FU);
    }
    const std::uint32_t smallest = length == 2 ? 0x80U : length == 3 ? 0x800U : 0x10000U;
    if (code < smallest || code > 0x10FFFFU || (code >= 0xD800U && code <= 0xDFFFU)) return false;
    i += length;
  }
  return true;
}

}  // namespace fruitcover
