#include "cpatch/detect/model_refinement.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "cloud/synthetic_scene.hpp"
#include "cpatch/detect/cluster_models.hpp"
#include "cpatch/detect/detail/point_lanes.hpp"
#include "cpatch/detect/detail/ring_lanes.hpp"
#include "cpatch/detect/detail/tube_lanes.hpp"
#include "cpatch/fit/simd_level.hpp"
#include "support/test_helpers.hpp"

namespace cpatch {
namespace {

using testing::axis_angle_deg;

using testing::NoiseModel;
using testing::Scene;

std::vector<Vec3f> torus_points(const Circle3d& truth, double tube, double sigma, std::uint64_t seed) {
  Scene s;
  s.torus(truth.centre, truth.normal, truth.radius, tube, 1);
  const OrganizedCloud c = s.render(NoiseModel{sigma, 0, 0, 6, seed});
  std::vector<Vec3f> pts;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c.labels[i] == 1 && c.points[i].allFinite()) pts.push_back(c.points[i]);
  }
  return pts;
}

// Depth noise near the tube radius (sigma 1.6 cm, a = 2 cm: Kinect-class
// at 2.5 m): the closed torus folds the noise behind the tube onto its back
// surface and moves the centre toward the sensor; the visible-half model
// does not.
TEST(RefineTorus, VisibleHalfRemovesTheFoldingBiasOfFarNoise) {
  const Circle3d truth{Vec3d(0.05, -0.02, 2.5), Vec3d(0.15, 0.1, -1).normalized(), 0.12};
  const double tube = 0.02;
  RefinementOptions closed;
  closed.axial_sigma_per_m2 = 0.0025;  // as rendered
  RefinementOptions half = closed;
  half.visible_tube_half = true;
  double bias_closed = 0, bias_half = 0;
  const int trials = 6;
  for (int t = 0; t < trials; ++t) {
    const auto pts = torus_points(truth, tube, 0.0025, 11 + std::uint64_t(t));
    ASSERT_GT(pts.size(), 300u);
    const RingFit a = refine_torus(pts, truth, tube, closed);
    const RingFit b = refine_torus(pts, truth, tube, half);
    bias_closed += (a.circle.centre - truth.centre).dot(truth.normal) / trials;
    bias_half += (b.circle.centre - truth.centre).dot(truth.normal) / trials;
  }
  // Measured: 9.9 mm toward the sensor closed, 1.1 mm as the visible half.
  EXPECT_GT(bias_closed, 0.006);
  EXPECT_LT(std::abs(bias_half), 0.3 * bias_closed);
  EXPECT_LT(std::abs(bias_half), 0.003);
}

// The visible front of a ring tube: a circle fitted to it sits toward the
// sensor; the torus fit recovers the centre circle of the tube.
TEST(RefineTorus, RemovesTheTubeOffsetOfTheVisibleFront) {
  const Circle3d truth{Vec3d(0.05, -0.02, 1.0), Vec3d(0.2, 0.1, -1).normalized(), 0.12};
  const double tube = 0.02;
  const auto pts = torus_points(truth, tube, 0.0, 1);
  ASSERT_GT(pts.size(), 2000u);
  Circle3d front;
  ASSERT_TRUE(detail::algebraic_circle(pts, &front));
  if (front.normal.dot(truth.normal) < 0) front.normal = -front.normal;
  // The front is about pi/4 a toward the sensor.
  EXPECT_GT((front.centre - truth.centre).dot(truth.normal), 0.6 * tube);
  const RingFit ring = refine_torus(pts, front, 0.01);
  // Noise-free points on the exact surface: the fit is exact to the solver's precision.
  EXPECT_LT((ring.circle.centre - truth.centre).norm(), 1e-4);
  EXPECT_NEAR(ring.circle.radius, truth.radius, 1e-4);
  EXPECT_NEAR(ring.tube_radius, tube, 1e-4);
  EXPECT_LT(axis_angle_deg(ring.circle.normal, truth.normal), 0.01);
  EXPECT_TRUE(ring.report.converged);
  EXPECT_LT(ring.report.rms, 1e-4);
}

