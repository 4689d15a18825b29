#include "fruitcover/core/error.hpp"
#include "fruitcover/planning/move_to_see.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/scene/scene.hpp"
#include "test_scenes.hpp"

#include <gtest/gtest.h>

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
  const sensor::RgbdFrame frame = renderer.renderRgbd(camera);
  return estimateMoveToSee(images, &frame, kLayout, MoveToSeeParams{});
}

const Pose kCamera = lookAtPose(Vec3(0.0, 0.0, 1.0), Vec3(0.4, 0.0, 1.0));

TEST(MoveToSee, HalfHiddenTargetPointsAwayFromTheOccluder) {
  const MoveToSeeEstimate e = estimateFor(fruitScene(true), kCamera);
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
  const Pose next = moveToSeeStep(kCamera, e, 0.05);
  EXPECT_NEAR((next.translation() - kCamera.translation()).norm(), 0.05, 1e-12);
  EXPECT_LT(next.translation().y(), 0.0);
  const Vec3 to_target = (*e.target_point - next.translation()).normalized();
  EXPECT_GT(next.linear().col(0).dot(to_target), 1.0 - 1e-9);
  // After the step the centre camera sees more of the fruit.
  const MoveToSeeEstimate after = estimateFor(fruitScene(true), next);
  ASSERT_TRUE(after.has_target);
  EXPECT_GT(after.objectives[4], e.objectives[4]);
}

TEST(MoveToSee, UnoccludedCentredTargetStaysBelowTheThreshold) {
  const MoveToSeeEstimate e = estimateFor(fruitScene(false), kCamera);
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

TEST(MoveToSee, NormalisationNamesAreChecked) {
  EXPECT_EQ(parseDeltaNormalisation("relative", "x"), DeltaNormalisation::RelativeToCentre);
  EXPECT_EQ(parseDeltaNormalisation("image-fraction", "x"), DeltaNormalisation::ImageFraction);
  EXPECT_THROW(parseDeltaNormalisation("log", "x"), InputError);
}

}  // namespace
}  // namespace fruitcover::planning
