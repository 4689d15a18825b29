#include "fruitcover/core/error.hpp"
#include "fruitcover/planning/move_to_see.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/scene/scene.hpp"
#include "test_scenes.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace fruitcover::planning {
namespace {

const sensor::CameraArray kLayout = sensor::CameraArray::paperLayout();

// The paper layout is symmetric in y and z, so VᵀV is diagonal and each gradient component is
// Σ_i V_ij Δf_i / Σ_i V_ij²: a closed form the least squares must match.
TEST(MoveToSee, LeastSquaresMatchesTheClosedForm) {
  const Eigen::Matrix<double, 8, 3> v = outerDirections(kLayout);
  const Eigen::Matrix3d normal = v.transpose() * v;
  EXPECT_NEAR(normal(0, 1), 0.0, 1e-15);
  EXPECT_NEAR(normal(0, 2), 0.0, 1e-15);
  EXPECT_NEAR(normal(1, 2), 0.0, 1e-15);
  Eigen::Matrix<double, 8, 1> df;
  df << 0.3, -0.1, 0.25, 0.7, -0.4, 0.05, -0.2, 0.6;
  const Vec3 g = leastSquaresGradient(v, df);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(g[j], v.col(j).dot(df) / v.col(j).squaredNorm(), 1e-12) << j;
  }
  // Δf in the span of V: the gradient is recovered exactly and delta = |Δf|².
  const Vec3 truth(0.2, -1.5, 0.7);
  const Eigen::Matrix<double, 8, 1> linear = v * truth;
  EXPECT_LT((leastSquaresGradient(v, linear) - truth).norm(), 1e-12);
  EXPECT_NEAR(weightedDelta(v, truth, linear), linear.squaredNorm(), 1e-12);
}

using testing::fruitScene;

MoveToSeeEstimate estimateFor(const scene::Scene& s, const Pose& camera) {
  const sensor::Renderer renderer(s, scene::extractGroundTruth(s));
  const sensor::ArrayImages images = renderer.renderArray(camera);
  const sensor::RgbdFrame frame = renderer.renderRgbd(camera).frame;
  return estimateMoveToSee(images, &frame, kLayout, MoveToSeeParams{});
}

const Pose kCameraPose = lookAtPose(Vec3(0.0, 0.0, 1.0), Vec3(0.4, 0.0, 1.0));

TEST(MoveToSee, HalfHiddenTargetPointsAwayFromTheOccluder) {
  const MoveToSeeEstimate e = estimateFor(fruitScene(true), kCameraPose);
  ASSERT_TRUE(e.has_target) << e.reason;
  // Right cameras (col 2: −y) see more of the fruit than left ones.
  EXPECT_GT(e.objectives[5], e.objectives[4]);
  EXPECT_LT(e.objectives[3], e.objectives[4]);
  EXPECT_LT(e.gradient.y(), 0.0);                      // away from the board at +y
  EXPECT_GT(std::abs(e.gradient.y()), std::abs(e.gradient.z()));
  EXPECT_GT(e.delta, MoveToSeeParams{}.threshold);
  RecordProperty("delta", std::to_string(e.delta));
  // The step goes right and turns back onto the fruit's visible surface.
  ASSERT_TRUE(e.target_point.has_value());
  EXPECT_NEAR(e.target_point->x(), 0.4 - 0.035, 0.02);
  const Pose next = moveToSeeStep(kCameraPose, e, 0.05);
  EXPECT_NEAR((next.translation() - kCameraPose.translation()).norm(), 0.05, 1e-12);
  EXPECT_LT(next.translation().y(), 0.0);
  const Vec3 to_target = (*e.target_point - next.translation()).normalized();
  EXPECT_GT(next.linear().col(0).dot(to_target), 1.0 - 1e-9);
  // After the step the centre camera sees more of the fruit.
  const MoveToSeeEstimate after = estimateFor(fruitScene(true), next);
  ASSERT_TRUE(after.has_target);
  EXPECT_GT(after.objectives[4], e.objectives[4]);
}

TEST(MoveToSee, UnoccludedCentredTargetStaysBelowTheThreshold) {
  const MoveToSeeEstimate e = estimateFor(fruitScene(false), kCameraPose);
  ASSERT_TRUE(e.has_target) << e.reason;
  EXPECT_LT(e.delta, MoveToSeeParams{}.threshold);
  EXPECT_NEAR(e.gradient.y(), 0.0, 0.05 * e.gradient.norm() + 1e-9);  // symmetric: no side preferred
  EXPECT_NEAR(e.gradient.z(), 0.0, 0.05 * e.gradient.norm() + 1e-9);
  RecordProperty("delta", std::to_string(e.delta));
}

TEST(MoveToSee, NoTargetInTheCentreImageGivesNoGradient) {
  const Pose away = lookAtPose(Vec3(0.0, 0.0, 1.0), Vec3(0.0, 0.4, 1.0));  // fruit out of view
  const MoveToSeeEstimate e = estimateFor(fruitScene(false), away);
  EXPECT_FALSE(e.has_target);
  EXPECT_FALSE(e.reason.empty());
  EXPECT_EQ(e.delta, 0.0);
  EXPECT_TRUE(moveToSeeStep(away, e, 0.05).isApprox(away));
}

