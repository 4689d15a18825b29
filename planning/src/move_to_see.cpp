#include "fruitcover/planning/move_to_see.hpp"

#include "fruitcover/core/error.hpp"
#include "fruitcover/planning/viewpoint.hpp"

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace fruitcover::planning {
namespace {

constexpr std::array<int, 8> kOuter = {0, 1, 2, 3, 5, 6, 7, 8};

// The depth under the target's centre; when that pixel has no return, the median depth of the
// target's own pixels (its contour's inside).
std::optional<double> targetDepth(const sensor::RgbdFrame& frame, const perception::Blob& blob) {
  const int u = static_cast<int>(std::lround(blob.center.x()));
  const int v = static_cast<int>(std::lround(blob.center.y()));
  if (u >= 0 && v >= 0 && u < frame.depth.cols && v < frame.depth.rows) {
    const float d = frame.depth.at<float>(v, u);
    if (std::isfinite(d) && d > 0.0f) {
      return d;
    }
  }
  cv::Mat inside = cv::Mat::zeros(frame.depth.size(), CV_8UC1);
  cv::drawContours(inside, std::vector<std::vector<cv::Point>>{blob.contour}, 0, cv::Scalar(255), cv::FILLED);
  std::vector<float> depths;
  for (int y = blob.box.y; y < blob.box.y + blob.box.height; ++y) {
    for (int x = blob.box.x; x < blob.box.x + blob.box.width; ++x) {
      if (y >= 0 && x >= 0 && y < inside.rows && x < inside.cols && inside.at<std::uint8_t>(y, x) != 0) {
        const float d = frame.depth.at<float>(y, x);
        if (std::isfinite(d) && d > 0.0f) {
          depths.push_back(d);
        }
      }
    }
  }
  if (depths.empty()) {
    return std::nullopt;
  }
  std::nth_element(depths.begin(), depths.begin() + static_cast<std::ptrdiff_t>(depths.size() / 2), depths.end());
  return depths[depths.size() / 2];
}

}  // namespace

DeltaNormalisation parseDeltaNormalisation(const std::string& text, const std::string& what) {
  return enumFromString<DeltaNormalisation>(text, what);
}
std::string toString(DeltaNormalisation normalisation) { return enumToString(normalisation); }

TargetMatching parseTargetMatching(const std::string& text, const std::string& what) {
  return enumFromString<TargetMatching>(text, what);
}
std::string toString(TargetMatching matching) { return enumToString(matching); }

StepMode parseStepMode(const std::string& text, const std::string& what) { return enumFromString<StepMode>(text, what); }
std::string toString(StepMode mode) { return enumToString(mode); }

Vec3 leastSquaresGradient(const Eigen::Matrix<double, 8, 3>& directions, const Eigen::Matrix<double, 8, 1>& delta_f) {
  const Eigen::Matrix3d normal = directions.transpose() * directions;
  return normal.ldlt().solve(directions.transpose() * delta_f);
}

double weightedDelta(const Eigen::Matrix<double, 8, 3>& directions, const Vec3& gradient,
                     const Eigen::Matrix<double, 8, 1>& delta_f) {
  const Eigen::Matrix<double, 8, 1> weights = directions * gradient;
  return weights.dot(delta_f);
}

Eigen::Matrix<double, 8, 3> outerDirections(const sensor::CameraArray& layout) {
  Eigen::Matrix<double, 8, 3> v;
  for (std::size_t i = 0; i < kOuter.size(); ++i) {
    v.row(static_cast<Eigen::Index>(i)) = layout.direction(kOuter[i]).transpose();
  }
  return v;
}

MoveToSeeEstimate estimateMoveToSee(const sensor::ArrayImages& images, const sensor::RgbdFrame* depth,
                                    const sensor::CameraArray& layout, const MoveToSeeParams& params) {
  MoveToSeeEstimate e;
  const perception::RoiDetector detector(params.detector);
  const perception::RoiDetection centre = detector.detect(images.color[sensor::kArrayCenter]);
  if (centre.blobs.empty() || !(centre.blobs.front().area > 0.0)) {
    e.reason = "no target in the centre image";
    return e;
  }
  const perception::Blob& target = centre.blobs.front();  // largest contour
  const double image_area = static_cast<double>(images.color[sensor::kArrayCenter].total());
  e.has_target = true;
  e.target_pixel = target.center;
  e.objectives[sensor::kArrayCenter] = target.area / image_area;
  if (depth != nullptr) {
    if (const std::optional<double> d = targetDepth(*depth, target)) {
      e.target_point = depth->camera_pose * (*d * depth->intrinsics.rayDirection(target.center.x(), target.center.y()));
    }
  }
  const double gate = std::hypot(static_cast<double>(target.box.width), static_cast<double>(target.box.height));
  for (const int i : kOuter) {
    const auto camera = static_cast<std::size_t>(i);
    Eigen::Vector2d expected = target.center;
    if (params.matching == TargetMatching::Parallax && e.target_point && depth != nullptr) {
      const Vec3 in_camera = images.poses[camera].inverse() * *e.target_point;
      if (in_camera.x() > 1e-3) expected = depth->intrinsics.project(in_camera);
    }
    e.expected_pixels[camera] = expected;
    const perception::RoiDetection d = detector.detect(images.color[camera]);
    const perception::Blob* match = nullptr;
    double best = std::numeric_limits<double>::infinity();
    for (const perception::Blob& b : d.blobs) {
      // Parallax matching skips contours below the minimum before choosing the nearest: a speck
      // beside the target must not hide the target itself.
      if (params.matching == TargetMatching::Parallax && b.area < params.min_contour_area) continue;
      const double distance = (b.center - expected).norm();
      if (distance < best) {
        best = distance;
        match = &b;
      }
    }
    const bool close_enough = params.matching == TargetMatching::NearestCentre || best <= gate;
    e.objectives[camera] = match != nullptr && close_enough && match->area >= params.min_contour_area ? match->area / image_area : 0.0;
  }
  e.expected_pixels[sensor::kArrayCenter] = target.center;
  const double fc = e.objectives[sensor::kArrayCenter];
  for (std::size_t k = 0; k < kOuter.size(); ++k) {
    const double diff = e.objectives[static_cast<std::size_t>(kOuter[k])] - fc;
    e.delta_f[static_cast<Eigen::Index>(k)] = params.normalisation == DeltaNormalisation::RelativeToCentre ? diff / fc : diff;
  }
  const Eigen::Matrix<double, 8, 3> v = outerDirections(layout);
  e.gradient = leastSquaresGradient(v, e.delta_f);
  e.delta = weightedDelta(v, e.gradient, e.delta_f);
  e.gradient_world = images.poses[sensor::kArrayCenter].linear() * e.gradient;
  return e;
}

Pose moveToSeeStep(const Pose& camera, const MoveToSeeEstimate& estimate, double step_length, StepMode mode,
                   double max_turn) {
  if (!estimate.has_target || estimate.gradient_world.norm() < 1e-12) {
    return camera;
  }
  const Vec3 eye = camera.translation();
  Vec3 next = eye + step_length * estimate.gradient_world.normalized();
  if (mode == StepMode::Orbit) {
    const Vec3 sight = estimate.target_point ? Vec3(*estimate.target_point - eye) : Vec3(camera.linear().col(0));
    const double distance = sight.norm();
    const Vec3 axis = sight / std::max(distance, 1e-9);
    const Vec3 across = estimate.gradient_world - estimate.gradient_world.dot(axis) * axis;
    if (across.norm() < 1e-9 * estimate.gradient_world.norm()) {
      return camera;  // the gradient lies along the line of sight: nothing to go around
    }
    next = eye + step_length * across.normalized();
    if (estimate.target_point && distance > 1e-6) {
      // On the sphere around the target through the camera: an arc of about the step length.
      next = *estimate.target_point + distance * (next - *estimate.target_point).normalized();
    }
  }
  if (estimate.target_point && (*estimate.target_point - next).norm() > 1e-6) {
    Pose view = uprightView(next, *estimate.target_point);
    const Eigen::Quaterniond from(camera.linear());
    const Eigen::Quaterniond onto(view.linear());
    const double turn = from.angularDistance(onto);
    if (turn > max_turn) view.linear() = from.slerp(max_turn / turn, onto).toRotationMatrix();
    return view;
  }
  Pose moved = camera;
  moved.translation() = next;
  return moved;
}

}  // namespace fruitcover::planning
