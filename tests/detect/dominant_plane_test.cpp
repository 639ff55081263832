#include "cpatch/detect/dominant_plane.hpp"

#include <gtest/gtest.h>

#include "detect/table_scenes.hpp"
#include "support/test_helpers.hpp"

namespace cpatch {
namespace {

using testing::axis_angle_deg;

using testing::NoiseModel;
using testing::Scene;
using testing::Table;

TEST(DominantPlane, FindsTheTableUnderClutterNoiseAndOutliers) {
  Scene s;
  Table t;
  t.add_to(s);
  for (int k = 0; k < 6; ++k) t.box(s, -0.3 + 0.12 * k, 0.05 * (k % 3), {0.04, 0.04, 0.06}, 0.2 * k, 20 + k);
  const OrganizedCloud cloud = s.render(NoiseModel{0.002, 0.05, 0.05, 6.0, 4});
  const DominantPlaneResult r = find_dominant_plane(OrganizedView::of(cloud));
  ASSERT_TRUE(r.ok()) << r.message;
  // With ~1e5 inliers of 2-3 mm noise the least-squares plane is good to
  // well under a tenth of a degree and a millimetre.
  EXPECT_LT(axis_angle_deg(r.plane.normal, t.normal), 0.2);
  EXPECT_NEAR(r.plane.signed_distance(t.origin), 0.0, 0.001);
  EXPECT_GT(r.plane.normal.dot(-t.origin), 0);  // faces the sensor
  EXPECT_GT(r.inliers, r.valid_points / 2);
  EXPECT_LT(r.rms_distance, 0.005);
  EXPECT_GT(r.iterations, 0);
}

TEST(DominantPlane, IsDeterministicAndHonoursTheMask) {
  Scene s;
  s.plane({0, 0, 2.0}, {0.2, 0, -1}, 1).rectangle({0, 0.1, 1.0}, {0, -1, -0.3}, {1, 0, 0}, 0.3, 0.2, 2);
  const OrganizedCloud cloud = s.render(NoiseModel{0.002, 0.0, 0.0, 6.0, 2});
  const OrganizedView view = OrganizedView::of(cloud);
  const DominantPlaneResult a = find_dominant_plane(view), b = find_dominant_plane(view);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a.plane.normal, b.plane.normal);
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_LT(axis_angle_deg(a.plane.normal, Vec3d(0.2, 0, -1).normalized()), 0.2);  // the wall is larger
  std::vector<std::uint8_t> mask(cloud.size());
  for (std::size_t i = 0; i < mask.size(); ++i) mask[i] = cloud.labels[i] == 2;
  const DominantPlaneResult m = find_dominant_plane(view, {}, mask);
  ASSERT_TRUE(m.ok()) << m.message;
  EXPECT_LT(axis_angle_deg(m.plane.normal, Vec3d(0, -1, -0.3).normalized()), 0.3);
}

TEST(DominantPlane, BadInput) {
  OrganizedCloud nan_cloud(640, 480);
  EXPECT_EQ(find_dominant_plane(OrganizedView::of(nan_cloud)).status, PlaneStatus::kTooFewPoints);
  OrganizedCloud row(640, 1);
  EXPECT_EQ(find_dominant_plane(OrganizedView::of(row)).status, PlaneStatus::kNotOrganized);
  // Collinear points: no plane hypothesis exists.
  OrganizedCloud line(64, 48);
  for (int v = 0; v < 48; ++v) {
    for (int u = 0; u < 64; ++u) line.at(u, v) = Vec3f(0.01f * (u + 64 * v), 0.f, 1.f);
  }
  DominantPlaneOptions o;
  o.min_inliers = 3;
  EXPECT_EQ(find_dominant_plane(OrganizedView::of(line), o).status, PlaneStatus::kNoPlane);
  // A sphere has no plane with enough inliers.
  Scene s;
  s.sphere({0, 0, 0.6}, 0.1, 1);
  const OrganizedCloud ball = s.render(NoiseModel{0.001, 0, 0, 6, 1});
  o.min_inliers = 20000;
  const DominantPlaneResult r = find_dominant_plane(OrganizedView::of(ball), o);
  EXPECT_EQ(r.status, PlaneStatus::kNoPlane);
  EXPECT_NE(r.message.find("inliers"), std::string::npos);
  std::vector<std::uint8_t> short_mask(3, 1);
  EXPECT_EQ(find_dominant_plane(OrganizedView::of(ball), {}, short_mask).status, PlaneStatus::kMaskSizeMismatch);
  DominantPlaneOptions bad;
  bad.confidence = 1.0;
  std::string why;
  EXPECT_FALSE(bad.validate(&why));
  EXPECT_NE(why.find("confidence"), std::string::npos);
  EXPECT_EQ(find_dominant_plane(OrganizedView::of(ball), bad).status, PlaneStatus::kInvalidOptions);
}

}  // namespace
}  // namespace cpatch
