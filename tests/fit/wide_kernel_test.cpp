// The run-time dispatched kernels (wide_algebraic_kernel.hpp) against the
// baseline one on the same point sets and states, and the quadric start's
// sums (quadric_initialisation.hpp) against their definition at every
// level: every size around the block widths (padding), double and float,
// full and cost-only; and the
// level switch (simd_level.hpp) end to end through fit_patch. Levels this
// CPU lacks are skipped, not faked.
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "cpatch/fit/patch_fitter.hpp"

namespace cpatch {
namespace {

template <typename S>
struct KernelCase {
  PointSet<S> set;
  SurfaceModel<S> model = surface_model<S>(SurfaceType::kEllipticParaboloid, CentreMode::kOnNormalLine);
  ModelState<S> state;
  Vec3<S> n0;
};

// n noisy points of a paraboloid about 1 m away with Kinect covariances,
// and a state near (not at) the patch.
template <typename S>
KernelCase<S> make_case(int n, std::mt19937& rng) {
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(-1, 1);
  const double kx = 20 * u(rng), ky = 20 * u(rng);
  std::vector<Vec3<S>> pts;
  for (int i = 0; i < n; ++i) {
    const double x = 0.04 * u(rng), y = 0.04 * u(rng);
    pts.push_back(Vec3<S>(S(x), S(y), S(1.0 + 0.5 * (kx * x * x + ky * y * y) + 0.002 * g(rng))));
  }
  KernelCase<S> c;
  const SensorModel sensor(DisparityRangeError::kinect());
  gather_points<S, S>(Span<const Vec3<S>>(pts.data(), pts.size()), Span<const Mat3<S>>(), &sensor, 512, c.set);
  c.state.rotation = Eigen::AngleAxis<S>(S(0.2 * u(rng)), Vec3<S>(S(u(rng)), S(u(rng)), S(1)).normalized())
                         .toRotationMatrix() *
                     Mat3<S>(Vec3<S>(1, -1, -1).asDiagonal());
  c.state.apex = Vec3<S>(S(0.003 * u(rng)), S(0.003 * u(rng)), S(0.003 * u(rng)));
  c.state.k = Vec3<S>(S(kx + u(rng)), S(ky + u(rng)), S(0));
  c.n0 = Vec3<S>(S(0.1 * u(rng)), S(0.1 * u(rng)), S(-1)).normalized();
  return c;
}

template <typename S>
void expect_levels_agree(double tolerance) {
  std::mt19937 rng(11);
  const SimdLevel top = detected_simd_level();
  if (top == SimdLevel::kBaseline) GTEST_SKIP() << "this CPU has neither AVX2 nor AVX-512";
  for (int n : {1, 3, 7, 8, 9, 15, 16, 17, 31, 50, 64, 100, 257}) {
    const KernelCase<S> c = make_case<S>(n, rng);
    NormalEquations<S, 6> base;
    ASSERT_TRUE((evaluate_algebraic<S, 6>(c.set, c.model, c.state, c.n0, RobustLoss::kNone, S(1), base, nullptr,
                                          SimdLevel::kBaseline)));
    for (SimdLevel level : {SimdLevel::kAvx2, SimdLevel::kAvx512}) {
      if (static_cast<int>(level) > static_cast<int>(top)) continue;
      NormalEquations<S, 6> wide;
      ASSERT_TRUE((evaluate_algebraic<S, 6>(c.set, c.model, c.state, c.n0, RobustLoss::kNone, S(1), wide, nullptr,
                                            level)));
      EXPECT_NEAR(double(wide.cost), double(base.cost), tolerance * double(base.cost)) << to_string(level) << " n=" << n;
      const double jtj_scale = double(base.jtj.norm()), jtr_scale = double(base.jtj.diagonal().cwiseSqrt().norm()) *
                                                                        std::sqrt(double(base.cost));
      EXPECT_LE(double((wide.jtj - base.jtj).norm()), tolerance * jtj_scale) << to_string(level) << " n=" << n;
      EXPECT_LE(double((wide.jtr - base.jtr).norm()), tolerance * jtr_scale) << to_string(level) << " n=" << n;
      // The cost-only kernel is the full one's first half: bit-identical cost.
      S cost = S(-1);
      ASSERT_TRUE(evaluate_algebraic_cost<S>(c.set, c.model, c.state, RobustLoss::kNone, S(1), cost, level));
      EXPECT_EQ(cost, wide.cost) << to_string(level) << " n=" << n;
    }
  }
}

TEST(WideKernel, DoubleMatchesTheBaselineKernel) { expect_levels_agree<double>(1e-12); }
TEST(WideKernel, FloatMatchesTheBaselineKernel) { expect_levels_agree<float>(2e-4); }

TEST(WideKernel, NonFiniteStatesAreRefusedAtEveryLevel) {
  std::mt19937 rng(5);
  KernelCase<double> c = make_case<double>(40, rng);
  c.state.k.x() = std::nan("");
  for (SimdLevel level : {SimdLevel::kBaseline, SimdLevel::kAvx2, SimdLevel::kAvx512}) {
    if (static_cast<int>(level) > static_cast<int>(detected_simd_level())) continue;
    NormalEquations<double, 6> ne;
    EXPECT_FALSE((evaluate_algebraic<double, 6>(c.set, c.model, c.state, c.n0, RobustLoss::kNone, 1.0, ne, nullptr,
                                                level)))
        << to_string(level);
    double cost = 0;
    EXPECT_FALSE(evaluate_algebraic_cost<double>(c.set, c.model, c.state, RobustLoss::kNone, 1.0, cost, level));
  }
}

// The quadric start's normal equations from their 21 moment sums, at every
// level, against sum w phi phi^T and sum w z phi written out per point
// (phi = (x^2, xy, y^2, x, y, 1) in the plane frame, w = 1 / n^T Sigma n).
template <typename S>
void expect_quadric_sums_match_their_definition(double tolerance) {
  std::mt19937 rng(17);
  for (int n : {1, 3, 7, 8, 9, 16, 17, 50, 257}) {
    KernelCase<S> c = make_case<S>(n, rng);
    PlaneEstimate<S> plane;
    plane.frame = c.state.rotation;
    Eigen::Matrix<double, 6, 6> A_ref = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> b_ref = Eigen::Matrix<double, 6, 1>::Zero();
    double wzz = 0;  // bounds |b(r)| by sqrt(A(r, r) wzz) (Cauchy-Schwarz)
    const Vec3d nrm = plane.normal().template cast<double>();
    for (int i = 0; i < c.set.size; ++i) {
      const Vec3d q = plane.frame.template cast<double>().transpose() * c.set.point(i).template cast<double>();
      const double w = 1.0 / nrm.dot(c.set.covariance(i).template cast<double>() * nrm);
      Eigen::Matrix<double, 6, 1> phi;
      phi << q.x() * q.x(), q.x() * q.y(), q.y() * q.y(), q.x(), q.y(), 1.0;
      A_ref += w * phi * phi.transpose();
      b_ref += w * q.z() * phi;
      wzz += w * q.z() * q.z();
    }
    for (SimdLevel level : {SimdLevel::kBaseline, SimdLevel::kAvx2, SimdLevel::kAvx512}) {
      if (static_cast<int>(level) > static_cast<int>(detected_simd_level())) continue;
      Eigen::Matrix<S, 6, 6> A;
      Eigen::Matrix<S, 6, 1> b;
      accumulate_quadric_normal_equations(c.set, plane, A, b, level);
      // Entry by entry, each relative to its own scale (the entries span
      // sum w (4 cm)^4 to sum w).
      for (int r = 0; r < 6; ++r) {
        EXPECT_NEAR(double(b[r]), b_ref[r], tolerance * std::sqrt(A_ref(r, r) * wzz))
            << to_string(level) << " n=" << n << " b(" << r << ")";
        for (int k = 0; k < 6; ++k) {
          EXPECT_NEAR(double(A(r, k)), A_ref(r, k), tolerance * std::sqrt(A_ref(r, r) * A_ref(k, k)))
              << to_string(level) << " n=" << n << " A(" << r << ", " << k << ")";
        }
      }
    }
  }
}

TEST(WideKernel, QuadricSumsMatchTheirDefinitionDouble) { expect_quadric_sums_match_their_definition<double>(1e-12); }
TEST(WideKernel, QuadricSumsMatchTheirDefinitionFloat) { expect_quadric_sums_match_their_definition<float>(2e-5); }

// set_simd_level caps the level; fits at every level agree to far below
// their noise (the same data, the same iterations).
TEST(SimdLevel, CapAndFitsAtEveryLevel) {
  const SimdLevel top = detected_simd_level();
  EXPECT_EQ(simd_level(), top);
  std::mt19937 rng(3);
  const KernelCase<double> c = make_case<double>(60, rng);
  std::vector<Vec3d> pts;
  for (int i = 0; i < c.set.size; ++i) pts.push_back(c.set.point(i) + c.set.origin);
  const SensorModel sensor(DisparityRangeError::kinect());
  FitWorkspace<double> ws;
  set_simd_level(SimdLevel::kBaseline);
  EXPECT_EQ(simd_level(), SimdLevel::kBaseline);
  const FitResult<double> base = fit_patch<double, double>(Span<const Vec3d>(pts.data(), pts.size()), sensor, FitOptions{}, ws);
  ASSERT_TRUE(base.ok()) << base.message;
  for (SimdLevel level : {SimdLevel::kAvx2, SimdLevel::kAvx512}) {
    set_simd_level(level);
    EXPECT_EQ(static_cast<int>(simd_level()), std::min(static_cast<int>(level), static_cast<int>(top)));
    const FitResult<double> r = fit_patch<double, double>(Span<const Vec3d>(pts.data(), pts.size()), sensor, FitOptions{}, ws);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_EQ(r.iterations, base.iterations) << to_string(level);
    EXPECT_NEAR(r.patch.surface().kx(), base.patch.surface().kx(), 1e-9) << to_string(level);
    EXPECT_NEAR(r.patch.surface().ky(), base.patch.surface().ky(), 1e-9) << to_string(level);
    EXPECT_LE((r.patch.pose().translation - base.patch.pose().translation).norm(), 1e-12) << to_string(level);
  }
  set_simd_level(SimdLevel::kAvx512);  // back to no cap
  EXPECT_EQ(simd_level(), top);
  EXPECT_STREQ(to_string(SimdLevel::kAvx512), "avx512");
}

}  // namespace
}  // namespace cpatch
