#include "cpatch/core/surface.hpp"

#include <gtest/gtest.h>

namespace cpatch {
namespace {

TEST(Surface, FactoriesEnforceTheirInvariants) {
  EXPECT_THROW(Surface<double>::elliptic_paraboloid(1.0, -1.0), std::invalid_argument);
  EXPECT_THROW(Surface<double>::hyperbolic_paraboloid(1.0, 2.0), std::invalid_argument);
  EXPECT_THROW(Surface<double>::circular_paraboloid(0.0), std::invalid_argument);
  EXPECT_THROW(Surface<double>::sphere(std::nan("")), std::invalid_argument);
  EXPECT_THROW(Surface<double>::paraboloid(2.0, 0.0), std::invalid_argument);
  EXPECT_EQ(Surface<double>::paraboloid(0.0, 0.0).type(), SurfaceType::kPlane);
  EXPECT_EQ(Surface<double>::paraboloid(0.0, 3.0).type(), SurfaceType::kCylindricParaboloid);
  EXPECT_EQ(Surface<double>::paraboloid(3.0, 3.0).type(), SurfaceType::kCircularParaboloid);
  EXPECT_EQ(Surface<double>::paraboloid(-3.0, 2.0).type(), SurfaceType::kHyperbolicParaboloid);
  EXPECT_EQ(Surface<double>::paraboloid(1.0, 2.0).type(), SurfaceType::kEllipticParaboloid);
}

TEST(Surface, HeightLiesOnTheSurfaceForEveryType) {
  const Surface<double> all[] = {Surface<double>::plane(),
                                 Surface<double>::elliptic_paraboloid(8, 20),
                                 Surface<double>::hyperbolic_paraboloid(-5, 12),
                                 Surface<double>::cylindric_paraboloid(10),
                                 Surface<double>::circular_paraboloid(-7),
                                 Surface<double>::sphere(10),
                                 Surface<double>::circular_cylinder(-12)};
  for (const auto& s : all) {
    for (double x : {-0.04, 0.0, 0.03}) {
      for (double y : {-0.05, 0.0, 0.02}) {
        const Vec3d p = s.point_at(x, y);
        ASSERT_TRUE(p.allFinite()) << to_string(s.type());
        EXPECT_NEAR(s.implicit(p), 0.0, 1e-15) << to_string(s.type());
      }
    }
    EXPECT_NEAR(s.normal_at(0, 0).z(), 1.0, 1e-15);
  }
}

TEST(Surface, SphereHeightIsNanOutsideItsSilhouette) {
  const auto s = Surface<double>::sphere(10.0);  // radius 0.1 m
  EXPECT_TRUE(std::isnan(s.height(0.2, 0.0)));
  EXPECT_NEAR(s.height(0.1, 0.0), 0.1, 1e-12);
}

TEST(Surface, FlipNegatesCurvatures) {
  const auto s = Surface<double>::elliptic_paraboloid(3, 4).flipped();
  EXPECT_EQ(s.kx(), -3);
  EXPECT_EQ(s.ky(), -4);
  EXPECT_EQ(s.type(), SurfaceType::kEllipticParaboloid);
}

}  // namespace
}  // namespace cpatch
