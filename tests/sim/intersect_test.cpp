#include "cpatch/sim/intersect.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "cpatch/sim/detail/polynomial_roots.hpp"
#include "cpatch/sim/random.hpp"

namespace cpatch::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool hit_of(const Shape& s, const Vec3d& o, const Vec3d& d, Hit* h) { return intersect(s, o, d, 1e-9, kInf, h); }

TEST(PolynomialRoots, FindsCloseSimpleRootsOfAQuartic) {
  // (x - 1)(x - 2)(x - 2.0001)(x - 5): two roots 1e-4 apart.
  const double r[4] = {1.0, 2.0, 2.0001, 5.0};
  // Expand: coefficients c[0] + c[1] x + ... + c[4] x^4.
  double c[5] = {1, 0, 0, 0, 0};
  for (const double root : r) {
    double n[5] = {0, 0, 0, 0, 0};
    for (int i = 0; i < 4; ++i) {
      n[i + 1] += c[i];
      n[i] -= root * c[i];
    }
    for (int i = 0; i < 5; ++i) c[i] = n[i];
  }
  double out[5];
  ASSERT_EQ(detail::polynomial_roots_in<4>(c, 0.0, 10.0, 1e-13, out), 4);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(out[i], r[i], 1e-9);
  EXPECT_EQ(detail::polynomial_roots_in<4>(c, 2.5, 4.0, 1e-13, out), 0);  // none in the interval
  ASSERT_EQ(detail::polynomial_roots_in<4>(c, 1.5, 4.0, 1e-13, out), 2);
  EXPECT_NEAR(out[0], 2.0, 1e-9);
}

TEST(PolynomialRoots, QuadraticWithoutCancellation) {
  // x^2 - 1e8 x + 1: roots 1e-8 and 1e8; the naive formula loses the small one.
  const double c[3] = {1.0, -1e8, 1.0};
  double out[3];
  ASSERT_EQ(detail::quadratic_roots_in(c, 0.0, 1e9, out), 2);
  EXPECT_NEAR(out[0], 1e-8, 1e-20);
  EXPECT_NEAR(out[1], 1e8, 1e-6);
}

TEST(Intersect, RectangleAtKnownDistance) {
  const Rectangle s{0.5, 0.25};
  Hit h;
  ASSERT_TRUE(hit_of(s, Vec3d(0.1, 0.1, -2.0), Vec3d(0, 0, 1), &h));
  EXPECT_DOUBLE_EQ(h.t, 2.0);
  EXPECT_NEAR(std::abs(h.normal.z()), 1.0, 1e-15);
  EXPECT_FALSE(hit_of(s, Vec3d(0.1, 0.3, -2.0), Vec3d(0, 0, 1), &h));  // outside half_y
  EXPECT_FALSE(hit_of(s, Vec3d(0.0, 0.0, -2.0), Vec3d(1, 0, 0), &h));  // parallel
  EXPECT_FALSE(intersect(Shape(s), Vec3d(0, 0, -2), Vec3d(0, 0, 1), 1e-9, 1.5, &h));  // beyond t_max
  ASSERT_TRUE(hit_of(s, Vec3d(0, 0, 2.0), Vec3d(0, 0, -0.5), &h));  // non-unit direction: t scales
  EXPECT_DOUBLE_EQ(h.t, 4.0);
}

TEST(Intersect, BoxFacesFromOutsideAndInside) {
  const Box s{Vec3d(0.3, 0.2, 0.1)};
  Hit h;
  ASSERT_TRUE(hit_of(s, Vec3d(0.05, -0.05, -3.0), Vec3d(0, 0, 1), &h));
  EXPECT_NEAR(h.t, 2.9, 1e-12);
  EXPECT_NEAR(std::abs(h.normal.z()), 1.0, 1e-15);
  ASSERT_TRUE(hit_of(s, Vec3d(-2.0, 0.0, 0.0), Vec3d(1, 0, 0), &h));
  EXPECT_NEAR(h.t, 1.7, 1e-12);
  EXPECT_NEAR(std::abs(h.normal.x()), 1.0, 1e-15);
  ASSERT_TRUE(hit_of(s, Vec3d(0, 0, 0), Vec3d(0, 1, 0), &h));  // from inside: the exit face
  EXPECT_DOUBLE_EQ(h.t, 0.2);
  EXPECT_FALSE(hit_of(s, Vec3d(0.31, 0.0, -3.0), Vec3d(0, 0, 1), &h));
  // Diagonal ray onto the +x+y+z corner region: hits the face it enters first.
  ASSERT_TRUE(hit_of(s, Vec3d(1.3, 1.2, 1.1), Vec3d(-1, -1, -1), &h));
  EXPECT_NEAR(h.t, 1.0, 1e-12);
}