TEST(RefineTorus, NoisyRingsNearAndFar) {
  for (double z : {0.6, 1.5, 2.5}) {
    const Circle3d truth{Vec3d(-0.05, 0.03, z), Vec3d(0.0, 0.3, -1).normalized(), 0.1};
    const double tube = 0.02;
    // Depth noise sigma = 2 mm at 1 m, x z^2.
    const auto pts = torus_points(truth, tube, 0.002, 7);
    Circle3d front;
    ASSERT_TRUE(detail::algebraic_circle(pts, &front));
    if (front.normal.dot(truth.normal) < 0) front.normal = -front.normal;
    const double a = lateral_tube_radius(pts, front);
    EXPECT_NEAR(a, tube, 0.004) << z;  // the silhouette width ignores depth noise
    Circle3d start = front;
    start.centre -= 0.8 * a * front.normal;
    const RingFit ring = refine_torus_fixed_tube(pts, start, a);
    // Thousands of points: the centre is good to a few millimetres even at 2.5 m (sigma 12 mm).
    EXPECT_LT((ring.circle.centre - truth.centre).norm(), 0.008) << z;
    EXPECT_LT(axis_angle_deg(ring.circle.normal, truth.normal), 1.5) << z;
    EXPECT_NEAR(ring.circle.radius, truth.radius, 0.004) << z;
  }
}

// The torus residual of one point, written plainly with Eigen vectors
// (the form the two-lane residual replaced).
template <int N>
double scalar_torus_residual(const Vec3d& p, const Vec3d& c, const Vec3d& n, const Vec3d& t1, const Vec3d& t2,
                             double R, double a, Eigen::Matrix<double, 1, N>* J, Vec3d* g, bool visible_half) {
  const Vec3d d = p - c;
  const double h = n.dot(d);
  const Vec3d q = d - h * n;
  const double rho = std::max(q.norm(), 1e-12);
  const double e = rho - R;
  const double s = std::max(std::sqrt(h * h + e * e), 1e-12);
  const double inv_rho = 1.0 / rho, inv_s = 1.0 / s;  // the quotients through two reciprocals, as in the lanes
  *g = (h * n + (e * inv_rho) * q) * inv_s;
  const double sign = visible_half && g->dot(p) > 0 ? -1.0 : 1.0;
  const double tilt = sign * h * R * (inv_rho * inv_s);
  J->template head<3>() = -sign * g->transpose();
  (*J)(3) = tilt * d.dot(t1);
  (*J)(4) = tilt * d.dot(t2);
  (*J)(5) = -sign * e * inv_s;
  if constexpr (N == 7) (*J)(6) = -1.0;
  *g *= sign;
  return sign * s - a;
}

// The two-lane torus residual computes, in each lane, the plain
// residual's expressions in the same order: residual, Jacobian row and
// point gradient equal the plain ones exactly, for both tube models and
// both parameter counts; and one point alone (eval) gives the same, and
// so does the residual without the Jacobian (residual2, a trial's cost).
template <int N>
void expect_lanes_equal_scalar(bool visible_half) {
  const Circle3d ring{Vec3d(0.05, -0.1, 1.4), Vec3d(0.2, -0.1, -1).normalized(), 0.12};
  const std::vector<Vec3f> pts = torus_points(ring, 0.02, 0.004, 7);
  ASSERT_GT(pts.size(), 100u);
  detail::TorusProblem<N> pr{pts, ring.centre + Vec3d(0.003, -0.002, 0.01), ring.normal, {}, {}, 0.118, 0.021,
                             visible_half};
  detail::tangent_basis(pr.n, &pr.t1, &pr.t2);
  for (std::size_t i = 0; i + 1 < pts.size(); i += 2) {
    detail::Lane2 J2[N], g2[3];
    const detail::Lane2 r2 = pr.eval2(i, J2, g2);
    detail::Lane2 g_only[3];
    const detail::Lane2 r_only = pr.residual2(i, g_only);
    for (int lane = 0; lane < 2; ++lane) {
      Eigen::Matrix<double, 1, N> J;
      Vec3d g;
      const std::size_t j = i + std::size_t(lane);
      const double r = scalar_torus_residual<N>(pts[j].cast<double>(), pr.c, pr.n, pr.t1, pr.t2, pr.R, pr.a, &J, &g,
                                                visible_half);
      CPATCH_ASSERT_SAME_ROUNDING(r2[lane], r, pr.a) << "point " << j;
      CPATCH_ASSERT_SAME_ROUNDING(r_only[lane], r, pr.a) << "point " << j;
      for (int k = 0; k < 3; ++k) CPATCH_ASSERT_SAME_ROUNDING(g_only[k][lane], g(k), 1.0) << "point " << j << " gradient " << k;
      for (int k = 0; k < N; ++k) CPATCH_ASSERT_SAME_ROUNDING(J2[k][lane], J(k), 1.0) << "point " << j << " column " << k;
      for (int k = 0; k < 3; ++k) CPATCH_ASSERT_SAME_ROUNDING(g2[k][lane], g(k), 1.0) << "point " << j << " gradient " << k;
      Eigen::Matrix<double, 1, N> J1;
      Vec3d g1;
      CPATCH_ASSERT_SAME_ROUNDING(pr.eval(j, &J1, &g1), r, pr.a) << "point " << j;
      CPATCH_ASSERT_SAME_ROUNDING_MATRIX(J1, J) << "point " << j;
      CPATCH_ASSERT_SAME_ROUNDING_MATRIX(g1, g) << "point " << j;
    }
  }
}

