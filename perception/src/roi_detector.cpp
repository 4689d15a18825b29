#include "fruitcover/perception/roi_detector.hpp"

#include "fruitcover/core/error.hpp"

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace fruitcover::perception {

RoiDetectorParams RoiDetectorParams::moveToSee() {
  RoiDetectorParams p;
  p.hue_min_deg = -24.0;
  p.hue_max_deg = 24.0;
  p.saturation_min = 120;
  p.value_min = 50;
  p.blur_kernel = 5;
  p.opening_kernel = 5;
  return p;
}

RoiDetectorParams RoiDetectorParams::redOnly() {
  RoiDetectorParams p;
  p.hue_max_deg = 42.0;
  p.saturation_min = 150;
  return p;
}

void RoiDetectorParams::validate(const std::string& what) const {
  if (!(hue_min_deg >= -180.0 && hue_max_deg <= 360.0 && hue_min_deg <= hue_max_deg &&
        hue_max_deg - hue_min_deg <= 360.0)) {
    throw InputError(fmt::format("{}: hue range [{}, {}] must satisfy −180 ≤ min ≤ max ≤ 360 and span ≤ 360°", what,
                                 hue_min_deg, hue_max_deg));
  }
  if (saturation_min < 0 || saturation_min > 255 || value_min < 0 || value_min > 255) {
    throw InputError(fmt::format("{}: saturation and value minima must be within 0..255", what));
  }
  for (const int k : {blur_kernel, opening_kernel}) {
    if (k < 0 || (k > 0 && k % 2 == 0) || k > 51) {
      throw InputError(fmt::format("{}: kernel sizes must be 0 or odd up to 51, got {}", what, k));
    }
  }
  if (!(min_blob_area >= 0.0)) {
    throw InputError(fmt::format("{}: min_blob_area must be ≥ 0", what));
  }
}

RoiDetector::RoiDetector(RoiDetectorParams params) : params_(params) { params_.validate("ROI detector"); }

cv::Mat RoiDetector::mask(const cv::Mat& bgr) const {
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    throw InputError("ROI detector: expected a non-empty 8-bit BGR image");
  }
  // Blurred into a new image: `source = bgr` first would make cv::blur write into the caller's
  // pixels (the two headers share one buffer), and an image seen twice would be blurred twice.
  cv::Mat source;
  if (params_.blur_kernel > 0) {
    cv::blur(bgr, source, cv::Size(params_.blur_kernel, params_.blur_kernel));
  } else {
    source = bgr;
  }
  cv::Mat hsv;
  cv::cvtColor(source, hsv, cv::COLOR_BGR2HSV);  // OpenCV hue is degrees / 2, 0..179
  const auto to_cv = [](double deg) { return deg / 2.0; };
  // Split a wrapped hue interval into at most two ranges within [0, 180).
  const double lo = to_cv(params_.hue_min_deg);
  const double hi = to_cv(params_.hue_max_deg);
  std::vector<std::pair<double, double>> ranges;
  if (hi - lo >= 180.0) {
    ranges.emplace_back(0.0, 180.0);
  } else if (lo < 0.0) {
    ranges.emplace_back(0.0, hi);
    ranges.emplace_back(180.0 + lo, 180.0);
  } else if (hi >= 180.0) {
    ranges.emplace_back(lo, 180.0);
    ranges.emplace_back(0.0, hi - 180.0);
  } else {
    ranges.emplace_back(lo, hi);
  }
  cv::Mat result = cv::Mat::zeros(bgr.size(), CV_8UC1);
  for (const auto& [a, b] : ranges) {
    cv::Mat part;
    cv::inRange(hsv, cv::Scalar(std::ceil(a), params_.saturation_min, params_.value_min),
                cv::Scalar(std::min(179.0, std::floor(b)), 255, 255), part);
    result |= part;
  }
  if (params_.opening_kernel > 0) {
    const cv::Mat kernel =
        cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(params_.opening_kernel, params_.opening_kernel));
    cv::morphologyEx(result, result, cv::MORPH_OPEN, kernel);
  }
  return result;
}

RoiDetection RoiDetector::detect(const cv::Mat& bgr) const {
  RoiDetection detection;
  detection.mask = mask(bgr);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(detection.mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  for (auto& contour : contours) {
    Blob blob;
    blob.area = cv::contourArea(contour);
    if (blob.area < params_.min_blob_area) {
      continue;
    }
    const cv::Moments m = cv::moments(contour);
    blob.center = m.m00 > 0 ? Eigen::Vector2d(m.m10 / m.m00, m.m01 / m.m00)
                            : Eigen::Vector2d(contour[0].x, contour[0].y);
    blob.box = cv::boundingRect(contour);
    blob.contour = std::move(contour);
    detection.blobs.push_back(std::move(blob));
  }
  std::stable_sort(detection.blobs.begin(), detection.blobs.end(),
                   [](const Blob& a, const Blob& b) { return a.area > b.area; });
  return detection;
}

double PixelScore::precision() const {
  const std::int64_t detected = true_positives + false_positives;
  return detected > 0 ? static_cast<double>(true_positives) / static_cast<double>(detected) : 1.0;
}

double PixelScore::recall() const {
  const std::int64_t fruit = true_positives + false_negatives;
  return fruit > 0 ? static_cast<double>(true_positives) / static_cast<double>(fruit) : 1.0;
}

PixelScore& PixelScore::operator+=(const PixelScore& other) {
  true_positives += other.true_positives;
  false_positives += other.false_positives;
  false_negatives += other.false_negatives;
  return *this;
}

PixelScore scorePixels(const cv::Mat& detected, const cv::Mat& truth) {
  if (detected.type() != CV_8UC1 || truth.type() != CV_8UC1 || detected.size() != truth.size()) {
    throw InputError("scorePixels: expected two single-channel 8-bit masks of one size");
  }
  PixelScore score;
  for (int y = 0; y < detected.rows; ++y) {
    const std::uint8_t* d = detected.ptr<std::uint8_t>(y);
    const std::uint8_t* t = truth.ptr<std::uint8_t>(y);
    for (int x = 0; x < detected.cols; ++x) {
      const bool is_detected = d[x] != 0;
      const bool is_fruit = t[x] != 0;
      score.true_positives += is_detected && is_fruit ? 1 : 0;
      score.false_positives += is_detected && !is_fruit ? 1 : 0;
      score.false_negatives += !is_detected && is_fruit ? 1 : 0;
    }
  }
  return score;
}

}  // namespace fruitcover::perception