TEST(Intersect, SphereCentralOffsetInsideAndTangent) {
  const Sphere s{0.5};
  Hit h;
  ASSERT_TRUE(hit_of(s, Vec3d(0, 0, -3), Vec3d(0, 0, 1), &h));
  EXPECT_DOUBLE_EQ(h.t, 2.5);
  ASSERT_TRUE(hit_of(s, Vec3d(0.3, 0, -3), Vec3d(0, 0, 1), &h));
  EXPECT_NEAR(h.t, 3.0 - 0.4, 1e-12);  // sqrt(0.25 - 0.09) = 0.4
  EXPECT_NEAR(h.normal.norm(), 1.0, 1e-12);
  ASSERT_TRUE(hit_of(s, Vec3d(0, 0, 0), Vec3d(1, 0, 0), &h));  // inside: the far side
  EXPECT_DOUBLE_EQ(h.t, 0.5);
  EXPECT_FALSE(hit_of(s, Vec3d(0.5000001, 0, -3), Vec3d(0, 0, 1), &h));
}

TEST(Intersect, CylinderSideCapsAndOpenEnds) {
  const Cylinder closed{0.1, 0.2, true, true};
  Hit h;
  ASSERT_TRUE(hit_of(closed, Vec3d(-2, 0, 0.05), Vec3d(1, 0, 0), &h));  // side
  EXPECT_NEAR(h.t, 1.9, 1e-12);
  EXPECT_NEAR(std::abs(h.normal.x()), 1.0, 1e-12);
  ASSERT_TRUE(hit_of(closed, Vec3d(0.05, 0, 2), Vec3d(0, 0, -1), &h));  // top cap
  EXPECT_NEAR(h.t, 1.8, 1e-12);
  EXPECT_FALSE(hit_of(closed, Vec3d(-2, 0, 0.21), Vec3d(1, 0, 0), &h));  // above the side
  const Cylinder open_top{0.1, 0.2, true, false};
  // Down through the open top at a slant: meets the inside of the wall.
  ASSERT_TRUE(hit_of(open_top, Vec3d(0.0, 0, 1.2), Vec3d(0.1, 0, -1), &h));
  EXPECT_NEAR(h.t, 1.0, 1e-12);  // x = 0.1 at z = 0.2
  ASSERT_TRUE(hit_of(open_top, Vec3d(0.02, 0, 1.2), Vec3d(0, 0, -1), &h));  // onto the bottom, inside
  EXPECT_NEAR(h.t, 1.4, 1e-12);
  const Cylinder tube{0.1, 0.2, false, false};
  EXPECT_FALSE(hit_of(tube, Vec3d(0.0, 0, 1.2), Vec3d(0, 0, -1), &h));  // along the axis of an open tube
}

TEST(Intersect, DiskAndAnnulus) {
  Hit h;
  ASSERT_TRUE(hit_of(Disk{0.2, 0.0}, Vec3d(0.1, 0.1, 1), Vec3d(0, 0, -1), &h));
  EXPECT_DOUBLE_EQ(h.t, 1.0);
  EXPECT_FALSE(hit_of(Disk{0.2, 0.1}, Vec3d(0.05, 0, 1), Vec3d(0, 0, -1), &h));  // in the hole
  EXPECT_TRUE(hit_of(Disk{0.2, 0.1}, Vec3d(0.15, 0, 1), Vec3d(0, 0, -1), &h));
  EXPECT_FALSE(hit_of(Disk{0.2, 0.1}, Vec3d(0.21, 0, 1), Vec3d(0, 0, -1), &h));
}

TEST(Intersect, SphericalCapIsABowl) {
  const SphericalCap bowl{0.1, 0.0};  // the lower hemisphere
  Hit h;
  ASSERT_TRUE(hit_of(bowl, Vec3d(0, 0, 2), Vec3d(0, 0, -1), &h));  // from above: the inside bottom
  EXPECT_NEAR(h.t, 2.1, 1e-12);
  ASSERT_TRUE(hit_of(bowl, Vec3d(0, 0, -2), Vec3d(0, 0, 1), &h));  // from below: the outside bottom
  EXPECT_NEAR(h.t, 1.9, 1e-12);
  EXPECT_FALSE(hit_of(bowl, Vec3d(-2, 0, 0.05), Vec3d(1, 0, 0), &h));  // above the rim
}