TEST(RefineTorus, TwoLaneResidualEqualsTheScalarOne) {
  expect_lanes_equal_scalar<6>(false);
  expect_lanes_equal_scalar<6>(true);
  expect_lanes_equal_scalar<7>(false);
  expect_lanes_equal_scalar<7>(true);
}

// The two-lane losses give each lane the one-point cost and weight
// exactly, for every loss, on both sides of Huber's corner and on it.
TEST(RefineTorus, TwoLaneLossEqualsTheScalarOne) {
  const double k = 2.0;
  const double us[] = {0.0, 0.5, -1.5, 2.0, -2.0, 2.0000001, -3.0, 40.0, -1e6};
  for (RobustLoss loss : {RobustLoss::kNone, RobustLoss::kHuber, RobustLoss::kCauchy}) {
    for (double u0 : us) {
      for (double u1 : us) {
        detail::Lane2 w;
        const detail::Lane2 u(u0, u1);
        const detail::Lane2 cost = detail::loss_cost2(loss, u, k, &w);
        for (int lane = 0; lane < 2; ++lane) {
          EXPECT_EQ(cost[lane], detail::loss_cost(loss, u[lane], k)) << int(loss) << " u " << u[lane];
          EXPECT_EQ(w[lane], detail::loss_weight(loss, u[lane], k)) << int(loss) << " u " << u[lane];
        }
        EXPECT_EQ(detail::loss_cost2(loss, u, k, nullptr)[0], cost[0]);  // no weight wanted: the same cost
      }
    }
  }
}

// An odd point count ends on the scalar path: the fit of n and n - 1
// points of the same ring agree to the noise, and both recover the ring.
TEST(RefineTorus, OddAndEvenPointCounts) {
  const Circle3d ring{Vec3d(0.0, 0.05, 1.2), Vec3d(-0.1, 0.1, -1).normalized(), 0.10};
  std::vector<Vec3f> pts = torus_points(ring, 0.02, 0.002, 9);
  if (pts.size() % 2 == 0) pts.pop_back();
  const Circle3d start{ring.centre + Vec3d(0.004, 0.003, -0.01), ring.normal, 0.105};
  const RingFit odd = refine_torus(pts, start, 0.022);
  pts.pop_back();
  const RingFit even = refine_torus(pts, start, 0.022);
  for (const RingFit* f : {&odd, &even}) {
    EXPECT_TRUE(f->report.converged);
    EXPECT_LT((f->circle.centre - ring.centre).norm(), 0.002);
    EXPECT_NEAR(f->circle.radius, ring.radius, 0.002);
    EXPECT_NEAR(f->tube_radius, 0.02, 0.002);
  }
  EXPECT_LT((odd.circle.centre - even.circle.centre).norm(), 1e-3);
}

