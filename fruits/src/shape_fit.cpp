#include "fruitcover/fruits/shape_fit.hpp"

#include <Eigen/Dense>
#include <unsupported/Eigen/LevenbergMarquardt>
#include <unsupported/Eigen/NumericalDiff>

#include <algorithm>
#include <cmath>
#include <vector>

namespace fruitcover::fruits {
namespace {

constexpr double kMinExponent = 0.1;
constexpr double kExponentSpan = 1.8;  // ε in (0.1, 1.9): beyond that the shape has cusps
// A centre this share of the mean semi-axis on the cameras' side of the points is a mirrored fit.
constexpr double kMirroredShare = 0.3;
constexpr double kFruitPoints = 150.0;  // surface voxels of a typical fruit seen all round (1 cm voxels)

double powAbs(double x, double p) { return std::pow(std::max(std::abs(x), 1e-12), p); }

// Barr's F in the shape's own frame.
double insideOutsideLocal(const Vec3& p, const Vec3& axes, double e1, double e2) {
  const double xy = powAbs(p.x() / axes.x(), 2.0 / e2) + powAbs(p.y() / axes.y(), 2.0 / e2);
  return std::pow(xy, e2 / e1) + powAbs(p.z() / axes.z(), 2.0 / e1);
}

double sigmoid(double t) { return 1.0 / (1.0 + std::exp(-t)); }
double logit(double s) { return std::log(s / (1.0 - s)); }

// Parameters: centre (3), log semi-axes (3), rotation vector (3), logit of the exponents (2).

Superellipsoid decode(const Eigen::VectorXd& x, const ShapeFitParams& params) {
  Superellipsoid s;
  s.center = x.segment<3>(0);
  for (int i = 0; i < 3; ++i) s.axes[i] = std::clamp(std::exp(x[3 + i]), params.min_axis, params.max_axis);
  const Vec3 w = x.segment<3>(6);
  s.rotation = w.norm() > 1e-12 ? Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() : Eigen::Matrix3d::Identity();
  s.epsilon1 = kMinExponent + kExponentSpan * sigmoid(x[9]);
  s.epsilon2 = kMinExponent + kExponentSpan * sigmoid(x[10]);
  return s;
}

// Radial Euclidean distance to the surface (Solina and Bajcsy's d = |p|·|1 − F^(−ε₁/2)|, signed)
// per point, then the priors scaled so that they weigh like every point being the prior's
// distance off the surface.
struct FitResiduals : Eigen::DenseFunctor<double> {
  FitResiduals(std::span<const Vec3> points, std::span<const double> weights, const ShapeFitParams& params)
      : Eigen::DenseFunctor<double>(11, static_cast<int>(points.size()) + 6), points_(points), weights_(weights), params_(params) {}

  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& residuals) const {
    const Superellipsoid s = decode(x, params_);
    const Eigen::Matrix3d to_local = s.rotation.transpose();
    const auto n = static_cast<Eigen::Index>(points_.size());
    for (Eigen::Index i = 0; i < n; ++i) {
      const Vec3 local = to_local * (points_[static_cast<std::size_t>(i)] - s.center);
      const double f = insideOutsideLocal(local, s.axes, s.epsilon1, s.epsilon2);
      residuals[i] = local.norm() * (1.0 - std::pow(std::max(f, 1e-12), -s.epsilon1 / 2.0));
      if (!weights_.empty()) residuals[i] *= weights_[static_cast<std::size_t>(i)];
    }
    const double weight = std::sqrt(static_cast<double>(n));
    const double mean_log = (x[3] + x[4] + x[5]) / 3.0;
    for (int k = 0; k < 3; ++k) {
      residuals[n + k] = weight * params_.axis_prior * (x[3 + k] - mean_log) / 0.2;
    }
    residuals[n + 3] = weight * params_.exponent_prior * (s.epsilon1 - 1.0) / 0.3;
    residuals[n + 4] = weight * params_.exponent_prior * (s.epsilon2 - 1.0) / 0.3;
    // The size prior weighs as much as a fruit's worth of points, however few were seen: a patch
    // says little about the fruit's size, a fruit seen all round outweighs it.
    residuals[n + 5] = std::sqrt(kFruitPoints) * params_.size_prior * (mean_log - std::log(params_.typical_axis)) / 0.3;
    return 0;
  }

