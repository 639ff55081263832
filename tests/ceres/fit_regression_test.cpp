// Regressions in the fit module found by the Ceres cross-check (the brief
// asks for them here; the fixes are in include/cpatch/fit/, commits "fit:").
#include <gtest/gtest.h>

#include "cpatch/fit/boundary_fit.hpp"

namespace cpatch {
namespace {

// A circular paraboloid or a sphere is symmetric about its normal, so the
// fit holds the frame's spin about the normal fixed at whatever the start
// gave it (a gauge freedom). The circle bound must therefore not depend on
// that spin: the same points seen in frames spun about z must get the same
// radius. Found because the fast solver and Ceres end with slightly
// different spins (their paths differ) and their circle radii differed by
// 1e-4 while the surfaces agreed to 1e-8.
TEST(FitBoundaryRegression, CircleRadiusDoesNotDependOnTheFrameSpin) {
  // An elongated cloud of points in the patch plane (3 cm by 1 cm), seen in
  // frames spun by several angles about the normal.
  const int n = 200;
  ArrayX<double> u(n), v(n);
  for (int i = 0; i < n; ++i) {
    const double a = 2 * kPi<double> * i / n, r = 0.3 + 0.7 * ((i * 37) % n) / double(n);
    u[i] = 0.03 * r * std::cos(a);
    v[i] = 0.01 * r * std::sin(a);
  }
  double first = 0;
  for (double spin_deg : {0.0, 25.0, 55.0, 90.0, 120.0}) {
    const double s = spin_deg * kPi<double> / 180;
    const ArrayX<double> x = std::cos(s) * u + std::sin(s) * v;
    const ArrayX<double> y = -std::sin(s) * u + std::cos(s) * v;
    for (SurfaceType type : {SurfaceType::kCircularParaboloid, SurfaceType::kSphere}) {
      const BoundaryFit<double> b = fit_boundary<double>(x, y, n, type, std::nullopt, 0.95);
      ASSERT_EQ(b.bound.type(), BoundType::kCircle);
      Vec2<double> lo = Vec2<double>::Zero(), hi = Vec2<double>::Zero();
      b.bound.extent(lo, hi);
      if (first == 0) first = hi.x();
      // The moments are sums of 200 products: equal to rounding.
      EXPECT_NEAR(hi.x(), first, 1e-12 * first) << "spin " << spin_deg << " deg, " << to_string(type);
    }
  }
}

}  // namespace
}  // namespace cpatch