// The lanes' square roots are std::sqrt's, correctly rounded, not
// Eigen's float estimate (a third of whose results miss by a bit), from
// denormals to large values, with 0 and infinity.
TEST(PointLanes, SquareRootsAreCorrectlyRounded) {
  std::size_t checked = 0;
  // Among the denormals a relative step rounds back to v: take at least
  // the next float.
  for (float v = std::numeric_limits<float>::denorm_min(); v < 1e30f;
       v = std::max(v * 1.0009f, std::nextafter(v, 1e38f)), ++checked) {
    const detail::PointLane x(v, std::nextafter(v, 1e38f), 0.37f * v, 3.1f * v);
    const detail::PointLane r = detail::lane_sqrt(x);
    for (int j = 0; j < 4; ++j) ASSERT_EQ(r[j], std::sqrt(x[j])) << x[j];
  }
  EXPECT_GT(checked, 100000u);
  const detail::PointLane edge = detail::lane_sqrt(detail::PointLane(0.0f, -0.0f, std::numeric_limits<float>::infinity(), 4.0f));
  EXPECT_EQ(edge[0], 0.0f);
  EXPECT_TRUE(std::signbit(edge[1]));
  EXPECT_EQ(edge[2], std::numeric_limits<float>::infinity());
  EXPECT_EQ(edge[3], 2.0f);
}

// The lanes of a step hold its points in order, through an index list or
// not; a short last step repeats its last point in the lanes beyond it.
TEST(PointLanes, LoadRepeatsTheLastPointOfAShortStep) {
  std::vector<Vec3f> pts;
  for (int i = 0; i < 11; ++i) pts.emplace_back(float(i), float(100 + i), float(200 + i));
  std::vector<std::uint32_t> idx(pts.size());
  for (std::uint32_t i = 0; i < idx.size(); ++i) idx[i] = std::uint32_t(idx.size() - 1 - i);
  for (std::size_t count = 1; count <= pts.size(); ++count) {
    for (std::size_t first = 0; first < count; first += detail::kPointLanes) {
      EXPECT_EQ(detail::valid_lanes(count, first), int(std::min<std::size_t>(detail::kPointLanes, count - first)));
      for (const bool indexed : {false, true}) {
        detail::PointLanes p;
        detail::load_point_lanes(pts, indexed ? idx.data() : nullptr, count, first, &p);
        for (int j = 0; j < detail::kPointLanes; ++j) {
          const std::size_t k = std::min(first + std::size_t(j), count - 1);
          const Vec3f& want = pts[indexed ? idx[k] : k];
          ASSERT_EQ(Vec3f(p.x[j], p.y[j], p.z[j]), want) << "count " << count << " first " << first << " lane " << j;
        }
      }
    }
  }
}