TEST(MoveToSee, OrbitStepGoesAroundTheTargetAtItsDistance) {
  const MoveToSeeEstimate e = estimateFor(fruitScene(true), kCameraPose);
  ASSERT_TRUE(e.has_target && e.target_point) << e.reason;
  const double distance = (*e.target_point - kCameraPose.translation()).norm();
  const Pose next = moveToSeeStep(kCameraPose, e, 0.05, StepMode::Orbit);
  EXPECT_NEAR((*e.target_point - next.translation()).norm(), distance, 1e-9);  // on the sphere
  // The chord of a 5 cm step at ~0.37 m: a little under 5 cm, never more.
  const double moved = (next.translation() - kCameraPose.translation()).norm();
  EXPECT_LE(moved, 0.05 + 1e-12);
  EXPECT_GT(moved, 0.049);
  EXPECT_LT(next.translation().y(), -0.04);  // sideways, away from the board
  const Vec3 to_target = (*e.target_point - next.translation()).normalized();
  EXPECT_GT(next.linear().col(0).dot(to_target), 1.0 - 1e-9);
  const MoveToSeeEstimate after = estimateFor(fruitScene(true), next);
  ASSERT_TRUE(after.has_target);
  EXPECT_GT(after.objectives[4], e.objectives[4]);
  // A gradient along the line of sight has nothing to go around: no move.
  MoveToSeeEstimate along = e;
  along.gradient_world = *e.target_point - kCameraPose.translation();
  EXPECT_TRUE(moveToSeeStep(kCameraPose, along, 0.05, StepMode::Orbit).isApprox(kCameraPose));
}

// Hand-drawn array images: the target (a red disc) where each camera must see it for a point
// 0.4 m ahead, and in the outer images a red speck at the target's centre pixel of the centre
// image. The paper's nearest-centre rule takes the speck; parallax matching takes the target.
TEST(MoveToSee, ParallaxMatchingFindsTheTargetWhereTheArrayMustSeeIt) {
  const sensor::CameraIntrinsics intrinsics = sensor::CameraIntrinsics::paperCamera();
  const Pose centre = lookAtPose(Vec3(0.0, 0.0, 1.0), Vec3(1.0, 0.0, 1.0));
  const Vec3 target = Vec3(0.4, 0.0, 1.0);
  sensor::ArrayImages images;
  for (int i = 0; i < sensor::kArrayCameras; ++i) {
    const auto k = static_cast<std::size_t>(i);
    images.poses[k] = kLayout.cameraPose(centre, i);
    cv::Mat image(intrinsics.height, intrinsics.width, CV_8UC3, cv::Scalar(0, 120, 0));
    const Eigen::Vector2d at = intrinsics.project(images.poses[k].inverse() * target);
    cv::circle(image, cv::Point(static_cast<int>(std::lround(at.x())), static_cast<int>(std::lround(at.y()))), 12,
               cv::Scalar(0, 0, 255), cv::FILLED);
    if (i != sensor::kArrayCenter) {
      cv::circle(image, cv::Point(static_cast<int>(intrinsics.cx), static_cast<int>(intrinsics.cy)), 5, cv::Scalar(0, 0, 255),
                 cv::FILLED);
      // Keep the speck apart from the disc (whose centre is 26–38 px off in the outer images).
      cv::circle(image, cv::Point(static_cast<int>(intrinsics.cx), static_cast<int>(intrinsics.cy)), 7, cv::Scalar(0, 120, 0), 2);
    }
    images.color[k] = image;
  }
  sensor::RgbdFrame depth;
  depth.camera_pose = centre;
  depth.intrinsics = intrinsics;
  depth.depth = cv::Mat(intrinsics.height, intrinsics.width, CV_32FC1, cv::Scalar(0.4f));
  MoveToSeeParams params;
  params.matching = TargetMatching::Parallax;
  const MoveToSeeEstimate parallax = estimateMoveToSee(images, &depth, kLayout, params);
  params.matching = TargetMatching::NearestCentre;
  const MoveToSeeEstimate nearest = estimateMoveToSee(images, &depth, kLayout, params);
  ASSERT_TRUE(parallax.has_target && nearest.has_target);
  for (int i = 0; i < sensor::kArrayCameras; ++i) {
    if (i == sensor::kArrayCenter) continue;
    const auto k = static_cast<std::size_t>(i);
    // The disc, seen from 1.5–3 cm nearer, is as large as in the centre image or a little larger.
    EXPECT_NEAR(parallax.objectives[k], parallax.objectives[4], 0.05 * parallax.objectives[4]) << i;
    EXPECT_LT(nearest.objectives[k], 0.3 * nearest.objectives[4]) << i;  // the speck
  }
  // All outer cameras agree with the centre: no gradient worth a step, unlike the speck's.
  EXPECT_LT(parallax.delta, MoveToSeeParams{}.threshold);
  EXPECT_GT(nearest.delta, MoveToSeeParams{}.threshold);
}

TEST(MoveToSee, NormalisationNamesAreChecked) {
  EXPECT_EQ(parseTargetMatching("parallax", "x"), TargetMatching::Parallax);
  EXPECT_EQ(parseTargetMatching("nearest-centre", "x"), TargetMatching::NearestCentre);
  EXPECT_THROW(parseTargetMatching("closest", "x"), InputError);
  EXPECT_EQ(parseStepMode("orbit", "x"), StepMode::Orbit);
  EXPECT_EQ(parseStepMode("gradient", "x"), StepMode::Gradient);
  EXPECT_THROW(parseStepMode("jump", "x"), InputError);
  EXPECT_EQ(parseDeltaNormalisation("relative", "x"), DeltaNormalisation::RelativeToCentre);
  EXPECT_EQ(parseDeltaNormalisation("image-fraction", "x"), DeltaNormalisation::ImageFraction);
  EXPECT_THROW(parseDeltaNormalisation("log", "x"), InputError);
}

}  // namespace
}  // namespace fruitcover::planning
