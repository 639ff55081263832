#include "cpatch/cloud/intrinsics_estimation.hpp"

#include <random>

#include <gtest/gtest.h>

#include "cloud/synthetic_scene.hpp"

namespace cpatch {
namespace {

using testing::NoiseModel;
using testing::Scene;

PinholeIntrinsics odd_intrinsics() {
  PinholeIntrinsics k;
  k.fx = 570.3;
  k.fy = 568.1;
  k.cx = 314.2;
  k.cy = 241.7;
  return k;
}

TEST(EstimateIntrinsics, RecoversAPinholeFromNoisyPoints) {
  Scene scene(odd_intrinsics());
  scene.plane({0, 0, 2.0}, {0.2, -0.3, -1}, 1).sphere({0.1, 0, 1.2}, 0.15, 2);
  // Depth noise moves points along their rays, so the projection stays exact.
  const OrganizedCloud cloud = scene.render(NoiseModel{0.003, 0.2, 0.0, 6.0, 7});
  const IntrinsicsEstimate e = estimate_intrinsics(OrganizedView::of(cloud));
  ASSERT_TRUE(e.ok()) << e.message;
  // float coordinates carry ~1e-7 relative error: 1e-3 px is far above that.
  EXPECT_NEAR(e.intrinsics.fx, 570.3, 1e-2);
  EXPECT_NEAR(e.intrinsics.fy, 568.1, 1e-2);
  EXPECT_NEAR(e.intrinsics.cx, 314.2, 1e-2);
  EXPECT_NEAR(e.intrinsics.cy, 241.7, 1e-2);
  EXPECT_LT(e.rms_error_px, 1e-2);
  EXPECT_EQ(e.intrinsics.width, 640);
  EXPECT_GT(e.points_used, 1000u);
}

TEST(EstimateIntrinsics, AcceptsLateralPixelNoise) {
  // Pixel positions off by N(0, 0.45 px) on u and v, as the simulator's
  // harsh sensor: the fit stays near the truth and the cloud is accepted.
  Scene scene(odd_intrinsics());
  scene.plane({0, 0, 2.0}, {0.2, -0.3, -1}, 1);
  OrganizedCloud cloud = scene.render();
  std::mt19937_64 rng(3);
  std::normal_distribution<float> px(0.f, 0.45f);
  for (auto& p : cloud.points) {
    if (!p.allFinite()) continue;
    p.x() += p.z() / 570.3f * px(rng);
    p.y() += p.z() / 568.1f * px(rng);
  }
  const IntrinsicsEstimate e = estimate_intrinsics(OrganizedView::of(cloud));
  ASSERT_TRUE(e.ok()) << e.message;
  EXPECT_GT(e.rms_error_px, 0.5);  // what max_rms_px = 0.5 refused
  EXPECT_NEAR(e.intrinsics.fx, 570.3, 1.0);
  EXPECT_NEAR(e.intrinsics.cy, 241.7, 1.0);
}

TEST(EstimateIntrinsics, IgnoresAFewEditedPoints) {
  Scene scene;
  scene.plane({0, 0, 1.5}, {0, 0, -1}, 1);
  OrganizedCloud cloud = scene.render();
  for (int i = 0; i < 200; ++i) cloud.points[std::size_t(i) * 997 % cloud.size()] += Vec3f(0.3f, -0.2f, 0.f);
  const IntrinsicsEstimate e = estimate_intrinsics(OrganizedView::of(cloud));
  ASSERT_TRUE(e.ok()) << e.message;
  EXPECT_NEAR(e.intrinsics.fx, 525.0, 1e-2);
  EXPECT_NEAR(e.intrinsics.cy, 239.5, 1e-2);
}

TEST(EstimateIntrinsics, RejectsATransformedCloud) {
  Scene scene;
  scene.plane({0, 0, 1.5}, {0.3, 0, -1}, 1);
  OrganizedCloud cloud = scene.render();
  const Mat3f r = Eigen::AngleAxisf(0.4f, Vec3f::UnitY()).toRotationMatrix();
  for (auto& p : cloud.points) p = r * p + Vec3f(0.5f, 0, 0);
  const IntrinsicsEstimate e = estimate_intrinsics(OrganizedView::of(cloud));
  EXPECT_EQ(e.status, IntrinsicsStatus::kNotPinhole) << e.message;
  EXPECT_FALSE(e.message.empty());
}

TEST(EstimateIntrinsics, RejectsAMirroredGrid) {
  Scene scene;
  scene.plane({0, 0, 1.5}, {0, 0, -1}, 1);
  OrganizedCloud cloud = scene.render();
  for (auto& p : cloud.points) p.y() = -p.y();  // rows run against +y
  EXPECT_EQ(estimate_intrinsics(OrganizedView::of(cloud)).status, IntrinsicsStatus::kNotPinhole);
}

TEST(EstimateIntrinsics, BadInput) {
  OrganizedCloud all_nan(640, 480);
  EXPECT_EQ(estimate_intrinsics(OrganizedView::of(all_nan)).status, IntrinsicsStatus::kTooFewPoints);
  OrganizedCloud row(100, 1);
  EXPECT_EQ(estimate_intrinsics(OrganizedView::of(row)).status, IntrinsicsStatus::kNotOrganized);
  EXPECT_EQ(estimate_intrinsics(OrganizedView{}).status, IntrinsicsStatus::kNotOrganized);
  // Valid points in a single column: no spread in x/z.
  OrganizedCloud column(640, 480);
  for (int v = 0; v < 480; ++v) column.at(100, v) = Vec3f(-0.42f, (v - 239.5f) / 525.f, 1.f);
  IntrinsicsEstimationOptions every_pixel;
  every_pixel.sample_step = 1;
  EXPECT_EQ(estimate_intrinsics(OrganizedView::of(column), every_pixel).status, IntrinsicsStatus::kDegenerate);
  IntrinsicsEstimationOptions bad;
  bad.max_rms_px = -1;
  std::string why;
  EXPECT_FALSE(bad.validate(&why));
  EXPECT_NE(why.find("max_rms_px"), std::string::npos);
  EXPECT_EQ(estimate_intrinsics(OrganizedView::of(column), bad).status, IntrinsicsStatus::kInvalidOptions);
}

}  // namespace
}  // namespace cpatch