// ring_statistics and lateral_tube_radius run several points at a time
// (detail::kPointLanes): a point's flag is the one it gets alone,
// whichever lane it falls in, and the points of a short last step are
// counted, whatever its length.
TEST(RingStatistics, PointsInLanesFlagEachPointAsAlone) {
  const Circle3d ring{Vec3d(0.02, -0.03, 1.1), Vec3d(0.1, -0.2, -1).normalized(), 0.09};
  std::vector<Vec3f> pts = torus_points(ring, 0.018, 0.002, 4);
  Vec3d t1, t2;
  detail::tangent_basis(ring.normal, &t1, &t2);
  for (int k = 0; k < 40; ++k) {  // a hub and spokes in the hole, a wall behind, a bar in front
    const double s = k / 40.0;
    pts.push_back((ring.centre + 0.5 * ring.radius * s * t1).cast<float>());
    pts.push_back((ring.centre - 0.04 * ring.normal + 1.5 * ring.radius * (s - 0.5) * t2).cast<float>());
    pts.push_back((ring.centre + 0.15 * ring.normal + ring.radius * (s - 0.5) * t1).cast<float>());
  }
  if (pts.size() % 2 == 1) pts.pop_back();
  pts.push_back(ring.centre.cast<float>());  // on the axis, the last of an odd count
  const RingFit fit{ring, 0.018, {}};
  const RingTolerances tol;
  std::vector<std::uint8_t> flags(pts.size()), alone_flags(pts.size());
  std::vector<RingStatistics> alone(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    alone_flags[i] = 9;
    alone[i] = ring_statistics(Span<const Vec3f>(&pts[i], 1), fit, tol, &alone_flags[i]);
  }
  for (std::size_t drop = 0; drop < 4; ++drop) {  // last steps of every length
    const std::size_t count = pts.size() - drop;
    const RingStatistics all = ring_statistics(Span<const Vec3f>(pts.data(), count), fit, tol, flags.data());
    std::size_t ring_points = 0, slab_points = 0, hole_points = 0, kinds[3] = {};
    for (std::size_t i = 0; i < count; ++i) {
      ASSERT_EQ(alone_flags[i], flags[i]) << "point " << i << " of " << count;
      ring_points += alone[i].ring_points;
      slab_points += alone[i].slab_points;
      hole_points += alone[i].hole_points;
      ++kinds[flags[i]];
    }
    EXPECT_EQ(all.ring_points, ring_points) << count;
    EXPECT_EQ(all.slab_points, slab_points) << count;
    EXPECT_EQ(all.hole_points, hole_points) << count;
    EXPECT_GT(kinds[0], 0u);  // every kind of point was tested
    EXPECT_GT(kinds[1], 100u);
    EXPECT_GT(kinds[2], 10u);
  }
  ring_statistics(pts, fit, tol, flags.data());
  EXPECT_EQ(flags.back(), 2);  // the axis point: inside the hole, not on the ring

  const double a = lateral_tube_radius(pts, ring);
  std::vector<Vec3f> reversed(pts.rbegin(), pts.rend());
  EXPECT_NEAR(lateral_tube_radius(reversed, ring), a, 1e-12);
  pts.back() = (ring.centre + 1.3 * ring.radius * t1).cast<float>();  // an odd last point that counts (off the axis)
  EXPECT_NE(lateral_tube_radius(pts, ring), lateral_tube_radius(Span<const Vec3f>(pts.data(), pts.size() - 1), ring));
}

// ring_statistics skips a step whose points all lie outside the region
// (its float test): points a few float steps either side of each of the
// region's bounds, four to a step, get the flags and counts they get in a
// step beside ring points, which is never skipped.
TEST(RingStatistics, SkippedStepsLoseNoPoint) {
  const Circle3d ring{Vec3d(-0.05, 0.04, 1.3), Vec3d(0.2, 0.1, -1).normalized(), 0.11};
  const double a = 0.02;
  const RingFit fit{ring, a, {}};
  const RingTolerances tol;
  Vec3d t1, t2;
  detail::tangent_basis(ring.normal, &t1, &t2);
  const double front = std::max(tol.slab_height, ring.radius + a), outer = ring.radius + a + tol.margin;
  const Vec3d bounds[] = {{-tol.slab_height, 0.5 * ring.radius, 0},  // (h, rho, which coordinate moves)
                          {-tol.slab_height, ring.radius, 0},
                          {front, 0.3 * ring.radius, 0},
                          {0.0, outer, 1},
                          {a, outer, 1}};
  std::vector<Vec3f> pts;
  for (const Vec3d& b : bounds) {
    for (int k = -24; k <= 24; ++k) {
      const double h = b[2] == 0 ? b[0] + k * 2e-8 : b[0], rho = b[2] == 1 ? b[1] + k * 2e-8 : b[1];
      const double phi = 0.37 * k;
      pts.push_back((ring.centre + h * ring.normal + rho * (std::cos(phi) * t1 + std::sin(phi) * t2)).cast<float>());
    }
  }
  const Vec3f on_ring = (ring.centre + (ring.radius + a) * t1).cast<float>();  // a ring point: its step is never skipped
  std::vector<std::uint8_t> flags(pts.size());
  const RingStatistics all = ring_statistics(pts, fit, tol, flags.data());
  std::uint8_t ring_flag = 9;
  const RingStatistics ring_alone = ring_statistics(Span<const Vec3f>(&on_ring, 1), fit, tol, &ring_flag);
  ASSERT_EQ(ring_flag, 1);
  std::size_t slab_points = 0, ring_points = 0, hole_points = 0, kinds[3] = {};
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Vec3f beside[] = {on_ring, pts[i], on_ring, on_ring};
    std::uint8_t beside_flags[4] = {9, 9, 9, 9};
    const RingStatistics s = ring_statistics(Span<const Vec3f>(beside, 4), fit, tol, beside_flags);
    ASSERT_EQ(flags[i], beside_flags[1]) << "point " << i;
    ++kinds[flags[i]];
    slab_points += s.slab_points - 3 * ring_alone.slab_points;
    ring_points += s.ring_points - 3 * ring_alone.ring_points;
    hole_points += s.hole_points - 3 * ring_alone.hole_points;
  }
  EXPECT_EQ(all.slab_points, slab_points);
  EXPECT_EQ(all.ring_points, ring_points);
  EXPECT_EQ(all.hole_points, hole_points);
  EXPECT_GT(kinds[0], 50u);  // both sides of the bounds were tested
  EXPECT_GT(kinds[2], 50u);
}