  std::span<const Vec3> points_;
  std::span<const double> weights_;  ///< square roots of the points' weights; empty: all 1
  ShapeFitParams params_;
};

Superellipsoid fallbackSphere(std::span<const Vec3> points, const Vec3& view_direction, const ShapeFitParams& params) {
  Aabb box;
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : points) {
    box.extend(p);
    mean += p;
  }
  Superellipsoid s;
  if (points.empty()) return s;
  mean /= static_cast<double>(points.size());
  const double radius = std::clamp(0.5 * (box.max - box.min).maxCoeff(), params.min_axis, params.max_axis);
  s.axes = Vec3::Constant(radius);
  // Seen from one side, the surface points lie on the near half: the centre is behind them.
  s.center = mean + 0.5 * radius * view_direction;
  return s;
}

}  // namespace

double Superellipsoid::insideOutside(const Vec3& point) const {
  return insideOutsideLocal(rotation.transpose() * (point - center), axes, epsilon1, epsilon2);
}

Vec3 Superellipsoid::radialSurfacePoint(const Vec3& direction) const {
  const Vec3 local = rotation.transpose() * direction;
  const double f = insideOutsideLocal(local, axes, epsilon1, epsilon2);
  return center + direction * std::pow(std::max(f, 1e-300), -epsilon1 / 2.0);
}

double Superellipsoid::volume() const {
  const auto beta = [](double a, double b) { return std::exp(std::lgamma(a) + std::lgamma(b) - std::lgamma(a + b)); };
  return 2.0 * axes.prod() * epsilon1 * epsilon2 * beta(epsilon1 / 2.0 + 1.0, epsilon1) * beta(epsilon2 / 2.0, epsilon2 / 2.0);
}

bool fitSphere(std::span<const Vec3> points, Vec3& center, double& radius) {
  if (points.size() < 4) return false;
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  // Centred coordinates keep the normal equations well conditioned.
  Eigen::MatrixXd a(static_cast<Eigen::Index>(points.size()), 4);
  Eigen::VectorXd b(static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3 q = points[i] - mean;
    a.row(static_cast<Eigen::Index>(i)) << 2.0 * q.x(), 2.0 * q.y(), 2.0 * q.z(), 1.0;
    b[static_cast<Eigen::Index>(i)] = q.squaredNorm();
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < 4) return false;
  const Eigen::Vector4d x = qr.solve(b);
  const double r2 = x.head<3>().squaredNorm() + x[3];
  if (!(r2 > 0.0) || !x.allFinite()) return false;
  center = mean + x.head<3>();
  radius = std::sqrt(r2);
  return true;
}

namespace {

ShapeFitResult fitWeighted(std::span<const Vec3> points, std::span<const double> weights, const Vec3& view_direction,
                           const ShapeFitParams& params) {
  ShapeFitResult result;
  result.shape = fallbackSphere(points, view_direction, params);
  if (points.size() < 6) return result;
  Superellipsoid start = result.shape;
  Vec3 sphere_center;
  double sphere_radius = 0.0;
  // A sphere fit to a nearly flat patch runs off to a huge radius; keep the fallback start then.
  if (fitSphere(points, sphere_center, sphere_radius) && sphere_radius >= params.min_axis && sphere_radius <= params.max_axis &&
      (view_direction.isZero() || (sphere_center - start.center).norm() < 2.0 * sphere_radius)) {
    start.center = sphere_center;
    start.axes = Vec3::Constant(sphere_radius);
  }
  const FitResiduals residuals(points, weights, params);
  const auto optimise = [&](const Superellipsoid& from, Eigen::VectorXd& x) {
    x.resize(11);
    x.segment<3>(0) = from.center;
    for (int i = 0; i < 3; ++i) x[3 + i] = std::log(from.axes[i]);
    x.segment<3>(6).setZero();
    x[9] = logit((1.0 - kMinExponent) / kExponentSpan);
    x[10] = x[9];
    Eigen::NumericalDiff<FitResiduals> differentiated(residuals);
    Eigen::LevenbergMarquardt<Eigen::NumericalDiff<FitResiduals>> optimiser(differentiated);
    optimiser.setMaxfev(params.max_evaluations);
    return optimiser.minimize(x);
  };
  // A seen surface faces the cameras, so the fruit's centre lies behind it. A flat patch fits a
  // shape on either side; one well on the cameras' side (the points of a fruit seen all round
  // surround its centre, which then lies near their mean) is the mirror image and is fitted again
  // from the sphere placed behind the points (and left as that sphere when it turns round again).
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  const auto in_front = [&](const Eigen::VectorXd& x) {
    const double mean_axis = (x.segment<3>(3).array().exp().sum()) / 3.0;
    return !view_direction.isZero() && (Vec3(x.segment<3>(0)) - mean).dot(view_direction) < -kMirroredShare * mean_axis;
  };
  Eigen::VectorXd x;
  Eigen::LevenbergMarquardtSpace::Status status = optimise(start, x);
  if (x.allFinite() && in_front(x)) {
    status = optimise(result.shape, x);
    if (in_front(x)) return result;
  }
  if (!x.allFinite()) return result;
  const Superellipsoid fitted = decode(x, params);
  // A small patch lets the optimiser inflate the shape; a fit far larger than its points' extent
  // is not evidence of size, so the placed sphere stands.
  Aabb box;
  for (const Vec3& p : points) box.extend(p);
  if (fitted.axes.maxCoeff() > 1.5 * (box.max - box.min).maxCoeff()) return result;
  result.shape = fitted;
  result.converged = status != Eigen::LevenbergMarquardtSpace::TooManyFunctionEvaluation &&
                     status != Eigen::LevenbergMarquardtSpace::ImproperInputParameters;
  const FitResiduals unweighted(points, {}, params);
  Eigen::VectorXd r(unweighted.values());
  unweighted(x, r);
  result.rms_residual = std::sqrt(r.head(static_cast<Eigen::Index>(points.size())).squaredNorm() / static_cast<double>(points.size()));
  return result;
}

}  // namespace

