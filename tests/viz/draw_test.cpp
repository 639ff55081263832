#include <gtest/gtest.h>

#include <cmath>

#include "cpatch/core/bound.hpp"
#include "cpatch/core/patch.hpp"
#include "cpatch/core/surface.hpp"
#include "cpatch/viz/draw.hpp"
#include "viz_test_support.hpp"

namespace cpatch::viz {
namespace {

using test::kBlack;
using test::kRed;
using test::count_not;

/// 200x200, f = 500 px, principal point at the centre pixel (100, 100).
PinholeIntrinsics camera() { return {500.0, 500.0, 100.0, 100.0, 200, 200}; }

/// A plane patch at depth z facing the camera (normal -z), with the given bound.
Patchd facing_patch(double z, const Bound<double>& bound) {
  Mat3d R;
  R << 1, 0, 0, 0, -1, 0, 0, 0, -1;  // local z = -sensor z (toward the camera), proper rotation
  return Patchd(Surface<double>::plane(), bound, {R, Vec3d(0, 0, z)});
}

TEST(DrawCircle3d, FrontoParallelCircleLandsOnExpectedPixels) {
  Image im(200, 200, kBlack);
  // r = 0.1 m at z = 1 m: 500 * 0.1 / 1 = 50 px about the principal point.
  const Circle3d c{Vec3d(0, 0, 1), Vec3d(0, 0, -1), 0.1};
  draw_circle_3d(im, camera(), c, {kRed, 2.0, 1.0f}, 180);
  for (const auto& [u, v] : {std::pair{150, 100}, {50, 100}, {100, 50}, {100, 150}}) EXPECT_EQ(im.at(u, v), kRed);
  // Points of the circle at 45 degrees: (100 +- 35.36, 100 +- 35.36).
  EXPECT_EQ(im.at(135, 135), kRed);
  EXPECT_EQ(im.at(65, 65), kRed);
  // Nothing inside or outside the ring beyond its width.
  EXPECT_EQ(im.at(100, 100), kBlack);
  EXPECT_EQ(im.at(146, 100), kBlack);
  EXPECT_EQ(im.at(154, 100), kBlack);
  // A 2 px ring of radius 50 has area 2 pi 50 * 2 = 628 px; the coverage-weighted pixel count
  // matches to a few percent (joints of the 180 segments blend twice).
  double area = 0.0;
  for (const Rgb8& p : im.pixels()) area += p.r / 255.0;
  EXPECT_NEAR(area, 2.0 * kPi<double> * 50.0 * 2.0, 40.0);
}

TEST(DrawCircle3d, TiltedCircleProjectsToEllipse) {
  Image im(200, 200, kBlack);
  // Normal tilted 60 degrees about the sensor y axis: the x extent shrinks to about cos 60 = 0.5.
  const double a = 60.0 * kPi<double> / 180.0;
  const Circle3d c{Vec3d(0, 0, 1), Vec3d(std::sin(a), 0, -std::cos(a)), 0.1};
  draw_circle_3d(im, camera(), c, {kRed, 1.0, 1.0f}, 360);
  EXPECT_EQ(im.at(100, 50), kRed);   // the y extent is unchanged (to the perspective's 0.3 px)
  EXPECT_EQ(im.at(100, 150), kRed);
  EXPECT_EQ(im.at(150, 100), kBlack);  // no longer reaches 50 px along x
  int max_u = 0;
  for (int v = 0; v < 200; ++v)
    for (int u = 0; u < 200; ++u)
      if (im.at(u, v) != kBlack) max_u = std::max(max_u, u);
  // The +x side of the circle is at x = 0.05, z = 1 + 0.0866: u = 100 + 500 * 0.05 / 1.0866 = 123.0
  // (the line's antialiased edge may touch the next pixel).
  EXPECT_NEAR(max_u, 123, 1);
}

TEST(DrawCircle3d, InvalidCircleDrawsNothing) {
  Image im(200, 200, kBlack);
  draw_circle_3d(im, camera(), Circle3d{Vec3d(0, 0, 1), Vec3d::Zero(), 0.1}, {kRed, 2.0, 1.0f});
  draw_circle_3d(im, camera(), Circle3d{Vec3d(0, 0, 1), Vec3d(0, 0, 1), -0.1}, {kRed, 2.0, 1.0f});
  draw_circle_3d(im, camera(), Circle3d{Vec3d(0, std::nan(""), 1), Vec3d(0, 0, 1), 0.1}, {kRed, 2.0, 1.0f});
  EXPECT_EQ(count_not(im, kBlack), 0);
}

TEST(Clipping, SegmentsBehindTheCameraAreCutAtTheNearPlane) {
  const PinholeIntrinsics K = camera();
  Vec2d a, b;
  EXPECT_FALSE(project_segment(K, Vec3d(0, 0, -1), Vec3d(0.2, 0, -0.5), &a, &b));  // wholly behind
  EXPECT_FALSE(project_segment(K, Vec3d(0, 0, 0), Vec3d(0.2, 0, 0), &a, &b));       // in the camera plane
  // From in front to behind: the far end moves to the near plane, on the same side it was.
  ASSERT_TRUE(project_segment(K, Vec3d(0.1, 0, 1), Vec3d(0.1, 0, -1), &a, &b));
  EXPECT_NEAR(a.x(), 150.0, 1e-9);
  EXPECT_TRUE(b.allFinite());
  EXPECT_NEAR(b.x(), 100.0 + 500.0 * 0.1 / kNearPlane_m, 1e-3);
  // Drawing it never wraps to the other side of the image.
  Image im(200, 200, kBlack);
  draw_segment_3d(im, K, Vec3d(0.1, 0, 1), Vec3d(0.1, 0, -1), {kRed, 1.0, 1.0f});
  for (int u = 0; u < 150; ++u) EXPECT_EQ(im.at(u, 100), kBlack) << u;
  for (int u = 150; u < 200; ++u) EXPECT_EQ(im.at(u, 100), kRed) << u;
  // Wholly behind: nothing, although a naive projection (x/z with z < 0) would land inside the image.
  Image behind(200, 200, kBlack);
  draw_segment_3d(behind, K, Vec3d(-0.1, 0, -1), Vec3d(0.1, 0, -1), {kRed, 1.0, 1.0f});
  EXPECT_EQ(count_not(behind, kBlack), 0);
}

TEST(Clipping, PolygonsAreCutAtTheNearPlane) {
  const PinholeIntrinsics K = camera();
  // A triangle with one vertex behind the camera: the clipped polygon has four vertices.
  const std::vector<Vec2d> p = project_polygon(K, {Vec3d(-0.1, 0, 1), Vec3d(0.1, 0, 1), Vec3d(0, 0.1, -1)});
  ASSERT_EQ(p.size(), 4u);
  for (const Vec2d& q : p) EXPECT_TRUE(q.allFinite());
  EXPECT_TRUE(project_polygon(K, {Vec3d(0, 0, -1), Vec3d(1, 0, -1), Vec3d(0, 1, -1)}).empty());
  EXPECT_TRUE(project_polygon(K, {Vec3d(0, 0, 1), Vec3d(std::nan(""), 0, 1), Vec3d(0, 1, 1)}).empty());
}

TEST(Patch, OutlineAndFillOfACircularPatch) {
  Image im(200, 200, kBlack);
  const Patchd patch = facing_patch(1.0, Bound<double>::circle(0.1));
  fill_patch(im, camera(), patch, kRed, 1.0f);
  EXPECT_EQ(im.at(100, 100), kRed);
  EXPECT_EQ(im.at(140, 100), kRed);
  EXPECT_EQ(im.at(153, 100), kBlack);
  // The inscribed 64-gon has area (64 / 2 pi) sin(2 pi / 64) pi 50^2 = 0.9984 pi 50^2 px.
  EXPECT_NEAR(count_not(im, kBlack), 0.9984 * kPi<double> * 2500.0, 40.0);
  Image outline(200, 200, kBlack);
  draw_patch_outline(outline, camera(), patch, {kRed, 1.5, 1.0f});
  EXPECT_EQ(outline.at(150, 100), kRed);
  EXPECT_EQ(outline.at(100, 100), kBlack);
}

TEST(Patch, RectangleBoundaryKeepsItsCorners) {
  const Patchd patch = facing_patch(2.0, Bound<double>::rectangle(0.1, 0.05));
  const std::vector<Vec3d> b = patch_boundary(patch, 16);
  int corners = 0;
  for (const Vec3d& p : b) corners += (std::abs(std::abs(p.x()) - 0.1) < 1e-12 && std::abs(std::abs(p.y()) - 0.05) < 1e-12);
  EXPECT_EQ(corners, 4);
  Image im(200, 200, kBlack);
  fill_patch(im, camera(), patch, kRed, 1.0f);
  // 0.2 x 0.1 m at 2 m: 50 x 25 px.
  EXPECT_NEAR(count_not(im, kBlack), 50 * 25, 50 + 25 + 1);
}

TEST(Frame, AxesPointTheRightWayInTheirColours) {
  Image im(200, 200, kBlack);
  FrameStyle fs;
  fs.axis_length_m = 0.1;  // 50 px at 1 m
  fs.letters = false;
  draw_frame(im, camera(), RigidTransformd{Mat3d::Identity(), Vec3d(0, 0, 1)}, fs);
  EXPECT_EQ(im.at(130, 100).r, 230);  // x right: red
  EXPECT_EQ(im.at(130, 100).g, 30);
  EXPECT_EQ(im.at(100, 130).g, 200);  // y down: green
  EXPECT_EQ(im.at(70, 100), kBlack);  // nothing to the left
  // Non-finite pose: nothing.
  Image none(200, 200, kBlack);
  RigidTransformd bad;
  bad.translation.x() = std::nan("");
  draw_frame(none, camera(), bad, fs);
  EXPECT_EQ(count_not(none, kBlack), 0);
}

}  // namespace
}  // namespace cpatch::viz
