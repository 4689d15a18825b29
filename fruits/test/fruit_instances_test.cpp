#include "fruitcover/fruits/fruit_instances.hpp"
#include "fruitcover/fruits/fruit_map.hpp"
#include "fruitcover/fruits/shape_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace fruitcover::fruits {
namespace {

// The `map` section's instance_* and shape_* fields are read with the octree's, in one section.
TEST(FruitMapParams, ShapeFieldsAreReadAndChecked) {
  const FruitMapParams mixed = FruitMapParams::fromYaml(YamlField::fromString("resolution: 0.02\ninstance_min_voxels: 4\n", "map.yaml"));
  EXPECT_DOUBLE_EQ(mixed.resolution, 0.02);
  EXPECT_EQ(mixed.instances.min_voxels, 4);
  const FruitMapParams shaped = FruitMapParams::fromYaml(YamlField::fromString("shape_typical_axis: 0.02\nshape_size_prior: 0\n", "map.yaml"));
  EXPECT_DOUBLE_EQ(shaped.shape_fit.typical_axis, 0.02);
  EXPECT_DOUBLE_EQ(shaped.shape_fit.size_prior, 0.0);
  try {
    (void)FruitMapParams::fromYaml(YamlField::fromString("shape_min_axis: 0.2\nshape_max_axis: 0.1\n", "map.yaml"));
    ADD_FAILURE() << "shape_min_axis > shape_max_axis was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("shape_min_axis"), std::string::npos) << e.what();
  }
}

std::vector<Vec3> fibonacciSphere(const Vec3& c, const Vec3& axes, int n) {
  std::vector<Vec3> out;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double r = std::sqrt(1.0 - z * z);
    out.push_back(c + Vec3(r * std::cos(golden * i), r * std::sin(golden * i), z).cwiseProduct(axes));
  }
  return out;
}

TEST(ShapeFit, EllipsoidVolumeIsExact) {
  Superellipsoid s;
  s.axes = Vec3(0.01, 0.02, 0.03);
  // ε₁ = ε₂ = 1: 2abc · B(3/2, 1) · B(1/2, 1/2) = 2abc · 2/3 · π = 4/3 π abc.
  EXPECT_NEAR(s.volume(), 4.0 / 3.0 * std::numbers::pi * 6e-6, 1e-18);
  // ε → 0 tends to the box 8abc; ε₂ = 1, ε₁ → 0 to the cylinder 2πabc... at 0.1 already close.
  s.epsilon1 = 0.1;
  s.epsilon2 = 0.1;
  EXPECT_NEAR(s.volume() / (8.0 * 6e-6), 1.0, 0.05);
}

TEST(ShapeFit, SurfacePointsOfTheShapeItself) {
  Superellipsoid s;
  s.center = Vec3(0.1, 0.2, 0.3);
  s.axes = Vec3(0.02, 0.03, 0.04);
  s.epsilon1 = 0.7;
  s.epsilon2 = 1.3;
  for (const Vec3& d : {Vec3(1, 0, 0), Vec3(0.3, -0.5, 0.8), Vec3(-1, -1, -1)}) {
    EXPECT_NEAR(s.insideOutside(s.radialSurfacePoint(d)), 1.0, 1e-9);
  }
  EXPECT_NEAR((s.radialSurfacePoint(Vec3(0, 0, 5)) - s.center).norm(), 0.04, 1e-12);
}

TEST(ShapeFit, WholeSphereIsRecovered) {
  const Vec3 c(0.4, -0.2, 0.6);
  const std::vector<Vec3> points = fibonacciSphere(c, Vec3::Constant(0.03), 300);
  Vec3 centre;
  double radius = 0.0;
  ASSERT_TRUE(fitSphere(points, centre, radius));
  EXPECT_NEAR((centre - c).norm(), 0.0, 1e-9);  // exact points: the algebraic fit is exact
  EXPECT_NEAR(radius, 0.03, 1e-9);
  const ShapeFitResult fit = fitSuperellipsoid(points, Vec3::Zero());
  EXPECT_LT((fit.shape.center - c).norm(), 2e-4);
  EXPECT_NEAR(fit.shape.volume() / (4.0 / 3.0 * std::numbers::pi * std::pow(0.03, 3)), 1.0, 0.02);
  EXPECT_LT(fit.rms_residual, 2e-4);
}