#if CPATCH_WIDE_KERNELS
// Where the CPU has AVX2, ring_statistics runs eight points at a time
// (detail/ring_lanes_avx2.hpp). Capped to the baseline it runs the
// four-lane loop, and both must give the same flags and statistics bit
// for bit: rings near and far, noisy points on, around and inside them, a
// wall behind, and every length of a short last step.
TEST(RingStatistics, EightLanesEqualFour) {
  if (detected_simd_level() < SimdLevel::kAvx2) GTEST_SKIP() << "no AVX2 on this CPU";
  struct Case {
    Circle3d ring;
    double tube;
  };
  const Case cases[] = {{{Vec3d(0.02, -0.03, 0.7), Vec3d(0.1, -0.2, -1).normalized(), 0.09}, 0.018},
                        {{Vec3d(-0.3, 0.1, 2.6), Vec3d(0.5, 0.1, -1).normalized(), 0.15}, 0.025},
                        {{Vec3d(0.0, 0.0, 1.4), Vec3d(0, 0, -1), 0.07}, 0.02}};
  for (const Case& c : cases) {
    std::vector<Vec3f> pts = torus_points(c.ring, c.tube, 0.003, 21);
    Vec3d t1, t2;
    detail::tangent_basis(c.ring.normal, &t1, &t2);
    for (int k = 0; k < 300; ++k) {  // spokes, a wall behind, a bar in front, points far off
      const double s = k / 300.0;
      pts.push_back((c.ring.centre + 0.6 * c.ring.radius * (s - 0.5) * t1).cast<float>());
      pts.push_back((c.ring.centre - 0.05 * c.ring.normal + 3 * c.ring.radius * (s - 0.5) * t2).cast<float>());
      pts.push_back((c.ring.centre + 0.2 * c.ring.normal + c.ring.radius * (s - 0.5) * t1).cast<float>());
      pts.push_back((c.ring.centre + 0.5 * t2 + s * t1).cast<float>());
    }
    pts.push_back(c.ring.centre.cast<float>());  // on the axis
    const RingFit fit{{c.ring.centre + Vec3d(0.002, -0.001, 0.003), c.ring.normal, c.ring.radius * 0.98}, c.tube, {}};
    RingTolerances tol;
    tol.slab_height = 0.04;
    // The steps' values themselves: every lane of an eight-lane step equals
    // the four-lane step's lane for that point, bit for bit.
    detail::RingLaneConstants k;
    k.centre = fit.circle.centre.cast<float>();
    k.normal = fit.circle.normal.cast<float>();
    k.radius = float(fit.circle.radius);
    k.tube = float(fit.tube_radius);
    k.sigmas = float(tol.noise_sigmas);
    k.floor = float(tol.residual_floor);
    k.sensor = tol.sensor;
    k.below_h = -0.04f;
    k.above_h = float(fit.circle.radius + fit.tube_radius);
    k.above_rho = float(fit.circle.radius + fit.tube_radius + tol.margin);
    std::size_t compared = 0;
    for (std::size_t i = 0; i < pts.size(); i += detail::kWideRingLanes) {
      detail::RingLaneValues wide, four;
      const bool any = detail::ring_lanes_avx2(pts, pts.size(), i, k, &wide);
      for (std::size_t half = i; half < std::min(pts.size(), i + detail::kWideRingLanes); half += detail::kPointLanes) {
        const bool any_four = detail::ring_lanes_four(pts, pts.size(), half, k, &four);
        if (!any) {
          ASSERT_FALSE(any_four) << "step " << half;
        }
        if (!any || !any_four) continue;
        for (std::size_t j = 0; j < std::min<std::size_t>(detail::kPointLanes, pts.size() - half); ++j, ++compared) {
          const std::size_t w = half - i + j;
          const float got[] = {wide.h[w], wide.qx[w], wide.qy[w], wide.qz[w], wide.rho[w], wide.e[w], wide.tol[w]};
          const float want[] = {four.h[j], four.qx[j], four.qy[j], four.qz[j], four.rho[j], four.e[j], four.tol[j]};
          for (int q = 0; q < 7; ++q) ASSERT_EQ(got[q], want[q]) << "point " << half + j << " value " << q;
        }
      }
    }
    EXPECT_GT(compared, pts.size() / 2);
    for (std::size_t drop = 0; drop < 8; ++drop) {
      const Span<const Vec3f> use(pts.data(), pts.size() - drop);
      std::vector<std::uint8_t> four(use.size(), 9), eight(use.size(), 9);
      set_simd_level(SimdLevel::kBaseline);
      const RingStatistics a = ring_statistics(use, fit, tol, four.data());
      set_simd_level(SimdLevel::kAvx512);
      const RingStatistics b = ring_statistics(use, fit, tol, eight.data());
      ASSERT_EQ(four, eight) << use.size() << " points";
      EXPECT_EQ(a.slab_points, b.slab_points);
      EXPECT_EQ(a.ring_points, b.ring_points);
      EXPECT_EQ(a.hole_points, b.hole_points);
      EXPECT_EQ(a.sectors, b.sectors);
      EXPECT_EQ(a.hole_ratio, b.hole_ratio);
      EXPECT_EQ(a.coverage, b.coverage);
      EXPECT_GT(a.ring_points, 500u);
      EXPECT_GT(a.hole_points, 50u);
    }
  }
}

