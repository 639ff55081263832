// Pinhole projection and back-projection of the organized grid.
#include <gtest/gtest.h>

#include <string>

#include "cpatch/sensor/pinhole_intrinsics.hpp"

namespace cpatch {
namespace {

TEST(PinholeIntrinsics, ProjectInvertsBackProject) {
  const auto k = PinholeIntrinsics::kinect_vga();
  for (double u : {0.0, 100.25, 319.5, 639.0}) {
    for (double v : {0.0, 239.5, 479.0}) {
      for (double z : {0.4, 1.0, 3.7}) {
        const Vec3<double> p = k.back_project(u, v, z);
        EXPECT_DOUBLE_EQ(p.z(), z);
        const Vec2<double> uv = k.project(p);
        EXPECT_NEAR(uv.x(), u, 1e-9);
        EXPECT_NEAR(uv.y(), v, 1e-9);
        // The ray through the pixel points at the back-projected point.
        EXPECT_NEAR(k.ray(u, v).dot(p.normalized()), 1.0, 1e-12);
      }
    }
  }
}

TEST(PinholeIntrinsics, PrincipalPointIsTheOpticalAxis) {
  const auto k = PinholeIntrinsics::kinect_vga();
  const Vec3<double> r = k.ray(k.cx, k.cy);
  EXPECT_NEAR((r - Vec3<double>::UnitZ()).norm(), 0.0, 1e-15);
}

TEST(PinholeIntrinsics, ValidateRejectsBadFields) {
  std::string why;
  PinholeIntrinsics k;
  EXPECT_TRUE(k.validate(&why));
  k.fx = 0;
  EXPECT_FALSE(k.validate(&why));
  EXPECT_NE(why.find("fx"), std::string::npos) << why;
  k = {};
  k.cy = NAN;
  EXPECT_FALSE(k.validate(&why));
  EXPECT_NE(why.find("principal point"), std::string::npos) << why;
  k = {};
  k.width = 0;
  EXPECT_FALSE(k.validate(&why));
  EXPECT_NE(why.find("0x480"), std::string::npos) << why;
}

}  // namespace
}  // namespace cpatch