TEST(ShapeFit, HalfAnEllipsoidSeenFromOneSideGivesItsCentreAndSize) {
  // The side facing a camera on −x, with 1.5 mm of noise-like wobble (deterministic).
  const Vec3 c(0.0, 0.0, 0.5);
  const Vec3 axes(0.030, 0.032, 0.036);
  std::vector<Vec3> half;
  int i = 0;
  for (const Vec3& p : fibonacciSphere(c, axes, 600)) {
    if (p.x() - c.x() < 0.0) half.push_back(p + (p - c).normalized() * 0.0015 * std::sin(1.7 * i++));
  }
  const ShapeFitResult fit = fitSuperellipsoid(half, Vec3(1, 0, 0));
  // The far half is unconstrained: the fit may grow backwards until the priors hold it. Measured
  // 5.4 mm and +28 %; whole-trial maps see more than half of most fruits (docs/metrics.md).
  EXPECT_LT((fit.shape.center - c).norm(), 0.006);
  const double truth = 4.0 / 3.0 * std::numbers::pi * axes.prod();
  EXPECT_NEAR(fit.shape.volume() / truth, 1.0, 0.3);
}

TEST(ShapeFit, RobustFitLeavesANeighboursCapOut) {
  // A whole fruit plus the facing cap of a fruit 7.5 mm above it (a fifth of the points), as a
  // part takes them when side views show no depth edge at the contact.
  const Vec3 c(0.0, 0.0, 0.5);
  std::vector<Vec3> points = fibonacciSphere(c, Vec3::Constant(0.03), 300);
  for (const Vec3& p : fibonacciSphere(c + Vec3(0, 0, 0.0675), Vec3::Constant(0.03), 300)) {
    if (p.z() < c.z() + 0.0675 - 0.022) points.push_back(p);
  }
  const double cap_share = 1.0 - 300.0 / static_cast<double>(points.size());
  ASSERT_GT(cap_share, 0.1);
  ASSERT_LT(cap_share, 0.3);
  ShapeFitParams params;
  const ShapeFitResult plain = fitSuperellipsoid(points, Vec3::Zero(), params);
  params.robust_scale = 0.005;
  const ShapeFitResult robust = fitSuperellipsoid(points, Vec3::Zero(), params);
  EXPECT_GT((plain.shape.center - c).norm(), 0.003);  // pulled up towards the cap (measured 3.3 mm)
  EXPECT_LT((robust.shape.center - c).norm(), 0.5 * (plain.shape.center - c).norm());  // measured 1.2 mm
  EXPECT_LT(robust.shape.axes.maxCoeff(), 0.036);
}

TEST(ShapeFit, TwoShapeSplitMovesTheCapsAcrossATiltedCut) {
  // Two stacked fruits 7.5 mm apart, cut by a plane tilted 30° and 1.2 cm off their contact, as
  // 2-means along the long axis of a tilted fit cuts them: one side holds a cap of the other fruit.
  const Vec3 lower(0.0, 0.0, 0.5);
  const Vec3 upper(0.0, 0.0, 0.5675);
  std::vector<Vec3> points = fibonacciSphere(lower, Vec3::Constant(0.03), 400);
  const std::vector<Vec3> upper_points = fibonacciSphere(upper, Vec3::Constant(0.03), 400);
  points.insert(points.end(), upper_points.begin(), upper_points.end());
  const Vec3 normal = Vec3(std::sin(std::numbers::pi / 6), 0.0, std::cos(std::numbers::pi / 6));
  std::vector<bool> cut;
  int wrong_before = 0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    cut.push_back((points[k] - Vec3(0.0, 0.0, 0.546)).dot(normal) > 0.0);
    wrong_before += cut.back() != (k >= 400) ? 1 : 0;
  }
  ASSERT_GT(wrong_before, 40);  // the premise: the cut is wrong for over 5 % of the points (measured 76)
  ShapeFitParams params;
  params.robust_scale = 0.005;
  const std::vector<bool> sides = splitBetweenTwoShapes(points, cut, Vec3::Zero(), params);
  int wrong_after = 0;
  for (std::size_t k = 0; k < points.size(); ++k) wrong_after += sides[k] != (k >= 400) ? 1 : 0;
  // Points where the spheres nearly touch are almost equally near both surfaces; measured 0.
  EXPECT_LE(wrong_after, 4);
}