// The tube estimate's eight-lane steps: every value equals the four-lane
// step's for that point bit for bit (NaN where it is NaN: a point on the
// axis), for every short last step, so lateral_tube_radius returns the
// same double at both SIMD levels.
TEST(LateralTubeRadius, EightLanesEqualFour) {
  if (detected_simd_level() < SimdLevel::kAvx2) GTEST_SKIP() << "no AVX2 on this CPU";
  const Circle3d rings[] = {{Vec3d(0.02, -0.03, 0.7), Vec3d(0.1, -0.2, -1).normalized(), 0.09},
                            {Vec3d(-0.3, 0.1, 2.6), Vec3d(0.5, 0.1, -1).normalized(), 0.15},
                            {Vec3d(0.4, -0.2, 1.4), Vec3d(0.9, 0, -0.4).normalized(), 0.07}};  // seen edge-on
  auto bits = [](float x) {
    std::uint32_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
  };
  for (const Circle3d& ring : rings) {
    std::vector<Vec3f> pts = torus_points(ring, 0.02, 0.003, 33);
    pts.push_back(ring.centre.cast<float>());  // on the axis: rho = 0
    const Circle3d fit{ring.centre + Vec3d(0.002, -0.001, 0.003), ring.normal, ring.radius * 0.98};
    const Vec3f c = fit.centre.cast<float>(), n = fit.normal.cast<float>();
    const float radius = float(fit.radius);
    std::size_t compared = 0;
    for (std::size_t drop = 0; drop < 8; ++drop) {
      const std::size_t count = pts.size() - drop;
      for (std::size_t i = 0; i < count; i += detail::kWideTubeLanes) {
        detail::TubeLaneValues wide, four;
        detail::tube_lanes_avx2(pts, count, i, c, n, radius, &wide);
        for (std::size_t half = i; half < std::min(count, i + detail::kWideTubeLanes); half += detail::kPointLanes) {
          detail::tube_lanes_four(pts, count, half, c, n, radius, &four);
          for (std::size_t j = 0; j < std::min<std::size_t>(detail::kPointLanes, count - half); ++j, ++compared) {
            const std::size_t w = half - i + j;
            const float got[] = {wide.qx[w], wide.qy[w], wide.qz[w], wide.rho[w], wide.e[w], wide.across2[w], wide.range2[w]};
            const float want[] = {four.qx[j], four.qy[j], four.qz[j], four.rho[j], four.e[j], four.across2[j], four.range2[j]};
            for (int q = 0; q < 7; ++q) ASSERT_EQ(bits(got[q]), bits(want[q])) << "point " << half + j << " value " << q;
          }
        }
      }
      const Span<const Vec3f> use(pts.data(), count);
      set_simd_level(SimdLevel::kBaseline);
      const double a = lateral_tube_radius(use, fit);
      set_simd_level(SimdLevel::kAvx512);
      EXPECT_EQ(lateral_tube_radius(use, fit), a) << count << " points";
      EXPECT_GT(a, 0.01);
    }
    EXPECT_GT(compared, 8 * (pts.size() - 8));
  }
}

