#include "fruitcover/perception/scan_builder.hpp"

#include "fruitcover/core/error.hpp"

#include <fmt/format.h>

#include <array>
#include <chrono>
#include <cmath>
#include <unordered_map>

namespace fruitcover::perception {

namespace {

struct VoxelAccumulator {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::uint32_t count = 0;
  bool roi = false;
  // Segment votes of the voxel's fruit pixels: a voxel meets at most a few segments (it is one
  // map voxel seen from one camera), so three slots suffice; later ones are ignored.
  std::array<std::uint16_t, 3> segments{};
  std::array<std::uint32_t, 3> votes{};

  void vote(std::uint16_t segment) {
    for (std::size_t i = 0; i < segments.size(); ++i) {
      if (votes[i] == 0) segments[i] = segment;
      if (segments[i] == segment) {
        ++votes[i];
        return;
      }
    }
  }
  std::uint16_t segment() const {
    std::size_t best = 0;
    for (std::size_t i = 1; i < segments.size(); ++i) {
      if (votes[i] > votes[best]) best = i;
    }
    return votes[best] > 0 ? segments[best] : 0;
  }
};

std::uint64_t packVoxel(const Eigen::Vector3f& p, double inv_size) {
  // 21 bits per axis around the origin: ±10 km at 1 cm, far beyond any scene here.
  const auto axis = [inv_size](float x) {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(x * inv_size)) + (1LL << 20)) & 0x1FFFFFULL;
  };
  return axis(p.x()) | (axis(p.y()) << 21U) | (axis(p.z()) << 42U);
}

}  // namespace

LabelledScan makeScan(const sensor::RgbdFrame& frame, const cv::Mat& roi_mask, double voxel_size, ScanStats* stats) {
  return makeScan(frame, roi_mask, cv::Mat(), voxel_size, stats);
}

LabelledScan makeScan(const sensor::RgbdFrame& frame, const cv::Mat& roi_mask, const cv::Mat& segments,
                      double voxel_size, ScanStats* stats) {
  const sensor::CameraIntrinsics& k = frame.intrinsics;
  if (!isValidPose(frame.camera_pose, 1e-5)) {
    throw InputError("scan: the camera pose is not a rigid transform (non-finite or non-unit rotation)");
  }
  if (frame.depth.empty()) {
    if (stats != nullptr) {
      *stats = ScanStats{};
    }
    return LabelledScan{frame.camera_pose.translation(), {}, {}, {}};
  }
  if (frame.depth.type() != CV_32FC1 || frame.depth.cols != k.width || frame.depth.rows != k.height) {
    throw InputError(fmt::format("scan: depth must be a {}×{} CV_32FC1 image", k.width, k.height));
  }
  if (!roi_mask.empty() && (roi_mask.type() != CV_8UC1 || roi_mask.size() != frame.depth.size())) {
    throw InputError("scan: the ROI mask must be CV_8UC1 of the depth image's size");
  }
  if (!segments.empty() && (segments.type() != CV_16UC1 || segments.size() != frame.depth.size())) {
    throw InputError("scan: the fruit segments must be CV_16UC1 of the depth image's size");
  }
  const bool segmented = !segments.empty();
  if (!(voxel_size >= 0.0) || !std::isfinite(voxel_size)) {
    throw InputError(fmt::format("scan: voxel size must be ≥ 0, got {}", voxel_size));
  }
  const Eigen::Matrix3f rotation = frame.camera_pose.linear().cast<float>();
  const Eigen::Vector3f translation = frame.camera_pose.translation().cast<float>();
  LabelledScan cloud;
  cloud.origin = frame.camera_pose.translation();
  ScanStats local;
  std::unordered_map<std::uint64_t, std::uint32_t> voxel_index;
  std::vector<VoxelAccumulator> voxels;
  const double inv_size = voxel_size > 0.0 ? 1.0 / voxel_size : 0.0;
  for (int v = 0; v < k.height; ++v) {
    const float* depth_row = frame.depth.ptr<float>(v);
    const std::uint8_t* mask_row = roi_mask.empty() ? nullptr : roi_mask.ptr<std::uint8_t>(v);
    const std::uint16_t* segment_row = segmented ? segments.ptr<std::uint16_t>(v) : nullptr;
    for (int u = 0; u < k.width; ++u) {
      const float d = depth_row[u];
      if (!std::isfinite(d) || d < static_cast<float>(k.min_depth) || d > static_cast<float>(k.max_depth)) {
        ++local.invalid_pixels;
        continue;
      }
      ++local.valid_pixels;
      const Eigen::Vector3f body = d * k.rayDirection(u, v).cast<float>();
      const Eigen::Vector3f world = rotation * body + translation;
      const bool is_roi = mask_row != nullptr && mask_row[u] != 0;
      const std::uint16_t segment = is_roi && segmented ? segment_row[u] : 0;
      if (voxel_size <= 0.0) {
        cloud.points.push_back(world);
        cloud.roi.push_back(is_roi ? 1 : 0);
        if (segmented) cloud.segment.push_back(segment);
        continue;
      }
      const auto [it, inserted] = voxel_index.emplace(packVoxel(world, inv_size), static_cast<std::uint32_t>(voxels.size()));
      if (inserted) {
        voxels.emplace_back();
      }
      VoxelAccumulator& acc = voxels[it->second];
      acc.sum += world.cast<double>();
      ++acc.count;
      acc.roi = acc.roi || is_roi;
      if (segment != 0) acc.vote(segment);
    }
  }
  if (voxel_size > 0.0) {
    cloud.points.reserve(voxels.size());
    cloud.roi.reserve(voxels.size());
    for (const VoxelAccumulator& acc : voxels) {
      cloud.points.push_back((acc.sum / acc.count).cast<float>());
      cloud.roi.push_back(acc.roi ? 1 : 0);
      if (segmented) cloud.segment.push_back(acc.segment());
    }
  }
  if (stats != nullptr) {
    *stats = local;
  }
  return cloud;
}

ScanBuilder::ScanBuilder(RoiDetectorParams detector, double voxel_size, SegmentationParams segmentation)
    : detector_(std::move(detector)), voxel_size_(voxel_size), segmentation_(segmentation) {}

LabelledScan ScanBuilder::build(const sensor::RgbdFrame& frame, ScanStats* stats) const {
  const auto start = std::chrono::steady_clock::now();
  const cv::Mat mask = detector_.mask(frame.color);
  const double detection_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  LabelledScan scan = !segmentation_.enabled || mask.empty() || frame.depth.empty()
                          ? makeScan(frame, mask, voxel_size_, stats)
                          : makeScan(frame, mask, segmentFruit(mask, frame.depth, segmentation_), voxel_size_, stats);
  if (stats != nullptr) stats->detection_ms = detection_ms;
  return scan;
}

}  // namespace fruitcover::perception