TEST(ShapeFit, APatchBowedTowardsTheCamerasKeepsItsFruitBehindIt) {
  // A lobe's hollow seen from a camera on −x bows towards the camera: a sphere fitted to it alone
  // has its centre on the camera's side (8 cm in front). The fruit lies behind what was seen.
  const Vec3 hollow_centre(-0.08, 0.0, 0.5);
  std::vector<Vec3> patch;
  for (double y = -0.02; y <= 0.0201; y += 0.004) {
    for (double z = 0.48; z <= 0.5201; z += 0.004) {
      const double dy = y, dz = z - 0.5;
      patch.emplace_back(hollow_centre.x() + std::sqrt(0.08 * 0.08 - dy * dy - dz * dz), y, z);
    }
  }
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : patch) mean += p;
  mean /= static_cast<double>(patch.size());
  Vec3 sphere_centre;
  double radius = 0.0;
  ASSERT_TRUE(fitSphere(patch, sphere_centre, radius));
  ASSERT_LT(sphere_centre.x(), mean.x() - 0.05);  // the premise: the patch alone says "in front"
  const ShapeFitResult fit = fitSuperellipsoid(patch, Vec3(1, 0, 0));
  EXPECT_GT(fit.shape.center.x(), mean.x());
}

TEST(ShapeFit, TooFewPointsGiveASphereBehindThem) {
  const std::vector<Vec3> points{Vec3(0, 0, 0), Vec3(0.02, 0, 0), Vec3(0, 0.02, 0)};
  const ShapeFitResult fit = fitSuperellipsoid(points, Vec3(0, 0, 1));
  EXPECT_FALSE(fit.converged);
  EXPECT_DOUBLE_EQ(fit.shape.axes.x(), 0.01);
  EXPECT_GT(fit.shape.center.z(), 0.0);
}

// Points of an ellipsoid's side facing `eye`, as one camera frame would give them.
void visibleSide(const Vec3& c, const Vec3& axes, const Vec3& eye, std::uint16_t segment, LabelledScan& scan) {
  for (const Vec3& p : fibonacciSphere(c, axes, 4000)) {
    if ((p - c).dot(eye - p) <= 0.0) continue;
    scan.points.push_back(p.cast<float>());
    scan.roi.push_back(1);
    scan.segment.push_back(segment);
  }
}

void visibleSide(const Vec3& c, double r, const Vec3& eye, std::uint16_t segment, LabelledScan& scan) {
  visibleSide(c, Vec3::Constant(r), eye, segment, scan);
}

LabelledScan frameOf(const Vec3& eye) {
  LabelledScan scan;
  scan.origin = eye;
  return scan;
}

// Two fruits of 3 cm radius whose surfaces are 7.5 mm apart, like the VG07_6 pairs: one 26-connected
// blob of ROI voxels at 1 cm.
const Vec3 kLeft(0.0, -0.03375, 0.5);
const Vec3 kRight(0.0, 0.03375, 0.5);

TEST(FruitInstances, TouchingFruitsSeenApartAreTwoInstances) {
  FruitMap map;
  for (const Vec3& eye : {Vec3(-0.4, 0.0, 0.5), Vec3(-0.3, -0.2, 0.6), Vec3(-0.3, 0.2, 0.4), Vec3(0.0, 0.0, 0.9)}) {
    LabelledScan scan = frameOf(eye);
    visibleSide(kLeft, 0.03, eye, 1, scan);
    visibleSide(kRight, 0.03, eye, 2, scan);
    map.insert(scan);
  }
  ASSERT_EQ(map.roi().clusters().size(), 1U);  // what the paper's clustering sees: one blob
  const std::vector<FruitInstance> fruits = map.fruitInstances();
  ASSERT_EQ(fruits.size(), 2U);
  const double truth = 4.0 / 3.0 * std::numbers::pi * std::pow(0.03, 3);
  for (const FruitInstance& f : fruits) {
    const Vec3 c = f.center().y() < 0.0 ? kLeft : kRight;
    EXPECT_LT((f.center() - c).norm(), 0.005) << "instance " << f.id;
    EXPECT_NEAR(f.volume / truth, 1.0, 0.2) << "instance " << f.id;
    EXPECT_GT(f.surface_seen, 0.3);
  }
}