#endif  // CPATCH_WIDE_KERNELS

// variance(p, g) skips the unit ray that noise(p) forms: both must give the
// same variance, along the ray (axial), across it (lateral) and between,
// near and far, and at the sensor's origin (no ray: lateral only).
TEST(RefinementOptions, PointVarianceEqualsTheNoiseModel) {
  RefinementOptions o;
  const Vec3d points[] = {{0.1, -0.2, 0.6}, {-0.8, 0.4, 2.9}, {0.0, 0.0, 1.5}, {1.2, 0.9, 3.5}};
  for (const Vec3d& p : points) {
    const Vec3d ray = p.normalized();
    const Vec3d across = ray.unitOrthogonal();
    const double sa = o.axial_sigma_per_m2 * p.z() * p.z(), sl = o.lateral_sigma_per_m * p.z();
    EXPECT_NEAR(o.variance(p, ray), sa * sa, 1e-12 * sa * sa);
    EXPECT_NEAR(o.variance(p, across), sl * sl, 1e-12 * sa * sa);
    for (double deg : {10.0, 45.0, 80.0}) {
      const double t = deg * kPi<double> / 180;
      const Vec3d g = std::cos(t) * ray + std::sin(t) * across;
      EXPECT_NEAR(o.variance(p, g), o.noise(p).variance(g), 1e-12 * sa * sa) << deg;
    }
  }
  const Vec3d g(0.0, 0.6, 0.8);
  EXPECT_EQ(o.variance(Vec3d::Zero(), g), o.noise(Vec3d::Zero()).variance(g));
  // Four points in float lanes (ring_statistics), the origin among them:
  // each lane is its point's variance to float precision, and finite.
  using L = Eigen::Array4f;
  L px, py, pz, gx, gy, gz;
  for (int j = 0; j < 4; ++j) {
    const Vec3d p = j == 3 ? Vec3d::Zero() : points[j];
    px[j] = float(p.x()), py[j] = float(p.y()), pz[j] = float(p.z());
    gx[j] = float(g.x()), gy[j] = float(g.y()), gz[j] = float(g.z());
  }
  const L lanes = o.variance(px, py, pz, gx, gy, gz);
  for (int j = 0; j < 4; ++j) {
    const double expected = o.variance(Vec3d(px[j], py[j], pz[j]), g.cast<float>().cast<double>());
    ASSERT_TRUE(std::isfinite(lanes[j])) << j;
    EXPECT_NEAR(lanes[j], expected, 1e-5 * expected) << j;
  }
}

TEST(RefinementOptions, Validate) {
  RefinementOptions o;
  EXPECT_TRUE(o.validate());
  o.huber_sigmas = 0;
  std::string why;
  EXPECT_FALSE(o.validate(&why));
  EXPECT_NE(why.find("huber_sigmas"), std::string::npos);
  o = {};
  o.max_iterations = 0;
  EXPECT_FALSE(o.validate());
}

}  // namespace
}  // namespace cpatch
