#include <gtest/gtest.h>

#include <cmath>

#include "cpatch/core/bound.hpp"
#include "cpatch/core/surface.hpp"
#include "cpatch/viz/overlay.hpp"

namespace cpatch::viz {
namespace {

const Rgb8 kGrey{128, 128, 128};

Patchd facing_patch(const Vec3d& centre, double radius) {
  Mat3d R;
  R << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  return Patchd(Surface<double>::plane(), Bound<double>::circle(radius), {R, centre});
}

OverlayScene scene() {
  OverlayScene s;
  s.circles.push_back(Circle3d{Vec3d(0, 0, 1), Vec3d(0, 0, -1), 0.15});
  s.patches.push_back({facing_patch(Vec3d(-0.1, 0, 1), 0.03), PatchStatus::kRejectedCurvature, 4});
  s.patches.push_back({facing_patch(Vec3d(0.1, 0, 1), 0.03), PatchStatus::kSelected, 7});
  s.patches.push_back({facing_patch(Vec3d(0, 0.1, 1), 0.03), PatchStatus::kAccepted, -1});
  RigidTransformd grasp;
  grasp.translation = Vec3d(0.1, 0, 1);
  s.T_sensor_grasp = grasp;
  s.title = "valve 1.00 m";
  return s;
}

TEST(DrawOverlay, PatchesCarryTheirStatusColours) {
  Image im(640, 480, kGrey);
  OverlayOptions o;
  o.legend = false;
  std::string why;
  ASSERT_TRUE(draw_overlay(im, PinholeIntrinsics::kinect_vga(), scene(), o, &why)) << why;
  // Inside the rejected patch (centre u = 319.5 - 52.5 = 267): grey mixed toward yellow by fill_alpha.
  const Rgb8 expect = mix(kGrey, status_colour(PatchStatus::kRejectedCurvature), o.fill_alpha);
  EXPECT_EQ(im.at(267, 249), expect);
  // The accepted patch below the centre (v = 239.5 + 52.5 = 292).
  EXPECT_EQ(im.at(312, 292), mix(kGrey, status_colour(PatchStatus::kAccepted), o.fill_alpha));
  // The selected patch's outline, 15.75 px above its centre (239.5 - 15.75 = 223.75).
  EXPECT_EQ(im.at(372, 224), status_colour(PatchStatus::kSelected));
  // The grasp frame's x axis (red) runs right from the selected patch centre, over its fill.
  EXPECT_EQ(im.at(395, 240).r, 230);
  // The detected circle, dashed over the patches: of its 96 samples, the three of every four that
  // begin or end a dash are white; the fourth lies mid-gap, 5 px from either dash.
  const Circle3d circle = scene().circles[0];
  int on_dash = 0, in_gap = 0;
  const std::vector<Vec3d> samples = circle_points(circle, 96);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const Vec2d q = PinholeIntrinsics::kinect_vga().project(samples[k]);
    const bool w = im.at(static_cast<int>(std::lround(q.x())), static_cast<int>(std::lround(q.y()))) == Rgb8{255, 255, 255};
    (k % 4 == 3 ? in_gap : on_dash) += w ? 1 : 0;
  }
  // Rounding to the nearest pixel centre may put a sample up to 0.7 px off the 2 px line, where
  // the antialiased coverage is below 1: allow a few of the 72.
  EXPECT_GE(on_dash, 64);
  EXPECT_EQ(in_gap, 0);
  // Its centre dot.
  EXPECT_EQ(im.at(320, 240), (Rgb8{255, 255, 255}));
  // Far from everything: untouched.
  EXPECT_EQ(im.at(600, 50), kGrey);
}

TEST(DrawOverlay, LegendListsPresentStatusesOnly) {
  Image with(640, 480, kGrey), without(640, 480, kGrey);
  OverlayOptions o;
  ASSERT_TRUE(draw_overlay(with, PinholeIntrinsics::kinect_vga(), scene(), o));
  o.legend = false;
  ASSERT_TRUE(draw_overlay(without, PinholeIntrinsics::kinect_vga(), scene(), o));
  // Swatches in the order of PatchStatus: selected, accepted, rejected_curvature, then the circle.
  EXPECT_EQ(with.at(15, 15), status_colour(PatchStatus::kSelected));
  EXPECT_EQ(with.at(15, 26), status_colour(PatchStatus::kAccepted));
  EXPECT_EQ(with.at(15, 37), status_colour(PatchStatus::kRejectedCurvature));
  EXPECT_EQ(with.at(15, 48), (Rgb8{255, 255, 255}));
  EXPECT_NE(with.at(15, 70), with.at(15, 48));  // four entries only: the box ends above
  EXPECT_EQ(without.at(15, 15), kGrey);
}

TEST(DrawOverlay, RejectsBadInputAndLeavesTheImage) {
  const Image blank(64, 48, kGrey);
  Image im = blank;
  std::string why;
  OverlayOptions o;
  o.fill_alpha = 1.5f;
  EXPECT_FALSE(draw_overlay(im, PinholeIntrinsics::kinect_vga(), scene(), o, &why));
  EXPECT_NE(why.find("fill_alpha"), std::string::npos) << why;
  o = {};
  o.text_scale = 0;
  EXPECT_FALSE(draw_overlay(im, PinholeIntrinsics::kinect_vga(), scene(), o, &why));
  PinholeIntrinsics K;
  K.fx = -1;
  EXPECT_FALSE(draw_overlay(im, K, scene(), {}, &why));
  OverlayScene s = scene();
  s.circles[0].radius = std::nan("");
  EXPECT_FALSE(draw_overlay(im, PinholeIntrinsics::kinect_vga(), s, {}, &why));
  EXPECT_NE(why.find("circle 0"), std::string::npos) << why;
  s = scene();
  s.T_sensor_grasp->translation.z() = INFINITY;
  EXPECT_FALSE(draw_overlay(im, PinholeIntrinsics::kinect_vga(), s, {}, &why));
  EXPECT_EQ(im.pixels(), blank.pixels());
  // An empty scene draws nothing; an empty image is fine.
  EXPECT_TRUE(draw_overlay(im, PinholeIntrinsics::kinect_vga(), OverlayScene{}, {}, &why));
  EXPECT_EQ(im.pixels(), blank.pixels());
  Image empty;
  EXPECT_TRUE(draw_overlay(empty, PinholeIntrinsics::kinect_vga(), scene(), {}, &why));
}

TEST(DrawOverlay, PatchesBehindTheCameraAreClipped) {
  Image im(640, 480, kGrey);
  OverlayScene s;
  s.patches.push_back({facing_patch(Vec3d(0, 0, -1), 0.05), PatchStatus::kAccepted, 3});
  s.circles.push_back(Circle3d{Vec3d(0, 0, -1), Vec3d(0, 0, 1), 0.2});
  OverlayOptions o;
  o.legend = false;
  ASSERT_TRUE(draw_overlay(im, PinholeIntrinsics::kinect_vga(), s, o));
  for (const Rgb8& p : im.pixels()) ASSERT_EQ(p, kGrey);
}

}  // namespace
}  // namespace cpatch::viz
