#include "cpatch/core/patch.hpp"

#include <gtest/gtest.h>

namespace cpatch {
namespace {

Patchd example_patch() {
  const auto pose = RigidTransformd::from_rotation_vector(Vec3d(0.3, -0.2, 0.9), Vec3d(0.1, -0.05, 1.0));
  return Patchd(Surface<double>::elliptic_paraboloid(20, 8), Bound<double>::ellipse(0.05, 0.03), pose);
}

TEST(Patch, CanonicalSwapKeepsTheGeometry) {
  const Patchd p = example_patch();
  const Patchd c = p.canonical();
  EXPECT_LE(std::abs(c.surface().kx()), std::abs(c.surface().ky()));
  // The same sensor-frame surface point, the same normal, the same containment.
  for (double x : {-0.03, 0.01}) {
    for (double y : {-0.02, 0.015}) {
      const Vec3d q = p.point_at(x, y);
      const Vec3d ql = c.to_local(q);
      EXPECT_NEAR(c.surface().implicit(ql), 0.0, 1e-14);
      EXPECT_LT((c.normal_at(ql.x(), ql.y()) - p.normal_at(x, y)).norm(), 1e-12);
      EXPECT_EQ(c.bound().contains(ql.x(), ql.y()), p.bound().contains(x, y));
    }
  }
}

TEST(Patch, FlipNegatesCurvatureAndKeepsPoints) {
  const Patchd p = example_patch();
  const Patchd f = p.flipped();
  EXPECT_EQ(f.surface().kx(), -p.surface().kx());
  EXPECT_LT((f.normal() + p.normal()).norm(), 1e-15);
  const Vec3d q = p.point_at(0.02, -0.01);
  EXPECT_NEAR(f.surface().implicit(f.to_local(q)), 0.0, 1e-14);
  // facing() turns the patch toward the viewpoint.
  const Vec3d view = p.center() - 1.0 * p.normal();
  EXPECT_GT(p.facing(view).normal().dot(view - p.center()), 0.0);
}

TEST(Patch, QuadNeedsAPlane) {
  EXPECT_THROW(Patchd(Surface<double>::circular_paraboloid(3), Bound<double>::convex_quad(1, 1, 1, 1, 1), {}),
               std::invalid_argument);
  EXPECT_NO_THROW(Patchd(Surface<double>::plane(), Bound<double>::convex_quad(1, 1, 1, 1, 1), {}));
}

TEST(Patch, BoundingBoxContainsSampledPatch) {
  const Patchd p = example_patch();
  const auto box = p.bounding_box();
  for (int i = -10; i <= 10; ++i) {
    for (int j = -10; j <= 10; ++j) {
      const double x = 0.05 * i / 10, y = 0.03 * j / 10;
      if (!p.bound().contains(x, y)) continue;
      EXPECT_TRUE(box.contains(p.point_at(x, y)));
    }
  }
}

}  // namespace
}  // namespace cpatch
