#include "fruitcover/perception/fruit_segmentation.hpp"

#include "fruitcover/core/error.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

namespace fruitcover::perception {

cv::Mat segmentFruit(const cv::Mat& mask, const cv::Mat& depth, const SegmentationParams& params) {
  if (mask.type() != CV_8UC1 || depth.type() != CV_32FC1 || mask.size() != depth.size()) {
    throw InputError("segmentation: the fruit mask must be CV_8UC1 and the depth CV_32FC1 of the same size");
  }
  const int rows = mask.rows;
  const int cols = mask.cols;
  // Fruit pixels with a depth, minus both sides of every depth jump between 4-neighbours.
  cv::Mat core(mask.size(), CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < rows; ++v) {
    const std::uint8_t* m = mask.ptr<std::uint8_t>(v);
    const float* d = depth.ptr<float>(v);
    std::uint8_t* c = core.ptr<std::uint8_t>(v);
    for (int u = 0; u < cols; ++u) {
      c[u] = (m[u] != 0 && std::isfinite(d[u])) ? 1 : 0;
    }
  }
  const auto jump = [&](float a, float b) {
    return std::abs(a - b) > params.depth_jump + params.depth_jump_per_m * std::min(a, b);
  };
  cv::Mat edge(mask.size(), CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < rows; ++v) {
    const std::uint8_t* c = core.ptr<std::uint8_t>(v);
    const std::uint8_t* c_down = v + 1 < rows ? core.ptr<std::uint8_t>(v + 1) : nullptr;
    const float* d = depth.ptr<float>(v);
    const float* d_down = v + 1 < rows ? depth.ptr<float>(v + 1) : nullptr;
    std::uint8_t* e = edge.ptr<std::uint8_t>(v);
    std::uint8_t* e_down = v + 1 < rows ? edge.ptr<std::uint8_t>(v + 1) : nullptr;
    for (int u = 0; u < cols; ++u) {
      if (c[u] == 0) continue;
      if (u + 1 < cols && c[u + 1] != 0 && jump(d[u], d[u + 1])) {
        e[u] = 1;
        e[u + 1] = 1;
      }
      if (c_down != nullptr && c_down[u] != 0 && jump(d[u], d_down[u])) {
        e[u] = 1;
        e_down[u] = 1;
      }
    }
  }
  core.setTo(0, edge);
  cv::Mat components;
  cv::Mat stats;
  cv::Mat centroids;
  const int count = cv::connectedComponentsWithStats(core, components, stats, centroids, 4, CV_32S);
  // Renumber densely in row-major order of each segment's first pixel (whatever order the
  // labelling algorithm used), dropping the small ones.
  constexpr std::uint16_t kUnseen = 65535;
  std::vector<std::uint16_t> relabel(static_cast<std::size_t>(count), kUnseen);
  relabel[0] = 0;
  std::uint16_t next = 0;
  cv::Mat segments(mask.size(), CV_16UC1, cv::Scalar(0));
  for (int v = 0; v < rows; ++v) {
    const int* in = components.ptr<int>(v);
    std::uint16_t* out = segments.ptr<std::uint16_t>(v);
    for (int u = 0; u < cols; ++u) {
      std::uint16_t& id = relabel[static_cast<std::size_t>(in[u])];
      if (id == kUnseen) {
        const bool keep = stats.at<int>(in[u], cv::CC_STAT_AREA) >= params.min_pixels && next < kUnseen - 1;
        id = keep ? ++next : 0;
      }
      out[u] = id;
    }
  }
  return segments;
}

}  // namespace fruitcover::perception
