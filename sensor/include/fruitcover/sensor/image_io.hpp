#pragma once
/// @file
/// Writing rendered images as PNG, atomically.

#include <opencv2/core.hpp>

#include <filesystem>

namespace fruitcover::sensor {

/// 8-bit BGR or grey image as PNG.
void writeColorPng(const std::filesystem::path& path, const cv::Mat& bgr);
/// Depth in metres (CV_32FC1, NaN = no return) as a 16-bit PNG in millimetres, 0 = no return.
void writeDepthPng(const std::filesystem::path& path, const cv::Mat& depth_m);
/// 16-bit label image (fruit ids) as a 16-bit PNG.
void writeLabelPng(const std::filesystem::path& path, const cv::Mat& labels);
/// Reads a 16-bit millimetre depth PNG back into metres (NaN for 0).
cv::Mat readDepthPng(const std::filesystem::path& path);

}  // namespace fruitcover::sensor