TEST(Intersect, TorusAlongKnownRays) {
  const double R = 0.15, r = 0.02;
  const Torus s{R, r, 2.0 * kPi<double>};
  Hit h;
  ASSERT_TRUE(hit_of(s, Vec3d(R, 0, -2), Vec3d(0, 0, 1), &h));  // onto the top of the tube
  EXPECT_NEAR(h.t, 2.0 - r, 1e-10);
  EXPECT_NEAR(std::abs(h.normal.z()), 1.0, 1e-9);
  // Straight down onto the top of the tube all round: the hit point lies on
  // the slab |z| <= r's boundary, where f is zero to rounding (regression:
  // with FMA contraction these rays were lost before the clip margin).
  for (int k = 0; k < 64; ++k) {
    const double a = 0.1 * k;
    ASSERT_TRUE(hit_of(s, Vec3d(R * std::cos(a), R * std::sin(a), 2), Vec3d(0, 0, -1), &h)) << a;
    EXPECT_NEAR(h.t, 2.0 - r, 1e-9);
  }
  EXPECT_FALSE(hit_of(s, Vec3d(0, 0, -2), Vec3d(0, 0, 1), &h));  // through the hole
  ASSERT_TRUE(hit_of(s, Vec3d(-2, 0, 0), Vec3d(1, 0, 0), &h));  // edge-on, in the ring plane
  EXPECT_NEAR(h.t, 2.0 - R - r, 1e-10);
  ASSERT_TRUE(hit_of(s, Vec3d(0, 0, 0), Vec3d(1, 0, 0), &h));  // from the centre: the inner equator
  EXPECT_NEAR(h.t, R - r, 1e-10);
  // Oblique ray through the tube's centre circle point (R cos a, R sin a, 0):
  // the first hit is on the sphere of radius r around that point, at
  // distance |o - c| - r when the ray passes through the point itself.
  const Vec3d c(R * std::cos(0.7), R * std::sin(0.7), 0.0), o(0.4, -0.9, 1.3);
  ASSERT_TRUE(hit_of(s, o, c - o, &h));
  const Vec3d p = o + h.t * (c - o);
  EXPECT_NEAR(std::hypot(std::hypot(p.x(), p.y()) - R, p.z()), r, 1e-10);
}

TEST(Intersect, TorusThinGrazingHitsAreFound) {
  const double R = 0.15, r = 0.02;
  const Torus s{R, r, 2.0 * kPi<double>};
  Hit h;
  // Parallel to the ring plane just below the top of the tube: the ray dips
  // 1e-9 m into it; the chord is 2 sqrt(r^2 - z^2) ~ 13 um long.
  for (const double depth : {1e-6, 1e-8, 1e-9}) {
    const double z = r - depth, half = std::sqrt(r * r - z * z);
    ASSERT_TRUE(hit_of(s, Vec3d(-2, 0, z), Vec3d(1, 0, 0), &h)) << depth;
    EXPECT_NEAR(h.t, 2.0 - R - half, 1e-9) << depth;
  }
  EXPECT_FALSE(hit_of(s, Vec3d(-2, 0, r + 1e-9), Vec3d(1, 0, 0), &h));
}

TEST(Intersect, PartialTorusKeepsItsSweepOnly) {
  const Torus quarter{0.15, 0.02, 0.5 * kPi<double>};  // angles [0, 90] deg from +x toward +y
  Hit h;
  const auto down_at = [](double a) { return Vec3d(0.15 * std::cos(a), 0.15 * std::sin(a), 1.0); };
  EXPECT_TRUE(hit_of(quarter, down_at(0.4), Vec3d(0, 0, -1), &h));
  EXPECT_FALSE(hit_of(quarter, down_at(2.4), Vec3d(0, 0, -1), &h));
  EXPECT_FALSE(hit_of(quarter, down_at(-0.4), Vec3d(0, 0, -1), &h));
}