// The map caches its instances and the tracker memoises shape fits: a map asked after every frame
// (warm caches) ends with exactly the instances of one asked only at the end (every fit fresh).
TEST(FruitInstances, CachedAndMemoisedInstancesAreTheFreshOnesExactly) {
  FruitMap warm;
  FruitMap cold;
  const Vec3 far(0.3, 0.2, 0.45);
  const std::vector<Vec3> eyes{Vec3(-0.4, 0.0, 0.5), Vec3(-0.3, -0.2, 0.6), Vec3(-0.3, 0.2, 0.4), Vec3(0.0, 0.0, 0.9)};
  for (std::size_t k = 0; k < eyes.size(); ++k) {
    LabelledScan scan = frameOf(eyes[k]);
    visibleSide(kLeft, 0.03, eyes[k], 1, scan);
    visibleSide(kRight, 0.03, eyes[k], 2, scan);
    if (k >= 2) visibleSide(far, 0.035, eyes[k], 3, scan);  // a third fruit joins later; the pair changes less
    warm.insert(scan);
    cold.insert(scan);
    const std::vector<FruitInstance> first = warm.fruitInstances();
    const std::vector<FruitInstance> again = warm.fruitInstances();  // the map's cache
    ASSERT_EQ(first.size(), again.size());
  }
  const std::vector<FruitInstance> a = warm.fruitInstances();
  const std::vector<FruitInstance> b = cold.fruitInstances();
  ASSERT_EQ(a.size(), 3U);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, b[i].id);
    EXPECT_EQ(a[i].voxels, b[i].voxels);
    EXPECT_EQ(a[i].shape.center, b[i].shape.center);
    EXPECT_EQ(a[i].shape.rotation, b[i].shape.rotation);
    EXPECT_EQ(a[i].shape.axes, b[i].shape.axes);
    EXPECT_EQ(a[i].shape.epsilon1, b[i].shape.epsilon1);
    EXPECT_EQ(a[i].shape.epsilon2, b[i].shape.epsilon2);
    EXPECT_EQ(a[i].fit_rms, b[i].fit_rms);
    EXPECT_EQ(a[i].volume, b[i].volume);
    EXPECT_EQ(a[i].surface_seen, b[i].surface_seen);
  }
}

TEST(FruitInstances, OneSegmentOverBothFirstIsSplitWhenFramesShowThemApart) {
  // The split of oversized parts off (it would part the first frame's pair by its shape, as the
  // next test shows), so that the later frames' votes are what parts them.
  FruitMapParams params;
  params.instances.apart_share = 10.0;
  FruitMap map(params);
  LabelledScan merged = frameOf(Vec3(-0.4, 0.0, 0.5));
  visibleSide(kLeft, 0.03, merged.origin, 1, merged);
  visibleSide(kRight, 0.03, merged.origin, 1, merged);  // the first frame's segmentation failed
  map.insert(merged);
  ASSERT_EQ(map.fruitInstances().size(), 1U);
  for (int k = 0; k < 4; ++k) {
    LabelledScan scan = frameOf(Vec3(-0.4, 0.05 * (k - 1.5), 0.5 + 0.02 * k));
    visibleSide(kLeft, 0.03, scan.origin, 1, scan);
    visibleSide(kRight, 0.03, scan.origin, 2, scan);
    map.insert(scan);
  }
  const std::vector<FruitInstance> fruits = map.fruitInstances();
  ASSERT_EQ(fruits.size(), 2U);
  EXPECT_LT(std::abs(fruits[0].center().y()) - 0.03375, 0.006);
  EXPECT_LT(fruits[0].center().y() * fruits[1].center().y(), 0.0);  // one each side
}

