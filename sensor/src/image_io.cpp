#include "fruitcover/sensor/image_io.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>

namespace fruitcover::sensor {
namespace {

void writePng(const std::filesystem::path& path, const cv::Mat& image) {
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(".png", image, bytes)) {
    throw InputError(fmt::format("{}: cannot encode PNG", path.string()));
  }
  writeFileAtomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace

void writeColorPng(const std::filesystem::path& path, const cv::Mat& bgr) { writePng(path, bgr); }

void writeDepthPng(const std::filesystem::path& path, const cv::Mat& depth_m) {
  cv::Mat mm(depth_m.size(), CV_16UC1);
  for (int v = 0; v < depth_m.rows; ++v) {
    for (int u = 0; u < depth_m.cols; ++u) {
      const float d = depth_m.at<float>(v, u);
      mm.at<std::uint16_t>(v, u) =
          std::isfinite(d) && d > 0 ? static_cast<std::uint16_t>(std::min(65535L, std::lround(d * 1000.0f))) : 0;
    }
  }
  writePng(path, mm);
}

void writeLabelPng(const std::filesystem::path& path, const cv::Mat& labels) { writePng(path, labels); }

cv::Mat readDepthPng(const std::filesystem::path& path) {
  const cv::Mat mm = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (mm.empty() || mm.type() != CV_16UC1) {
    throw InputError(fmt::format("{}: expected a 16-bit single-channel PNG", path.string()));
  }
  cv::Mat depth(mm.size(), CV_32FC1);
  for (int v = 0; v < mm.rows; ++v) {
    for (int u = 0; u < mm.cols; ++u) {
      const std::uint16_t value = mm.at<std::uint16_t>(v, u);
      depth.at<float>(v, u) = value == 0 ? std::numeric_limits<float>::quiet_NaN() : value / 1000.0f;
    }
  }
  return depth;
}

}  // namespace fruitcover::sensor