/// First crossing of the torus's signed distance along o + s u (u unit) by
/// sphere tracing, which never steps over the surface; -1 when it misses.
/// *closest gets the smallest distance seen (for near-tangent rays).
double sphere_trace_torus(const Torus& s, const Vec3d& o, const Vec3d& u, double* closest) {
  auto sdf = [&](const Vec3d& p) { return std::hypot(std::hypot(p.x(), p.y()) - s.ring_radius, p.z()) - s.tube_radius; };
  double t = 0.0;
  *closest = kInf;
  for (int i = 0; i < 200000 && t < 10.0; ++i) {
    const double d = sdf(o + t * u);
    *closest = std::min(*closest, d);
    if (d < 1e-12) return t;
    t += d;
  }
  return -1.0;
}

TEST(Intersect, TorusAgreesWithSphereTracingOnRandomRays) {
  // Sphere tracing is an independent, conservative reference: it converges
  // to the first hit and cannot skip a thin one. Rays are aimed at random
  // points near the torus from random directions, so many graze the tube.
  const Torus s{0.12, 0.025, 2.0 * kPi<double>};
  Rng rng(31);
  int hits = 0, grazing = 0;
  for (int i = 0; i < 3000; ++i) {
    const Vec3d dir = Vec3d(rng.normal(), rng.normal(), rng.normal()).normalized();
    const Vec3d target(rng.uniform(-0.16, 0.16), rng.uniform(-0.16, 0.16), rng.uniform(-0.03, 0.03));
    const Vec3d o = target - 2.0 * dir;
    double closest = 0.0;
    const double t_ref = sphere_trace_torus(s, o, dir, &closest);
    Hit h;
    const bool hit = hit_of(s, o, dir, &h);
    if (t_ref < 0.0) {
      EXPECT_FALSE(hit) << "ray " << i << " misses by " << closest;
      continue;
    }
    // Where the reference's hit is a tangency within 1e-9 m, a miss is fine.
    if (!hit && closest > -1e-9) {
      ++grazing;
      continue;
    }
    ASSERT_TRUE(hit) << "ray " << i;
    EXPECT_NEAR(h.t, t_ref, 1e-8) << "ray " << i;
    ++hits;
  }
  EXPECT_GT(hits, 1000);
  EXPECT_LT(grazing, 5);
}

TEST(Shapes, ValidateNamesTheField) {
  std::string why;
  EXPECT_FALSE(validate(Shape(Torus{0.1, 0.2, 1.0}), &why));
  EXPECT_NE(why.find("Torus.tube_radius"), std::string::npos) << why;
  EXPECT_FALSE(validate(Shape(Sphere{-1.0}), &why));
  EXPECT_NE(why.find("Sphere.radius"), std::string::npos) << why;
  EXPECT_FALSE(validate(Shape(Box{Vec3d(0.1, std::nan(""), 0.1)}), &why));
  EXPECT_NE(why.find("Box.half_extents.y"), std::string::npos) << why;
  EXPECT_FALSE(validate(Shape(Disk{0.1, 0.1}), &why));
  EXPECT_NE(why.find("Disk.inner_radius"), std::string::npos) << why;
  EXPECT_FALSE(validate(Shape(SphericalCap{0.1, -0.2}), &why));
  EXPECT_NE(why.find("SphericalCap.cut_z"), std::string::npos) << why;
  EXPECT_FALSE(validate(Shape(Cylinder{0.1, 0.0, true, true}), &why));
  EXPECT_NE(why.find("Cylinder.half_length"), std::string::npos) << why;
  EXPECT_FALSE(validate(Shape(Rectangle{0.0, 1.0}), &why));
  EXPECT_NE(why.find("Rectangle.half_x"), std::string::npos) << why;
  EXPECT_FALSE(validate(Shape(Torus{0.2, 0.05, 7.0}), &why));
  EXPECT_NE(why.find("Torus.sweep_rad"), std::string::npos) << why;
  EXPECT_TRUE(validate(Shape(Torus{0.2, 0.05, 1.0}), &why));
}

TEST(Shapes, LocalBoundsContainTheSurface) {
  const SphericalCap shallow{0.1, -0.06};  // rim radius 0.08
  const LocalBounds b = local_bounds(Shape(shallow));
  EXPECT_NEAR(b.hi.x(), 0.08, 1e-12);
  EXPECT_NEAR(b.hi.z(), -0.06, 1e-12);
  EXPECT_NEAR(b.lo.z(), -0.1, 1e-12);
  const LocalBounds t = local_bounds(Shape(Torus{0.2, 0.05, 1.0}));
  EXPECT_NEAR(t.hi.x(), 0.25, 1e-12);
  EXPECT_NEAR(t.hi.z(), 0.05, 1e-12);
}

}  // namespace
}  // namespace cpatch::sim