TEST(FruitInstances, APairSeenAsOneSegmentFromOneSideIsSplitBySize) {
  // One frame, one segment over both fruits of the pair: one shape over their facing sides is
  // larger than any fruit, and its halves' shapes lie a fruit's width apart: two fruits.
  const auto fruitsWith = [](double apart_share) {
    FruitMapParams params;
    params.instances.apart_share = apart_share;
    FruitMap map(params);
    LabelledScan merged = frameOf(Vec3(-0.4, 0.0, 0.5));
    visibleSide(kLeft, 0.03, merged.origin, 1, merged);
    visibleSide(kRight, 0.03, merged.origin, 1, merged);
    map.insert(merged);
    return map.fruitInstances();
  };
  ASSERT_EQ(fruitsWith(10.0).size(), 1U);  // the premise: without the size split it is one
  const std::vector<FruitInstance> fruits = fruitsWith(FruitMapParams{}.instances.apart_share);
  ASSERT_EQ(fruits.size(), 2U);
  EXPECT_LT(fruits[0].center().y() * fruits[1].center().y(), 0.0);
  for (const FruitInstance& f : fruits) EXPECT_LT(std::abs(std::abs(f.center().y()) - 0.03375), 0.01) << "instance " << f.id;
}

TEST(FruitInstances, APairNoFrameShowsApartIsSplitByItsShape) {
  // Every frame's segmentation fails (one segment over both): the part's fitted shape is twice as
  // long as it is wide, so it is split along its long axis.
  FruitMap map;
  for (const Vec3& eye : {Vec3(-0.4, 0.0, 0.5), Vec3(-0.3, 0.0, 0.8), Vec3(-0.3, 0.0, 0.2)}) {
    LabelledScan scan = frameOf(eye);
    visibleSide(kLeft, 0.03, eye, 1, scan);
    visibleSide(kRight, 0.03, eye, 1, scan);
    map.insert(scan);
  }
  const std::vector<FruitInstance> fruits = map.fruitInstances();
  ASSERT_EQ(fruits.size(), 2U);
  EXPECT_LT(fruits[0].center().y() * fruits[1].center().y(), 0.0);
  for (const FruitInstance& f : fruits) EXPECT_LT(std::abs(std::abs(f.center().y()) - 0.03375), 0.01);
}

TEST(FruitInstances, OneFruitCutByAStemInOneFrameStaysOne) {
  FruitMap map;
  const Vec3 c(0.0, 0.0, 0.5);
  const Vec3 eye(-0.4, 0.0, 0.5);
  LabelledScan cut = frameOf(eye);
  visibleSide(c, 0.03, eye, 0, cut);
  for (std::size_t i = 0; i < cut.points.size(); ++i) cut.segment[i] = cut.points[i].z() < 0.5f ? 1 : 2;
  map.insert(cut);
  for (const Vec3& e : {Vec3(-0.35, 0.1, 0.5), Vec3(-0.35, -0.1, 0.55), Vec3(-0.3, 0.0, 0.7)}) {
    LabelledScan whole = frameOf(e);
    visibleSide(c, 0.03, e, 1, whole);
    map.insert(whole);
  }
  const std::vector<FruitInstance> fruits = map.fruitInstances();
  ASSERT_EQ(fruits.size(), 1U);
  EXPECT_LT((fruits[0].center() - c).norm(), 0.005);
}

TEST(FruitInstances, OneFruitSeenInPiecesAroundALeafIsOne) {
  // A leaf hides a vertical strip 3 cm wide across the fruit's middle from every camera: frames
  // from the left see its left piece, frames from the right its right piece, a gap between them.
  FruitMap map;
  const Vec3 c(0.0, 0.0, 0.5);
  for (const Vec3& eye : {Vec3(-0.35, -0.25, 0.5), Vec3(-0.3, -0.3, 0.6), Vec3(-0.35, 0.25, 0.5), Vec3(-0.3, 0.3, 0.4)}) {
    LabelledScan scan = frameOf(eye);
    visibleSide(c, 0.03, eye, 1, scan);
    LabelledScan piece = frameOf(eye);
    for (std::size_t i = 0; i < scan.points.size(); ++i) {
      if (std::abs(scan.points[i].y()) < 0.015f) continue;
      piece.points.push_back(scan.points[i]);
      piece.roi.push_back(1);
      piece.segment.push_back(1);
    }
    map.insert(piece);
  }
  const std::vector<FruitInstance> fruits = map.fruitInstances();
  ASSERT_EQ(fruits.size(), 1U);
  EXPECT_LT((fruits[0].center() - c).norm(), 0.005);
}