ShapeFitResult fitSuperellipsoid(std::span<const Vec3> points, const Vec3& view_direction, const ShapeFitParams& params) {
  ShapeFitResult result = fitWeighted(points, {}, view_direction, params);
  // Iteratively reweighted least squares with Cauchy weights 1 / (1 + (d/s)²): points of a
  // touching neighbour that came with the part pull a plain least-squares shape towards them;
  // down-weighted, they leave the fruit's own surface to decide. Huber's weights fall too slowly
  // for points a few millimetres off (measured in ShapeFit.RobustFitLeavesANeighboursCapOut).
  if (params.robust_scale <= 0.0 || points.size() < 6) return result;
  std::vector<double> weights(points.size(), 1.0);
  for (int round = 0; round < 3; ++round) {
    for (std::size_t i = 0; i < points.size(); ++i) {
      const double u = radialDistance(result.shape, points[i]) / params.robust_scale;
      weights[i] = 1.0 / std::sqrt(1.0 + u * u);
    }
    result = fitWeighted(points, weights, view_direction, params);
  }
  return result;
}

double radialDistance(const Superellipsoid& shape, const Vec3& point) {
  const double f = shape.insideOutside(point);
  return (point - shape.center).norm() * (1.0 - std::pow(std::max(f, 1e-12), -shape.epsilon1 / 2.0));
}

std::vector<bool> splitBetweenTwoShapes(std::span<const Vec3> points, std::vector<bool> second, const Vec3& view_direction,
                                        const ShapeFitParams& params, int max_rounds) {
  // k-means with superellipsoids: a cut across the long axis of a tilted fit runs diagonally
  // through the contact of two stacked fruits and leaves a cap of each with the other. Each side's
  // shape (fitted robustly when `params` says so, so that the cap does not pull it) takes the
  // points nearer its surface, until no point changes sides.
  for (int round = 0; round < max_rounds; ++round) {
    std::vector<Vec3> first_points;
    std::vector<Vec3> second_points;
    for (std::size_t k = 0; k < points.size(); ++k) (second[k] ? second_points : first_points).push_back(points[k]);
    if (first_points.size() < 6 || second_points.size() < 6) break;
    const Superellipsoid first_shape = fitSuperellipsoid(first_points, view_direction, params).shape;
    const Superellipsoid second_shape = fitSuperellipsoid(second_points, view_direction, params).shape;
    bool moved = false;
    for (std::size_t k = 0; k < points.size(); ++k) {
      const bool nearer_second = std::abs(radialDistance(second_shape, points[k])) < std::abs(radialDistance(first_shape, points[k]));
      moved = moved || nearer_second != second[k];
      second[k] = nearer_second;
    }
    if (!moved) break;
  }
  return second;
}

}  // namespace fruitcover::fruits
