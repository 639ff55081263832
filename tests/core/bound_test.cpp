#include "cpatch/core/bound.hpp"

#include <random>

#include <gtest/gtest.h>

namespace cpatch {
namespace {

// Monte Carlo area over the extent box: with 200k samples the standard error
// of the area fraction is below 0.12 %, so 1 % relative is a safe tolerance.
double monte_carlo_area(const Bound<double>& b) {
  Vec2<double> lo = Vec2<double>::Zero(), hi = Vec2<double>::Zero();
  b.extent(lo, hi);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(lo.x(), hi.x()), uy(lo.y(), hi.y());
  int inside = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) inside += b.contains(ux(rng), uy(rng)) ? 1 : 0;
  return (hi - lo).prod() * inside / n;
}

TEST(Bound, AreaAgreesWithContainment) {
  for (const auto& b : {Bound<double>::circle(0.04), Bound<double>::ellipse(0.03, 0.05), Bound<double>::rectangle(0.02, 0.04),
                        Bound<double>::convex_quad(0.03, 0.05, 0.02, 0.04, 1.2)}) {
    EXPECT_NEAR(monte_carlo_area(b) / b.area(), 1.0, 0.01) << to_string(b.type());
  }
}

TEST(Bound, BoundaryPointsLieOnTheBoundary) {
  for (const auto& b : {Bound<double>::circle(0.04), Bound<double>::ellipse(0.03, 0.05), Bound<double>::rectangle(0.02, 0.04),
                        Bound<double>::convex_quad(0.03, 0.05, 0.02, 0.04, 1.2)}) {
    for (int i = 0; i < 32; ++i) {
      const Vec2<double> p = b.boundary_point(i / 32.0);
      EXPECT_TRUE(b.contains(p * (1 - 1e-9))) << to_string(b.type());
      EXPECT_FALSE(b.contains(p * (1 + 1e-6))) << to_string(b.type());
    }
  }
}

TEST(Bound, FactoriesRejectBadSizes) {
  EXPECT_THROW(Bound<double>::circle(0.0), std::invalid_argument);
  EXPECT_THROW(Bound<double>::ellipse(0.1, -1.0), std::invalid_argument);
  EXPECT_THROW(Bound<double>::rectangle(std::nan(""), 1.0), std::invalid_argument);
  EXPECT_THROW(Bound<double>::convex_quad(1, 1, 1, 1, 3.5), std::invalid_argument);
}

TEST(Bound, MirroredQuadIsTheMirrorImage) {
  const auto b = Bound<double>::convex_quad(0.03, 0.05, 0.02, 0.04, 1.2);
  const auto m = b.mirrored_y();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.06, 0.06);
  for (int i = 0; i < 2000; ++i) {
    const double x = u(rng), y = u(rng);
    EXPECT_EQ(b.contains(x, y), m.contains(x, -y));
  }
}

}  // namespace
}  // namespace cpatch