TEST(FruitInstances, TwoFruitsEachSeenFromItsOwnSideStayTwo) {
  // Fruits 9 cm apart, never in one frame: one shape through both would be 15 cm long.
  FruitMap map;
  const Vec3 left(0.0, -0.045, 0.5);
  const Vec3 right(0.0, 0.045, 0.5);
  for (const auto& [centre, eye] : {std::pair{left, Vec3(-0.35, -0.2, 0.5)}, std::pair{right, Vec3(-0.35, 0.2, 0.5)}}) {
    LabelledScan scan = frameOf(eye);
    visibleSide(centre, 0.03, eye, 1, scan);
    map.insert(scan);
  }
  const std::vector<FruitInstance> fruits = map.fruitInstances();
  ASSERT_EQ(fruits.size(), 2U);
  EXPECT_LT(fruits[0].center().y() * fruits[1].center().y(), 0.0);
}

TEST(FruitInstances, ABandSeenAcrossStackedFruitsIsSharedOutBetweenThem) {
  // Capsicum fruits hang one above the other, 7.5 mm apart. Frames from one side show them apart;
  // from the other side leaves hide all but a band across their contact, which shows no depth
  // edge and comes as one segment. No voxel of the band was labelled before, so it starts an
  // instance of its own, half on each fruit, which must end shared out between the two.
  FruitMap map;
  const Vec3 lower(0.0, 0.0, 0.5);
  const Vec3 upper(0.0, 0.0, 0.5675);
  const double contact = 0.53375;
  for (const Vec3& eye : {Vec3(-0.4, 0.0, 0.53), Vec3(-0.4, -0.1, 0.6), Vec3(-0.4, 0.1, 0.45)}) {
    LabelledScan scan = frameOf(eye);
    visibleSide(lower, 0.03, eye, 1, scan);
    visibleSide(upper, 0.03, eye, 2, scan);
    map.insert(scan);
  }
  for (const Vec3& eye : {Vec3(0.4, 0.0, contact), Vec3(0.35, 0.15, contact), Vec3(0.35, -0.15, contact)}) {
    LabelledScan whole = frameOf(eye);
    visibleSide(lower, 0.03, eye, 1, whole);
    visibleSide(upper, 0.03, eye, 1, whole);
    LabelledScan band = frameOf(eye);
    for (std::size_t i = 0; i < whole.points.size(); ++i) {
      if (std::abs(whole.points[i].z() - contact) > 0.025 || whole.points[i].x() < 0.01f) continue;
      band.points.push_back(whole.points[i]);
      band.roi.push_back(1);
      band.segment.push_back(1);
    }
    map.insert(band);
  }
  const std::vector<FruitInstance> fruits = map.fruitInstances();
  ASSERT_EQ(fruits.size(), 2U);
  for (const FruitInstance& f : fruits) {
    const Vec3 truth = f.center().z() < contact ? lower : upper;
    EXPECT_LT((f.center() - truth).norm(), 0.005) << "instance " << f.id;
  }
}

TEST(FruitInstances, AFruitLargerThanTheSizeRuleIsNotSplitIntoTwo) {
  // A fruit of 5.5 cm radius, over instance_max_semi_axis: its part is oversized and is cut in
  // two, but the halves are no two fruit-sized shapes side by side, so it stays one fruit.
  const Vec3 c(0.0, 0.0, 0.5);
  const auto fruitsWith = [&](double apart_share) {
    FruitMapParams params;
    params.instances.apart_share = apart_share;
    FruitMap map(params);
    for (const Vec3& eye : {Vec3(-0.5, 0.0, 0.5), Vec3(-0.45, -0.15, 0.6), Vec3(-0.45, 0.15, 0.4)}) {
      LabelledScan scan = frameOf(eye);
      visibleSide(c, 0.055, eye, 1, scan);
      map.insert(scan);
    }
    return map.fruitInstances();
  };
  const std::vector<FruitInstance> fruits = fruitsWith(FruitMapParams{}.instances.apart_share);
  ASSERT_EQ(fruits.size(), 1U);
  EXPECT_LT((fruits[0].center() - c).norm(), 0.01);
}

