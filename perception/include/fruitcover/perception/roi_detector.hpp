#pragma once
/// @file
/// Colour-threshold detection of red fruit in camera images (REFERENCE §4 and §6).

#include "fruitcover/core/parameters.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace fruitcover::perception {

/// Thresholds in HSV. Hue is in degrees and may start below 0 to wrap around red
/// (e.g. −28°…+49°); saturation and value are 0–255.
struct RoiDetectorParams {
  double hue_min_deg = -28.0;
  double hue_max_deg = 49.0;
  int saturation_min = 30;
  int value_min = 30;
  int blur_kernel = 0;     ///< box blur before thresholding (odd size; 0 = none)
  int opening_kernel = 0;  ///< morphological opening after thresholding (odd size; 0 = none)
  double min_blob_area = 0.0;  ///< contours smaller than this (px²) are not reported

  /// The global planner's detector (the authors' code): hue −28°…+49°, S, V ≥ 30.
  static RoiDetectorParams globalPlanner() { return {}; }
  /// The original 3D Move to See detector: OpenCV hue 0–12 or 168–180 (0–24°, 336–360°),
  /// S ≥ 120, V ≥ 50, 5×5 blur, opening.
  static RoiDetectorParams moveToSee();
  /// Red only (docs/perception.md): hue −28°…+42°, S ≥ 150, V ≥ 30. The shared red textures lie
  /// at hue 2°…45° (99 % ≤ 41°) with S ≥ 184 for 99 % of their texels; the stem texture starts at
  /// 44° (99 % ≥ 66°, S 117–166); yellow fruit (VG07frt0) is centred at 56°.
  static RoiDetectorParams redOnly();
  /// Throws InputError naming `what` for out-of-range values or even kernel sizes.
  void validate(const std::string& what) const;

  template <class Archive>
  void serialize(Archive& a) {
    a.visit("hue_min_deg", hue_min_deg, "lower hue bound (degrees; below 0 wraps around red)", Range{-180.0, 360.0});
    a.visit("hue_max_deg", hue_max_deg, "upper hue bound (degrees)", Range{-180.0, 360.0});
    a.visit("saturation_min", saturation_min, "minimum saturation (0-255)", Range{0, 255});
    a.visit("value_min", value_min, "minimum value (brightness, 0-255)", Range{0, 255});
    a.visit("blur_kernel", blur_kernel, "box blur before thresholding (odd size, 0 = none)", Range{0, 51});
    a.visit("opening_kernel", opening_kernel, "morphological opening after thresholding (odd size, 0 = none)", Range{0, 51});
    a.visit("min_blob_area", min_blob_area, "contours smaller than this are not reported (px²)", Range{0.0, 1e7});
  }
};

/// One connected region of fruit pixels: its outer contour, area and centre.
struct Blob {
  std::vector<cv::Point> contour;
  double area = 0.0;                      ///< contour area in px²
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< centroid of the contour (px)
  cv::Rect box;
};

/// The mask and the blobs of one image, blobs sorted by decreasing area.
struct RoiDetection {
  cv::Mat mask;  ///< CV_8UC1, 255 = fruit
  std::vector<Blob> blobs;
};

/// Finds red fruit pixels by an HSV threshold. Stateless and thread-safe.
class RoiDetector {
 public:
  explicit RoiDetector(RoiDetectorParams params = RoiDetectorParams::globalPlanner());

  /// The fruit mask of an 8-bit BGR image.
  cv::Mat mask(const cv::Mat& bgr) const;
  /// Mask and external contours with their areas and centres.
  RoiDetection detect(const cv::Mat& bgr) const;
  const RoiDetectorParams& params() const { return params_; }

 private:
  RoiDetectorParams params_;
};

/// Per-pixel agreement of a detection mask with the truth (e.g. a rendered label image's fruit
/// pixels): what detection quality is measured in.
struct PixelScore {
  std::int64_t true_positives = 0;   ///< fruit pixels detected
  std::int64_t false_positives = 0;  ///< other pixels detected
  std::int64_t false_negatives = 0;  ///< fruit pixels missed

  /// Detected pixels that are fruit (1 when nothing was detected).
  double precision() const;
  /// Fruit pixels that were detected (1 when there was no fruit).
  double recall() const;
  PixelScore& operator+=(const PixelScore& other);
};

/// Compares two CV_8UC1 masks of one size (non-zero = fruit); throws InputError otherwise.
PixelScore scorePixels(const cv::Mat& detected, const cv::Mat& truth);

}  // namespace fruitcover::perception
