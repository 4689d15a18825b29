#pragma once
/// @file
/// Fruit shape from surface points: a superellipsoid fitted by Levenberg–Marquardt (Eigen's
/// unsupported module), as the authors' follow-up work models sweet peppers (Marangoz et al.,
/// CASE 2022). Mapped fruit surfaces are partial (one side seen, or two), so the fit is held by
/// weak priors towards a sphere-like ellipsoid and started from an algebraic sphere fit whose centre
/// lies behind the seen surface as seen from the cameras.

#include "fruitcover/core/geometry.hpp"

#include <Eigen/Geometry>

#include <span>
#include <vector>

namespace fruitcover::fruits {

/// A superellipsoid: |x/a₁|^(2/ε₂) + |y/a₂|^(2/ε₂) raised to ε₂/ε₁, plus |z/a₃|^(2/ε₁), equals 1 on
/// its surface (Barr's inside–outside function F), in the frame given by `center` and `rotation`.
/// ε = 1, 1 is an ellipsoid; smaller ε is boxier.
struct Superellipsoid {
  Vec3 center = Vec3::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< columns: the shape's x, y, z axes in the world
  Vec3 axes = Vec3::Constant(0.03);  ///< semi-axes a₁, a₂, a₃ (m)
  double epsilon1 = 1.0;             ///< north–south exponent
  double epsilon2 = 1.0;             ///< east–west exponent

  /// Barr's inside–outside function at a world point (< 1 inside, 1 on the surface).
  double insideOutside(const Vec3& point) const;
  /// The surface point along the ray from the centre through `direction` (world frame, any length).
  Vec3 radialSurfacePoint(const Vec3& direction) const;
  /// Enclosed volume (m³): 2 a₁a₂a₃ ε₁ε₂ B(ε₁/2 + 1, ε₁) B(ε₂/2, ε₂/2) (Jaklič et al. 2000).
  double volume() const;
};

/// How strongly a fit is held (priors weigh like all points being this far off the surface).
/// (FruitInstanceTracker's fit memo keys on every field: a new field goes there too.)
struct ShapeFitParams {
  double axis_prior = 0.001;      ///< m of residual per point for a 20 % spread of the log semi-axes
  double exponent_prior = 0.001;  ///< m of residual per point for ε 0.3 away from 1
  /// A fruit seen from one side or in fragments does not show its size; the mean log semi-axis is
  /// held towards `typical_axis` (m of residual per point of a fruit's worth of points, 150, for a
  /// 30 % spread; 0 turns it off). Unlike the shape priors it does not grow with the points: a
  /// small patch leans on it, a fruit seen all round outweighs it.
  double size_prior = 0.001;
  double typical_axis = 0.033;    ///< semi-axis of a typical fruit (m): sweet peppers and tomatoes, 24–45 mm
  double min_axis = 0.005;        ///< semi-axes are kept in [min_axis, max_axis] (m)
  double max_axis = 0.15;
  int max_evaluations = 400;      ///< residual evaluations of the optimiser
  /// Scale s (m) of a robust fit (Cauchy weights, three reweighting rounds); 0 fits plain least squares.
  double robust_scale = 0.0;
};

/// The outcome of a fit.
struct ShapeFitResult {
  Superellipsoid shape;
  double rms_residual = 0.0;  ///< RMS radial distance of the points to the surface (m)
  bool converged = false;     ///< the optimiser ended on a tolerance, not on its evaluation limit
};

/// Signed radial distance (m) of `point` to the surface of `shape` along the ray from its centre
/// (Solina and Bajcsy's measure; negative inside).
double radialDistance(const Superellipsoid& shape, const Vec3& point);

/// Least-squares sphere through `points` (algebraic fit |p|² = 2 c·p + k); false when the points
/// are too few (< 4) or degenerate (on a plane or a line).
bool fitSphere(std::span<const Vec3> points, Vec3& center, double& radius);

/// Fits a superellipsoid to surface points seen along `view_direction` (unit, pointing from the
/// cameras into the fruit; zero when unknown). Needs at least 6 points; with fewer, or when the
/// sphere start is degenerate, the result is a sphere around the points' box placed behind them.
ShapeFitResult fitSuperellipsoid(std::span<const Vec3> points, const Vec3& view_direction, const ShapeFitParams& params = {});

/// Splits `points` between two shapes: starting from `second` (true for the points of the second
/// side), each side's shape, fitted as `fitSuperellipsoid` does, takes the points nearer its
/// surface, for at most `max_rounds` rounds or until no point moves. Returns the final sides;
/// they stay as they are once a side has fewer than 6 points.
std::vector<bool> splitBetweenTwoShapes(std::span<const Vec3> points, std::vector<bool> second, const Vec3& view_direction,
                                        const ShapeFitParams& params, int max_rounds = 3);

}  // namespace fruitcover::fruits