TEST(FruitInstances, ClearForgetsEverythingAndUnsegmentedScansGiveOnePerPart) {
  FruitMap map;
  LabelledScan scan = frameOf(Vec3(-0.4, 0.0, 0.5));
  visibleSide(Vec3(0, 0, 0.5), 0.03, scan.origin, 1, scan);
  visibleSide(Vec3(0, 0.3, 0.5), 0.03, scan.origin, 2, scan);
  map.insert(scan);
  EXPECT_EQ(map.fruitInstances().size(), 2U);
  EXPECT_EQ(map.instanceTracker().createdInstances(), 2);
  map.clear();
  EXPECT_TRUE(map.fruitInstances().empty());
  EXPECT_EQ(map.instanceTracker().createdInstances(), 0);
  scan.segment.clear();  // e.g. a PointCloud2 with ROI flags only
  map.insert(scan);
  EXPECT_TRUE(map.instanceTracker().bookkeepingMatchesARecount());  // voxels, none labelled yet
  const std::vector<FruitInstance> parts = map.fruitInstances();
  ASSERT_EQ(parts.size(), 2U);
  EXPECT_GT(parts[0].id, 0);
  EXPECT_NE(parts[0].id, parts[1].id);
}


// insert() keeps the voxels' labels and the touching pairs between instances up to date from the
// voxels a scan changed; after every scan of a sequence with the segmentation's errors (pairs
// seen as one segment, fruits cut in two, segments in a new order), both must be those recounted
// from every voxel.
TEST(FruitInstances, IncrementalLabelsAndTouchingPairsAreTheRecountedOnes) {
  FruitMap map;
  std::mt19937 random(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Vec3> centres;
  for (int i = 0; i < 6; ++i) centres.emplace_back(0.0, 0.0675 * i + (i % 2) * 0.01, 0.5 + 0.02 * (i % 3));
  bool merged_somewhere = false;
  for (int frame = 0; frame < 40; ++frame) {
    const Vec3 drawn_eye(-0.4 + 0.1 * unit(random), 0.4 * unit(random) - 0.05, 0.3 + 0.4 * unit(random));
    const Vec3 eye = frame < 3 ? Vec3(-0.4, 0.0, 0.5) : drawn_eye;
    LabelledScan scan = frameOf(eye);
    std::uint16_t next_segment = 1;
    std::uint16_t previous = 0;  // the segment of the fruit before
    for (std::size_t i = 0; i < centres.size(); ++i) {
      // The first fruit is cut in the first frame only and then seen whole from the same place
      // twice, which merges its two ids by the first rule (every voxel's label is then recounted);
      // frames 1 and 2 see it alone, so that the other fruits' voxels keep their labels then.
      const double drawn = unit(random);
      if (i > 0 && (frame == 1 || frame == 2)) continue;
      const double u = i > 1 || frame >= 3 ? drawn : i == 0 && frame == 0 ? 0.3 : 1.0;
      const std::size_t first = scan.points.size();
      const std::uint16_t own = next_segment++;
      visibleSide(centres[i], 0.03, eye, own, scan);
      if (u < 0.2 && i > 0) {  // seen as one segment with the fruit before it
        for (std::size_t p = first; p < scan.points.size(); ++p) scan.segment[p] = previous;
      } else if (u < 0.35) {  // cut in two by a stem
        const std::uint16_t other = next_segment++;
        for (std::size_t p = first; p < scan.points.size(); ++p) {
          if (scan.points[p].z() < centres[i].z()) scan.segment[p] = other;
        }
      }
      previous = scan.segment[first];
    }
    map.insert(scan);
    ASSERT_TRUE(map.instanceTracker().bookkeepingMatchesARecount()) << "after frame " << frame;
    const std::vector<int> roots = map.instanceTracker().mergedRoots();
    for (std::size_t id = 1; id < roots.size(); ++id) merged_somewhere |= roots[id] != static_cast<int>(id);
  }
  // The premise: ids were created beyond the fruits and some were merged back, the first fruit's
  // two by the first rule.
  EXPECT_GT(map.instanceTracker().createdInstances(), static_cast<int>(centres.size()));
  EXPECT_TRUE(merged_somewhere);
  EXPECT_EQ(map.instanceTracker().mergedRoots()[2], 1) << ::testing::PrintToString(map.instanceTracker().mergedRoots());
}

}  // namespace
}  // namespace fruitcover::fruits
