#include "cpatch/core/closest_point.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "support/test_helpers.hpp"

namespace cpatch {
namespace {

// ---- Brute force -----------------------------------------------------------
// A dense grid over a parametrisation of the whole surface, then local
// refinement of the best grid candidates, all in double.

/// Surface point at parameters (a, b): the graph (x, y) for paraboloids,
/// (polar, azimuth) angles for spheres, (angle, x) for cylinders.
Vec3d surface_param(const Surface<double>& s, double a, double b) {
  switch (s.type()) {
    case SurfaceType::kSphere: {
      const double k = s.kx(), R = 1 / std::abs(k);
      return {R * std::sin(a) * std::cos(b), R * std::sin(a) * std::sin(b), 1 / k + R * std::cos(a)};
    }
    case SurfaceType::kCircularCylinder: {
      const double k = s.ky(), R = 1 / std::abs(k);
      return {b, R * std::sin(a), 1 / k + R * std::cos(a)};
    }
    default: return {a, b, 0.5 * (s.kx() * a * a + s.ky() * b * b)};
  }
}

double param_cost(const Surface<double>& s, const Vec3d& q, double a, double b) {
  return (surface_param(s, a, b) - q).squaredNorm();
}

/// Levenberg-Marquardt on |(x, y, h(x, y)) - q|^2 over a paraboloid graph,
/// with the exact Hessian (J^T J + r_z h''); steep far-away saddles have
/// narrow valleys where a shrinking grid stalls.
double polish_graph(const Surface<double>& s, const Vec3d& q, double x, double y) {
  const double kx = s.kx(), ky = s.ky();
  double c = param_cost(s, q, x, y), lambda = 1e-3;
  for (int it = 0; it < 200; ++it) {
    const double h = 0.5 * (kx * x * x + ky * y * y) - q.z();
    const double hx = kx * x, hy = ky * y;
    const double gx = (x - q.x()) + h * hx, gy = (y - q.y()) + h * hy;
    const double Hxx = 1 + hx * hx + h * kx, Hyy = 1 + hy * hy + h * ky, Hxy = hx * hy;
    bool improved = false;
    for (int tries = 0; tries < 60 && !improved; ++tries) {
      const double a = Hxx + lambda * (1 + std::abs(Hxx)), d = Hyy + lambda * (1 + std::abs(Hyy));
      const double det = a * d - Hxy * Hxy;
      const double dx = -(d * gx - Hxy * gy) / det, dy = -(a * gy - Hxy * gx) / det;
      const double cn = param_cost(s, q, x + dx, y + dy);
      if (det > 0 && cn < c) {
        x += dx;
        y += dy;
        const double gain = c - cn;
        c = cn;
        lambda = std::max(lambda / 10, 1e-12);
        improved = true;
        if (gain <= 1e-30 + 1e-28 * c) return c;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  return c;
}

/// Pattern search in (a, b) that shrinks its step only when no neighbour improves.
double polish_pattern(const Surface<double>& s, const Vec3d& q, double a, double b, double step) {
  double c = param_cost(s, q, a, b);
  while (step > 1e-15) {
    bool moved = false;
    for (int i = -1; i <= 1; ++i) {
      for (int j = -1; j <= 1; ++j) {
        const double cn = param_cost(s, q, a + i * step, b + j * step);
        if (cn < c) {
          c = cn;
          a += i * step;
          b += j * step;
          moved = true;
        }
      }
    }
    if (!moved) step /= 2;
  }
  return c;
}

/// Distance from q to the surface by exhaustive search over every surface
/// point within `radius` of q (any upper bound on the distance: |q|, since
/// the apex is on the surface, or the distance to a known surface point).
double brute_force_distance(const Surface<double>& s, const Vec3d& q, double radius) {
  const double r = radius * (1 + 1e-9) + 1e-15;
  double a0 = q.x() - r, a1 = q.x() + r, b0 = q.y() - r, b1 = q.y() + r;
  if (s.type() == SurfaceType::kSphere) {
    a0 = 0, a1 = kPi<double>, b0 = -kPi<double>, b1 = kPi<double>;
  } else if (s.type() == SurfaceType::kCircularCylinder) {
    a0 = -kPi<double>, a1 = kPi<double>, b0 = q.x() - r, b1 = q.x() + r;
  }
  constexpr int kGrid = 241, kCandidates = 12;
  std::vector<std::pair<double, std::pair<double, double>>> grid;
  grid.reserve(kGrid * kGrid);
  for (int i = 0; i < kGrid; ++i) {
    for (int j = 0; j < kGrid; ++j) {
      const double a = a0 + (a1 - a0) * i / (kGrid - 1), b = b0 + (b1 - b0) * j / (kGrid - 1);
      grid.push_back({param_cost(s, q, a, b), {a, b}});
    }
  }
  std::partial_sort(grid.begin(), grid.begin() + kCandidates, grid.end());
  double best = grid[0].first;
  const double step = std::max(a1 - a0, b1 - b0) / (kGrid - 1);
  for (int c = 0; c < kCandidates; ++c) {
    const auto [a, b] = grid[c].second;
    best = std::min(best, is_paraboloid(s.type()) ? polish_graph(s, q, a, b) : polish_pattern(s, q, a, b, step));
  }
  return std::sqrt(best);
}

// ---- Random surfaces and queries -------------------------------------------

/// A surface of the given type with curvatures of magnitude log-uniform in
/// [k_min, k_max] [1/m] and random signs.
template <typename S>
Surface<S> random_surface(SurfaceType type, std::mt19937& rng, double k_min, double k_max) {
  std::uniform_real_distribution<double> log_k(std::log(k_min), std::log(k_max));
  std::bernoulli_distribution coin(0.5);
  const auto draw = [&] { return S((coin(rng) ? 1 : -1) * std::exp(log_k(rng))); };
  const S a = draw(), b = draw();
  switch (type) {
    case SurfaceType::kPlane: return Surface<S>::plane();
    case SurfaceType::kEllipticParaboloid: return Surface<S>::elliptic_paraboloid(a, std::copysign(b, a));
    case SurfaceType::kHyperbolicParaboloid: return Surface<S>::hyperbolic_paraboloid(a, -std::copysign(b, a));
    case SurfaceType::kCylindricParaboloid: return Surface<S>::cylindric_paraboloid(a);
    case SurfaceType::kCircularParaboloid: return Surface<S>::circular_paraboloid(a);
    case SurfaceType::kSphere: return Surface<S>::sphere(a);
    case SurfaceType::kCircularCylinder: return Surface<S>::circular_cylinder(a);
  }
  return {};
}

enum class QueryRange { kNearApex, kFewRadii, kFar };

/// A query point: near the apex (within 2 cm of it in xy, within 5 mm of
/// the surface, both sides: the validation workload), within 3 radii of
/// curvature, or within 100 radii.
template <typename S>
Vec3<S> random_query(const Surface<S>& s, QueryRange range, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  const double k = s.max_abs_curvature() > 0 ? double(s.max_abs_curvature()) : 10.0;
  switch (range) {
    case QueryRange::kNearApex: {
      const double x = 0.02 * u(rng), y = 0.02 * u(rng);
      double h = double(s.template cast<double>().height(x, y));
      if (!std::isfinite(h)) h = 0;  // outside a small sphere's silhouette
      return Vec3d(x, y, h + 0.005 * u(rng)).cast<S>();
    }
    case QueryRange::kFewRadii: return (Vec3d(u(rng), u(rng), u(rng)) * (3 / k)).cast<S>();
    case QueryRange::kFar: return (Vec3d(u(rng), u(rng), u(rng)) * (100 / k)).cast<S>();
  }
  return Vec3<S>::Zero();
}

/// |F(p)| / |grad F(p)|: the first-order distance of p from the surface.
template <typename S>
double off_surface(const Surface<S>& s, const Vec3<S>& p) {
  const Surface<double> sd = s.template cast<double>();
  const Vec3d pd = p.template cast<double>();
  return std::abs(sd.implicit(pd)) / sd.gradient(pd).norm();
}

// ---- Typed tests -----------------------------------------------------------

template <typename S>
class ClosestPointTyped : public ::testing::Test {
 protected:
  // Tolerances relative to the size of the problem, |q| + distance [m]:
  // a few units of rounding of S on the coordinates of q and p (the solver
  // stops at the rounding floor of F), and the brute force, converged to
  // about 1e-14 in double.
  static constexpr double kRelTol = sizeof(S) == 4 ? 2e-6 : 1e-12;
};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(ClosestPointTyped, Scalars);

template <typename S>
void expect_matches_brute_force(QueryRange range, int per_type, unsigned seed, double rel_tol, int max_evals) {
  std::mt19937 rng(seed);
  for (const SurfaceType type : testing::kAllSurfaceTypes) {
    for (int n = 0; n < per_type; ++n) {
      const Surface<S> s = random_surface<S>(type, rng, 1.0, 100.0);
      const Vec3<S> q = random_query(s, range, rng);
      const auto r = detail::closest_point_solve(s, q);
      const Vec3d qd = q.template cast<double>();
      const double d = double(r.distance), scale = qd.norm() + d;
      ASSERT_TRUE(std::isfinite(d)) << to_string(type);
      SCOPED_TRACE(::testing::Message() << to_string(type) << " k=(" << s.kx() << ", " << s.ky() << ") q=("
                                        << q.x() << ", " << q.y() << ", " << q.z() << ") d=" << d);
      // The returned point is on the surface and at the returned distance.
      EXPECT_LE(off_surface(s, r.point), rel_tol * scale);
      EXPECT_NEAR((qd - r.point.template cast<double>()).norm(), d, rel_tol * scale);
      // No surface point is closer (global optimality). The search covers
      // every surface point within d of q (d is an upper bound, the point
      // being on the surface), so a solver's local minimum would show.
      const double bf = brute_force_distance(s.template cast<double>(), qd, std::min(qd.norm(), d * (1 + 1e-5) + 1e-9));
      EXPECT_NEAR(d, bf, rel_tol * scale);
      EXPECT_LE(r.iterations, max_evals);
    }
  }
}

TYPED_TEST(ClosestPointTyped, MatchesBruteForceNearTheApex) {
  expect_matches_brute_force<TypeParam>(QueryRange::kNearApex, 40, 11, this->kRelTol, 6);
}

TYPED_TEST(ClosestPointTyped, MatchesBruteForceWithinAFewRadiiOfCurvature) {
  expect_matches_brute_force<TypeParam>(QueryRange::kFewRadii, 40, 12, this->kRelTol, 20);
}

TYPED_TEST(ClosestPointTyped, MatchesBruteForceFarFromTheApex) {
  expect_matches_brute_force<TypeParam>(QueryRange::kFar, 40, 13, this->kRelTol, 30);
}

TYPED_TEST(ClosestPointTyped, NearApexQueriesTakeOneToThreeEvaluations) {
  // The validation workload: Halley's start and 1 (float) or 2 (double)
  // Halley steps; more only in the fallback.
  using S = TypeParam;
  std::mt19937 rng(21);
  for (const SurfaceType type : testing::kAllSurfaceTypes) {
    if (!is_paraboloid(type) || type == SurfaceType::kPlane) continue;  // closed forms
    int total = 0;
    constexpr int kQueries = 400;
    for (int n = 0; n < kQueries; ++n) {
      const Surface<S> s = random_surface<S>(type, rng, 1.0, 75.0);
      total += detail::closest_point_solve(s, random_query(s, QueryRange::kNearApex, rng)).iterations;
    }
    EXPECT_LE(double(total) / kQueries, 3.0) << to_string(type);
    EXPECT_GE(double(total) / kQueries, 1.0) << to_string(type);
  }
}

TYPED_TEST(ClosestPointTyped, PointsOnTheSurfaceAreAtDistanceZero) {
  using S = TypeParam;
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const SurfaceType type : testing::kAllSurfaceTypes) {
    for (int n = 0; n < 50; ++n) {
      const Surface<S> s = random_surface<S>(type, rng, 1.0, 100.0);
      const double R = 1 / std::max(double(s.max_abs_curvature()), 1.0);
      // Parameters over the whole surface: both sheets of spheres and cylinders.
      const double a = is_paraboloid(type) ? 2 * R * u(rng) : kPi<double> * u(rng);
      const double b = is_paraboloid(type) ? 2 * R * u(rng) : (type == SurfaceType::kSphere ? kPi<double> : R) * u(rng);
      const Vec3<S> p = surface_param(s.template cast<double>(), a, b).template cast<S>();
      const auto r = closest_point(s, p);
      // p itself is on the surface to the rounding of its coordinates.
      const double tol = 16 * std::numeric_limits<S>::epsilon() * (p.template cast<double>().norm() + R);
      EXPECT_LE(double(r.distance), tol) << to_string(type);
      EXPECT_LE(std::abs(double(signed_distance(s, p))), tol) << to_string(type);
    }
    const Vec3<S> apex = Vec3<S>::Zero();
    EXPECT_EQ(closest_point(random_surface<S>(type, rng, 1, 100), apex).distance, S(0));
  }
}

TYPED_TEST(ClosestPointTyped, SignedDistanceIsPositiveOnTheNormalSide) {
  using S = TypeParam;
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const SurfaceType type : testing::kAllSurfaceTypes) {
    for (int n = 0; n < 40; ++n) {
      const Surface<S> s = random_surface<S>(type, rng, 1.0, 50.0);
      const Surface<double> sd = s.template cast<double>();
      const Vec3d p = sd.point_at(0.01 * u(rng), 0.01 * u(rng));
      const Vec3d normal = sd.unit_normal(p);
      // Offsets well below the radius of curvature (>= 2 cm): the foot of
      // the normal is the closest point, at distance |delta|.
      for (const double delta : {-4e-3, -1e-3, 1e-3, 4e-3}) {
        const Vec3<S> q = (p + delta * normal).template cast<S>();
        EXPECT_NEAR(double(signed_distance(s, q)), delta, sizeof(S) == 4 ? 1e-7 : 1e-14) << to_string(type);
      }
    }
  }
  // A plane: the signed distance is z.
  EXPECT_EQ(signed_distance(Surface<S>::plane(), Vec3<S>(S(3), S(-2), S(-0.25))), S(-0.25));
  // Spheres and cylinders: +z is inside for k > 0 and outside for k < 0.
  EXPECT_GT(signed_distance(Surface<S>::sphere(S(10)), Vec3<S>(S(0), S(0), S(0.1))), S(0));
  EXPECT_LT(signed_distance(Surface<S>::sphere(S(-10)), Vec3<S>(S(0), S(0), S(-0.1))), S(0));
  EXPECT_LT(signed_distance(Surface<S>::circular_cylinder(S(10)), Vec3<S>(S(0), S(0.5), S(0.1))), S(0));
}

TYPED_TEST(ClosestPointTyped, NonFiniteQueriesGiveNan) {
  using S = TypeParam;
  const S nan = std::numeric_limits<S>::quiet_NaN(), inf = std::numeric_limits<S>::infinity();
  for (const SurfaceType type : testing::kAllSurfaceTypes) {
    std::mt19937 rng(5);
    const Surface<S> s = random_surface<S>(type, rng, 1, 100);
    const S zero(0);
    for (const Vec3<S>& q : {Vec3<S>(nan, zero, zero), Vec3<S>(zero, zero, inf), Vec3<S>(zero, -inf, zero)}) {
      const auto r = detail::closest_point_solve(s, q);
      EXPECT_EQ(r.method, detail::ClosestPointMethod::kNonFinite);
      EXPECT_TRUE(std::isnan(r.distance));
      EXPECT_TRUE(std::isnan(signed_distance(s, q)));
    }
  }
}

// ---- The symmetry axes -----------------------------------------------------
// A query on the axis of a circular (or on the symmetry plane of a
// cylindric) paraboloid z = k r^2 / 2, at height h on the concave side,
// sees the apex as closest point while h is below the centre of curvature
// 1/k, and a whole circle (pair of lines) beyond it:
//     d = |h|                      for h k <= 1,
//     d^2 = 2 h / k - 1 / k^2      for h k >= 1 (continuous at h = 1/k).
double axis_distance(double k, double h) {
  return h * k <= 1 ? std::abs(h) : std::sqrt(2 * h / k - 1 / (k * k));
}

TYPED_TEST(ClosestPointTyped, SymmetryAxesOfCircularAndCylindricParaboloids) {
  using S = TypeParam;
  for (const double k : {20.0, -20.0, 75.0, -0.5}) {
    for (const double hk : {-3.0, -1.0, -0.2, 0.3, 0.999, 1.0, 1.001, 1.5, 3.0, 100.0}) {
      const double h = hk / k;  // hk > 0: the concave side
      const Surface<S> circular = Surface<S>::circular_paraboloid(S(k));
      const Surface<S> cylindric = Surface<S>::cylindric_paraboloid(S(k));
      const double expected = axis_distance(k, h);
      const double tol = sizeof(S) == 4 ? 1e-6 * (std::abs(h) + expected) : 1e-14 * (std::abs(h) + expected);
      const auto rc = detail::closest_point_solve(circular, Vec3<S>(S(0), S(0), S(h)));
      EXPECT_NEAR(double(rc.distance), expected, tol) << "circular k=" << k << " h=" << h;
      EXPECT_LE(off_surface(circular, rc.point), tol);
      const auto ry = detail::closest_point_solve(cylindric, Vec3<S>(S(0.3), S(0), S(h)));
      EXPECT_NEAR(double(ry.distance), expected, tol) << "cylindric k=" << k << " h=" << h;
      EXPECT_EQ(ry.point.x(), S(0.3));
      EXPECT_LE(off_surface(cylindric, ry.point), tol);
      if (hk > 1.0) {
        EXPECT_EQ(rc.method, detail::ClosestPointMethod::kAxisExact);
        EXPECT_GT(std::abs(double(rc.point.x())) + std::abs(double(rc.point.y())), 0.0);  // on the circle, not the apex
      }
    }
  }
}

TYPED_TEST(ClosestPointTyped, SymmetryAxesOfEllipticAndHyperbolicParaboloids) {
  using S = TypeParam;
  // The pole of the larger curvature of each side bounds the multiplier, so
  // the formula above holds with that curvature.
  struct Case {
    double kx, ky, h, k_axis;
  };
  const Case cases[] = {
      {10, 20, 0.04, 20},   {10, 20, 0.2, 20},   {10, 20, 5.0, 20},  {-10, -20, -0.2, -20},
      {-10, 20, 0.2, 20},   {-10, 20, -0.5, -10}, {-10, 20, -0.05, -10}, {30, -20, -0.3, -20},
      {30, -20, 0.3, 30},   {-19.99, -20, -0.3, -20}, {10, 20, -0.3, 20},
  };
  for (const Case& c : cases) {
    const Surface<S> s = Surface<S>::paraboloid(S(c.kx), S(c.ky));
    const auto r = detail::closest_point_solve(s, Vec3<S>(S(0), S(0), S(c.h)));
    const double expected = axis_distance(c.k_axis, c.h);
    const double tol = sizeof(S) == 4 ? 1e-6 * (std::abs(c.h) + expected) : 1e-13 * (std::abs(c.h) + expected);
    EXPECT_NEAR(double(r.distance), expected, tol) << "k=(" << c.kx << ", " << c.ky << ") h=" << c.h;
    EXPECT_LE(off_surface(s, r.point), tol);
  }
}

TYPED_TEST(ClosestPointTyped, OffAxisQueriesOnASymmetryPlaneMatchBruteForce) {
  // q_j = 0 for the coordinate of the bounding pole, q_i != 0: the closest
  // points are a mirrored pair (p_j = +-u) or a single point.
  using S = TypeParam;
  const Surface<S> surfaces[] = {Surface<S>::elliptic_paraboloid(S(10), S(20)), Surface<S>::hyperbolic_paraboloid(S(-10), S(20)),
                                 Surface<S>::elliptic_paraboloid(S(-30), S(-25))};
  for (const Surface<S>& s : surfaces) {
    const int j = std::abs(s.kx()) > std::abs(s.ky()) ? 0 : 1;
    const S kj = j == 0 ? s.kx() : s.ky();
    for (const double hk : {0.5, 0.9, 1.2, 2.0, 10.0}) {
      for (const double off : {0.001, 0.01, 0.05}) {
        Vec3<S> q(S(0), S(0), S(hk / double(kj)));
        q[1 - j] = S(off);
        const auto r = detail::closest_point_solve(s, q);
        const Vec3d qd = q.template cast<double>();
        const double d = double(r.distance), scale = qd.norm() + d;
        const double bf = brute_force_distance(s.template cast<double>(), qd, std::min(qd.norm(), d * (1 + 1e-5) + 1e-9));
        EXPECT_NEAR(d, bf, this->kRelTol * scale) << to_string(s.type()) << " hk=" << hk << " off=" << off;
        EXPECT_LE(off_surface(s, r.point), this->kRelTol * scale);
      }
    }
  }
}

TYPED_TEST(ClosestPointTyped, DistanceIsOneLipschitzAcrossTheAxisAndTheCentreOfCurvature) {
  // |d(q) - d(q')| <= |q - q'| for any set; a branch of the solver that
  // jumped near the axis (q_j -> 0) or at the critical height would break it.
  using S = TypeParam;
  const Surface<S> surfaces[] = {Surface<S>::circular_paraboloid(S(20)), Surface<S>::cylindric_paraboloid(S(-20)),
                                 Surface<S>::elliptic_paraboloid(S(10), S(20)), Surface<S>::hyperbolic_paraboloid(S(30), S(-20)),
                                 Surface<S>::elliptic_paraboloid(S(-19.99), S(-20))};
  for (const Surface<S>& s : surfaces) {
    const S k = s.max_abs_curvature();
    const S sign = (std::abs(s.kx()) > std::abs(s.ky()) ? s.kx() : s.ky()) > 0 ? S(1) : S(-1);
    for (const double hk : {0.5, 0.999, 1.0, 1.001, 2.0}) {
      const S z = sign * S(hk) / k;
      double prev_d = -1;
      Vec3<S> prev_q = Vec3<S>::Zero();
      for (int e = -30; e <= 30; ++e) {
        // Off-axis offsets from -1e-2/k to 1e-2/k through 0, log-spaced.
        const double mag = e == 0 ? 0.0 : 1e-2 * std::pow(10.0, -(30 - std::abs(e)) * 0.5) / double(k);
        const S off = S(e < 0 ? -mag : mag);
        const Vec3<S> q(off * S(0.6), off * S(0.8), z);
        const auto r = detail::closest_point_solve(s, q);
        EXPECT_LE(r.iterations, 30) << to_string(s.type()) << " hk=" << hk << " off=" << off;
        if (prev_d >= 0) {
          const double step = (q - prev_q).template cast<double>().norm();
          const double rounding = sizeof(S) == 4 ? 1e-6 / double(k) : 1e-14 / double(k);
          EXPECT_LE(std::abs(double(r.distance) - prev_d), step + rounding)
              << to_string(s.type()) << " hk=" << hk << " off=" << off;
        }
        prev_d = double(r.distance);
        prev_q = q;
      }
    }
  }
}

TYPED_TEST(ClosestPointTyped, SphereAndCylinderThroughTheCentre) {
  using S = TypeParam;
  for (const double k : {10.0, -10.0, 0.01}) {
    const double R = 1 / std::abs(k), c = 1 / k;
    const double tol = (sizeof(S) == 4 ? 1e-6 : 1e-14) * R;
    const Surface<S> sphere = Surface<S>::sphere(S(k));
    const Surface<S> cylinder = Surface<S>::circular_cylinder(S(k));
    // The centre / any point of the axis: every surface point (circle) is closest.
    EXPECT_NEAR(double(closest_point(sphere, Vec3<S>(S(0), S(0), S(c))).distance), R, tol);
    const auto on_axis = closest_point(cylinder, Vec3<S>(S(0.7), S(0), S(c)));
    EXPECT_NEAR(double(on_axis.distance), R, tol);
    EXPECT_EQ(on_axis.point.x(), S(0.7));
    EXPECT_LE(off_surface(cylinder, on_axis.point), tol);
    // On the axis of revolution through the centre: | |h - c| - R |.
    for (const double h : {-0.5 * R, 0.3 * R, 1.5 * R, 2.5 * R, -7 * R}) {
      const double expected = std::abs(std::abs(h - R) - R);
      const double z = k > 0 ? h : -h;  // h measured from the apex toward the centre
      EXPECT_NEAR(double(closest_point(sphere, Vec3<S>(S(0), S(0), S(z))).distance), expected, tol) << "h=" << h;
      EXPECT_NEAR(double(closest_point(cylinder, Vec3<S>(S(1), S(0), S(z))).distance), expected, tol) << "h=" << h;
    }
  }
}

TYPED_TEST(ClosestPointTyped, PlaneIsTheOrthogonalProjection) {
  using S = TypeParam;
  const auto r = closest_point(Surface<S>::plane(), Vec3<S>(S(1.5), S(-2), S(-0.75)));
  EXPECT_EQ(r.point, Vec3<S>(S(1.5), S(-2), S(0)));
  EXPECT_EQ(r.distance, S(0.75));
}

TYPED_TEST(ClosestPointTyped, NearApexQueriesTakeTheFastPath) {
  // Patch-sized workload (|k| <= 75 1/m, 2 cm, +-5 mm): every query is
  // solved by the lockstep fast path, none by the fallback.
  using S = TypeParam;
  std::mt19937 rng(22);
  for (const SurfaceType type : testing::kAllSurfaceTypes) {
    if (!is_paraboloid(type) || type == SurfaceType::kPlane) continue;
    for (int n = 0; n < 400; ++n) {
      const Surface<S> s = random_surface<S>(type, rng, 1.0, 75.0);
      const auto r = detail::closest_point_solve(s, random_query(s, QueryRange::kNearApex, rng));
      EXPECT_EQ(r.method, detail::ClosestPointMethod::kNearApex) << to_string(type);
    }
  }
}

TYPED_TEST(ClosestPointTyped, BatchEqualsOneByOne) {
  // closest_points() runs four queries in lockstep and falls back per
  // query; it must agree with closest_point() to rounding for every kind of
  // query, whatever their mix within a group of four, and for counts that
  // are not a multiple of four.
  using S = TypeParam;
  std::mt19937 rng(51);
  std::uniform_int_distribution<int> range(0, 2);
  const S nan = std::numeric_limits<S>::quiet_NaN();
  for (const SurfaceType type : testing::kAllSurfaceTypes) {
    for (const std::size_t n : {std::size_t(0), std::size_t(1), std::size_t(3), std::size_t(4), std::size_t(50)}) {
      const Surface<S> s = random_surface<S>(type, rng, 1.0, 75.0);
      std::vector<Vec3<S>> q;
      for (std::size_t i = 0; i < n; ++i) q.push_back(random_query(s, static_cast<QueryRange>(range(rng)), rng));
      if (n >= 3) q[2] = Vec3<S>(nan, S(0), S(0));  // a non-finite query inside a group
      if (n >= 4) q[3] = Vec3<S>(S(0), S(0), S(3) / std::max(s.max_abs_curvature(), S(1)));  // the symmetry axis
      std::vector<ClosestPoint<S>> out(n);
      closest_points(s, q.data(), n, out.data());
      for (std::size_t i = 0; i < n; ++i) {
        const ClosestPoint<S> one = closest_point(s, q[i]);
        if (std::isnan(one.distance)) {
          EXPECT_TRUE(std::isnan(out[i].distance));
          continue;
        }
        const double scale = q[i].template cast<double>().norm() + double(one.distance);
        const double tol = 8 * std::numeric_limits<S>::epsilon() * scale;
        EXPECT_NEAR(double(out[i].distance), double(one.distance), tol) << to_string(type) << " i=" << i;
        EXPECT_LE((out[i].point - one.point).template cast<double>().norm(), tol) << to_string(type) << " i=" << i;
      }
    }
  }
  closest_points(Surface<S>::plane(), static_cast<const Vec3<S>*>(nullptr), 0, static_cast<ClosestPoint<S>*>(nullptr));
}

TEST(ClosestPoint, SaddleApexAndVerticalAxisBelowBothCentres) {
  // Between the two centres of curvature of a saddle, the apex is closest.
  const auto s = Surface<double>::hyperbolic_paraboloid(-10, 20);  // centres at z = -0.1 and z = 0.05
  for (const double h : {-0.09, -0.01, 0.01, 0.049}) {
    const auto r = closest_point(s, Vec3d(0, 0, h));
    EXPECT_NEAR(r.distance, std::abs(h), 1e-15) << h;
    EXPECT_LT(r.point.norm(), 1e-15) << h;
  }
}

TEST(ClosestPoint, EllipticParaboloidWithEqualCurvaturesIsCircular) {
  // elliptic_paraboloid(k, k) is allowed and must take the circular path.
  const auto e = Surface<double>::elliptic_paraboloid(20, 20);
  const auto c = Surface<double>::circular_paraboloid(20);
  for (const Vec3d& q : {Vec3d(0, 0, 0.2), Vec3d(0.01, -0.02, 0.1), Vec3d(0.3, 0.1, -0.2)}) {
    EXPECT_DOUBLE_EQ(closest_point(e, q).distance, closest_point(c, q).distance);
  }
}

}  // namespace
}  // namespace cpatch
