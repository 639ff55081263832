#include "cpatch/fit/patch_fitter.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "support/synthetic_patch.hpp"
#include "support/test_helpers.hpp"

namespace cpatch {
namespace {

using testing::angle_between;

using testing::grid_samples;
using testing::reference_patch;
using testing::sample_patch;

Patchd posed(const Surface<double>& s, const Bound<double>& b) {
  const Mat3d R = so3_exp(Vec3d(0.2, 0.4, -0.7)) * Mat3d(Vec3d(-1, 1, -1).asDiagonal());
  return Patchd(s, b, RigidTransformd{R, Vec3d(-0.1, 0.08, 1.2)});
}

FitResult<double> fit(const std::vector<Vec3d>& pts, const FitOptions& o = {}) {
  FitWorkspace<double> ws;
  return fit_patch<double, double>(Span<const Vec3d>(pts), Span<const Mat3d>(), o, ws);
}

// Noise-free samples symmetric about the apex: the normal line through the
// centroid is the patch axis, so the fit is exact. 1e-9 relative leaves
// room for the ~1e-13 the double-precision solve actually reaches.
struct ExactCase {
  Surface<double> surface;
  Bound<double> bound;
  std::optional<SurfaceType> forced;
};

class ExactRecovery : public ::testing::TestWithParam<ExactCase> {};

TEST_P(ExactRecovery, RecoversPatchFromItsOwnSamples) {
  const ExactCase c = GetParam();
  const Patchd truth = posed(c.surface, c.bound);
  FitOptions o;
  o.surface_type = c.forced;
  if (c.bound.type() != BoundType::kEllipse || c.surface.type() == SurfaceType::kPlane) o.bound_type = c.bound.type();
  const auto r = fit(grid_samples(truth, 7), o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.patch.surface().type(), c.surface.type());
  EXPECT_EQ(r.patch.bound().type(), c.bound.type());
  const double kscale = std::max(1.0, truth.surface().max_abs_curvature());
  EXPECT_NEAR(r.patch.surface().kx(), truth.surface().kx(), 1e-9 * kscale);
  EXPECT_NEAR(r.patch.surface().ky(), truth.surface().ky(), 1e-9 * kscale);
  EXPECT_LT(angle_between(r.patch.normal(), truth.normal()), 1e-9);
  // The apex: exact for curved patches; planes and cylinders slide along
  // their invariant directions to the points' mean, which the grid puts at the apex.
  EXPECT_LT((r.patch.center() - truth.center()).norm(), 1e-9);
  EXPECT_LT(r.final_cost, 1e-16);
}

INSTANTIATE_TEST_SUITE_P(
    EverySurface, ExactRecovery,
    ::testing::Values(
        ExactCase{Surface<double>::elliptic_paraboloid(8, 20), Bound<double>::ellipse(0.04, 0.03), std::nullopt},
        ExactCase{Surface<double>::hyperbolic_paraboloid(-9, 15), Bound<double>::ellipse(0.04, 0.035), std::nullopt},
        ExactCase{Surface<double>::cylindric_paraboloid(12), Bound<double>::rectangle(0.04, 0.03), std::nullopt},
        ExactCase{Surface<double>::circular_paraboloid(-14), Bound<double>::circle(0.04), std::nullopt},
        ExactCase{Surface<double>::plane(), Bound<double>::ellipse(0.05, 0.03), std::nullopt},
        ExactCase{Surface<double>::plane(), Bound<double>::rectangle(0.05, 0.03), std::nullopt},
        ExactCase{Surface<double>::plane(), Bound<double>::circle(0.04), SurfaceType::kPlane},
        ExactCase{Surface<double>::elliptic_paraboloid(8, 20), Bound<double>::ellipse(0.04, 0.03),
                  SurfaceType::kEllipticParaboloid},
        ExactCase{Surface<double>::circular_paraboloid(10), Bound<double>::circle(0.04),
                  SurfaceType::kCircularParaboloid},
        ExactCase{Surface<double>::sphere(10), Bound<double>::circle(0.04), SurfaceType::kSphere},
        ExactCase{Surface<double>::circular_cylinder(-15), Bound<double>::rectangle(0.05, 0.03),
                  SurfaceType::kCircularCylinder}));

TEST(FitPatch, FreeCentreRecoversFromRandomSamples) {
  // Random samples put the centroid off the axis; the free apex still fits exactly.
  const Patchd truth = reference_patch();
  const auto s = sample_patch(truth, 60, 3);
  FitOptions o;
  o.centre = CentreMode::kFree;
  const auto r = fit(s.points, o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_NEAR(r.patch.surface().kx(), 8.0, 1e-8);
  EXPECT_NEAR(r.patch.surface().ky(), 20.0, 1e-8);
  EXPECT_LT(angle_between(r.patch.normal(), truth.normal()), 1e-9);
  EXPECT_LT((r.patch.center() - truth.center()).norm(), 1e-10);
}

TEST(FitPatch, FreeCentreOnNoisyNeighbourhoodsIsAsGoodAsTheNormalLine) {
  // 200 reference neighbourhoods (50 points, Kinect noise at 1 m): uniform
  // over the bound, so the normal line through the centroid passes near the
  // apex and both modes estimate the same patch. Measured: 196 of 200 free
  // fits usable, 2 at max_iterations, median apex error 3.9 mm (3.8 on the
  // normal line), median curvature error 3.6 1/m (3.5). Before the free
  // apex was released from the normal-line fit on the geometric residual:
  // 151 at max_iterations and a median apex error of 23 mm.
  const Patchd truth = reference_patch();
  const auto neighbourhoods = testing::reference_neighbourhoods(50, 200);
  FitWorkspace<double> ws;
  std::vector<double> apex_error[2], k_error[2];
  int usable = 0, max_iterations = 0;
  for (const auto& s : neighbourhoods) {
    for (int mode = 0; mode < 2; ++mode) {
      FitOptions o;
      o.centre = mode == 1 ? CentreMode::kFree : CentreMode::kOnNormalLine;
      const auto r = fit_patch<double, double>(Span<const Vec3d>(s.points), Span<const Mat3d>(s.covariances), o, ws);
      if (mode == 1) {
        usable += r.ok() ? 1 : 0;
        max_iterations += r.status == FitStatus::kMaxIterations ? 1 : 0;
        if (!r.ok()) {
          EXPECT_EQ(r.status, FitStatus::kDegenerate) << r.message;
        }
      }
      if (!r.ok()) continue;
      apex_error[mode].push_back((r.patch.center() - truth.center()).norm());
      k_error[mode].push_back(std::hypot(r.patch.surface().kx() - 8.0, r.patch.surface().ky() - 20.0));
    }
  }
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  EXPECT_GE(usable, 190);
  EXPECT_LE(max_iterations, 10);
  EXPECT_LT(median(apex_error[1]), 1.2 * median(apex_error[0]));
  EXPECT_LT(median(apex_error[1]), 0.005);
  EXPECT_LT(median(k_error[1]), 1.2 * median(k_error[0]));
}

TEST(FitPatchBadInput, FreeApexOutsideThePointsIsDegenerate) {
  // Exact samples of a paraboloid's flank, 10 cm from its apex: the free
  // apex runs to the true one, outside the 4 cm square of points.
  const Patchd truth = posed(Surface<double>::elliptic_paraboloid(8, 20), Bound<double>::ellipse(0.2, 0.2));
  std::vector<Vec3d> pts;
  for (int i = -4; i <= 4; ++i) {
    for (int j = -4; j <= 4; ++j) pts.push_back(truth.point_at(0.1 + 0.005 * i, 0.005 * j));
  }
  FitOptions o;
  o.centre = CentreMode::kFree;
  o.max_iterations = 1000;  // the crawl along the flank takes a few hundred steps
  const auto r = fit(pts, o);
  EXPECT_EQ(r.status, FitStatus::kDegenerate);
  EXPECT_NE(r.message.find("free apex left the points"), std::string::npos) << r.message;
  // On the normal line the same points give a patch.
  EXPECT_TRUE(fit(pts).ok());
}

TEST(FitPatch, NormalLineFitDescribesTheSurfaceAtItsApex) {
  // With the apex on the normal line, the fit is the paraboloid osculating
  // the true surface where that line meets it: the fitted apex lies on the
  // true surface and the normals agree there to second order.
  const Patchd truth = reference_patch();
  const auto s = sample_patch(truth, 60, 3);
  const auto r = fit(s.points);
  ASSERT_TRUE(r.ok()) << r.message;
  const Vec3d apex_local = truth.to_local(r.patch.center());
  EXPECT_LT(std::abs(truth.surface().implicit(apex_local)), 1e-5);
  EXPECT_LT(angle_between(r.patch.normal(), truth.normal_at(apex_local.x(), apex_local.y())), 5e-3);
}

TEST(FitPatch, NormalPointsTowardTheViewpoint) {
  const Patchd truth = reference_patch();
  auto pts = grid_samples(truth, 6);
  FitOptions o;
  auto r = fit(pts, o);
  ASSERT_TRUE(r.ok());
  EXPECT_GT(r.patch.normal().dot(-r.patch.center()), 0.0);
  // From behind the patch, the frame flips and the curvature signs with it.
  o.viewpoint = truth.center() + 2.0 * (truth.center() - Vec3d::Zero());
  r = fit(pts, o);
  ASSERT_TRUE(r.ok());
  EXPECT_LT(r.patch.normal().dot(-r.patch.center()), 0.0);
  EXPECT_NEAR(r.patch.surface().ky(), -20.0, 1e-8);
}

TEST(FitPatch, FloatAgreesWithDouble) {
  const Patchd truth = reference_patch();
  const auto s = sample_patch(truth, 50, 5, nullptr);
  std::vector<Vec3f> pf;
  for (const auto& p : s.points) pf.push_back(p.cast<float>());
  FitWorkspace<float> wsf;
  const auto rf = fit_patch<float, float>(Span<const Vec3f>(pf), Span<const Mat3f>(), FitOptions{}, wsf);
  const auto rd = fit(s.points);
  ASSERT_TRUE(rf.ok()) << rf.message;
  ASSERT_TRUE(rd.ok());
  // float coordinates carry ~6e-8 m of rounding at 1 m; over a 4 cm patch
  // that moves curvatures by ~1e-3 relative.
  EXPECT_NEAR(rf.patch.surface().ky(), rd.patch.surface().ky(), 0.05);
  EXPECT_NEAR(rf.patch.surface().kx(), rd.patch.surface().kx(), 0.05);
  EXPECT_LT(angle_between(rf.patch.normal().cast<double>(), rd.patch.normal()), 1e-4);
}

TEST(FitPatch, IsDeterministic) {
  const auto s = sample_patch(reference_patch(), 50, 9, nullptr);
  const auto a = fit(s.points), b = fit(s.points);
  EXPECT_EQ(a.patch.surface(), b.patch.surface());
  EXPECT_EQ(a.patch.pose().rotation, b.patch.pose().rotation);
  EXPECT_EQ(a.patch.center(), b.patch.center());
  EXPECT_EQ(a.iterations, b.iterations);
}

// ---- Bad input: every path returns its status and says why. -------------

TEST(FitPatchBadInput, Empty) {
  const auto r = fit({});
  EXPECT_EQ(r.status, FitStatus::kTooFewPoints);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.message.find("no points"), std::string::npos);
}

TEST(FitPatchBadInput, ThreePoints) {
  const auto r = fit({Vec3d(0, 0, 1), Vec3d(0.01, 0, 1), Vec3d(0, 0.01, 1)});
  EXPECT_EQ(r.status, FitStatus::kTooFewPoints);
  EXPECT_NE(r.message.find("3 usable points"), std::string::npos) << r.message;
}

TEST(FitPatchBadInput, Collinear) {
  std::vector<Vec3d> pts;
  for (int i = 0; i < 30; ++i) pts.emplace_back(0.001 * i, 0.002 * i, 1.0 + 0.0005 * i);
  const auto r = fit(pts);
  EXPECT_EQ(r.status, FitStatus::kDegenerate);
  EXPECT_NE(r.message.find("collinear"), std::string::npos) << r.message;
}

TEST(FitPatchBadInput, Duplicates) {
  const std::vector<Vec3d> pts(40, Vec3d(0.1, 0.2, 1.3));
  const auto r = fit(pts);
  EXPECT_EQ(r.status, FitStatus::kDegenerate);
  EXPECT_NE(r.message.find("coincide"), std::string::npos) << r.message;
}

TEST(FitPatchBadInput, AllNaN) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Vec3d> pts(40, Vec3d(nan, 0, 1));
  const auto r = fit(pts);
  EXPECT_EQ(r.status, FitStatus::kNonFiniteInput);
  EXPECT_EQ(r.points_skipped, 40);
}

TEST(FitPatchBadInput, SomeNaNAndInfAreSkipped) {
  auto pts = grid_samples(reference_patch(), 6);
  const std::size_t n = pts.size();
  pts.insert(pts.begin() + 3, Vec3d(std::numeric_limits<double>::quiet_NaN(), 0, 1));
  pts.push_back(Vec3d(0, std::numeric_limits<double>::infinity(), 1));
  const auto r = fit(pts);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.points_used, static_cast<int>(n));
  EXPECT_EQ(r.points_skipped, 2);
}

// A double point beyond float's range is not finite once a float fit
// reads it: skipped like a NaN, not fitted as an infinite coordinate.
TEST(FitPatchBadInput, PointsBeyondTheScalarsRangeAreSkipped) {
  auto pts = grid_samples(reference_patch(), 6);
  const std::size_t n = pts.size();
  pts.insert(pts.begin() + 5, Vec3d(0.1, 0.2, 1e39));
  FitWorkspace<float> ws;
  const auto r = fit_patch<float, double>(Span<const Vec3d>(pts), Span<const Mat3f>(), FitOptions{}, ws);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.points_used, static_cast<int>(n));
  EXPECT_EQ(r.points_skipped, 1);
}

TEST(FitPatchBadInput, BadCovariancesAreSkipped) {
  const auto s = sample_patch(reference_patch(), 30, 2);
  std::vector<Mat3d> cov(s.points.size(), Mat3d::Identity() * 1e-6);
  cov[0] = -Mat3d::Identity();
  cov[1](0, 0) = std::numeric_limits<double>::quiet_NaN();
  FitWorkspace<double> ws;
  const auto r = fit_patch<double, double>(Span<const Vec3d>(s.points), Span<const Mat3d>(cov), FitOptions{}, ws);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.points_skipped, 2);
  // A covariance list of the wrong length is an options error.
  cov.pop_back();
  const auto bad = fit_patch<double, double>(Span<const Vec3d>(s.points), Span<const Mat3d>(cov), FitOptions{}, ws);
  EXPECT_EQ(bad.status, FitStatus::kInvalidOptions);
}

TEST(FitPatchBadInput, InvalidOptionsNameTheField) {
  const auto pts = grid_samples(reference_patch(), 5);
  struct Case {
    void (*apply)(FitOptions&);
    const char* field;
  };
  const Case cases[] = {
      {[](FitOptions& o) { o.min_points = 2; }, "min_points"},
      {[](FitOptions& o) { o.max_points = 5; }, "max_points"},
      {[](FitOptions& o) { o.bound_containment = 1.0; }, "bound_containment"},
      {[](FitOptions& o) { o.robust_scale = -1; }, "robust_scale"},
      {[](FitOptions& o) { o.type_tolerance = std::nan(""); }, "type_tolerance"},
      {[](FitOptions& o) { o.max_iterations = 0; }, "max_iterations"},
      {[](FitOptions& o) { o.initial_lambda = 0; }, "initial_lambda"},
      {[](FitOptions& o) { o.lambda_factor = 1; }, "lambda_factor"},
      {[](FitOptions& o) { o.viewpoint.x() = std::nan(""); }, "viewpoint"},
      {[](FitOptions& o) { o.max_curvature_ratio = 0; }, "max_curvature_ratio"},
      {[](FitOptions& o) { o.bound_type = BoundType::kConvexQuad; }, "quad"},
  };
  for (const auto& c : cases) {
    FitOptions o;
    c.apply(o);
    const auto r = fit(pts, o);
    EXPECT_EQ(r.status, FitStatus::kInvalidOptions) << c.field;
    EXPECT_NE(r.message.find(c.field), std::string::npos) << r.message;
  }
}

TEST(FitPatchBadInput, ForcedTypeThatDoesNotFit) {
  const Patchd saddle = posed(Surface<double>::hyperbolic_paraboloid(-10, 15), Bound<double>::ellipse(0.04, 0.04));
  FitOptions o;
  o.surface_type = SurfaceType::kEllipticParaboloid;
  const auto r = fit(grid_samples(saddle, 6), o);
  EXPECT_EQ(r.status, FitStatus::kDegenerate);
  EXPECT_NE(r.message.find("elliptic"), std::string::npos) << r.message;
}

/// 120 points of a 3 cm disk on the paraboloid z = 1 + 10 (x^2 + y^2)
/// (k = 20 1/m) with Gaussian noise of `sigma` along z.
std::vector<Vec3d> noisy_bowl(double sigma, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> noise(0, sigma);
  std::vector<Vec3d> pts;
  while (pts.size() < 120) {
    const double x = 0.03 * u(rng), y = 0.03 * u(rng);
    if (x * x + y * y <= 0.03 * 0.03) pts.emplace_back(x, y, 1.0 + 10 * (x * x + y * y) + noise(rng));
  }
  return pts;
}

TEST(FitPatchBadInput, NoiseTooLargeForThePatchEndsDegenerateNotAsANeedle) {
  // Noise of half the patch radius, unit weights: the algebraic cost falls
  // toward infinite curvature (each residual tends to the distance from
  // the axis over 2, below the noise). The fit used to end at |k| ~ 1e15 1/m.
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const auto r = fit(noisy_bowl(0.015, seed));
    EXPECT_EQ(r.status, FitStatus::kDegenerate) << "seed " << seed << ": k = " << r.patch.surface().ky();
    EXPECT_NE(r.message.find("max_curvature_ratio"), std::string::npos) << r.message;
  }
  // The same patch with 2 mm of noise is determined, and fits near k = 20.
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const auto r = fit(noisy_bowl(0.002, seed));
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_NEAR(std::abs(r.patch.surface().kx()), 20, 4) << "seed " << seed;
    EXPECT_NEAR(std::abs(r.patch.surface().ky()), 20, 4) << "seed " << seed;
  }
}

/// 100 points of the visible half of a tube (radius a, axis along y, 2 m in
/// front of the sensor) under a patch of half-length 3.4 cm, with depth
/// noise `sigma` along the ray and 1 mm across it, and those covariances.
struct NoisyStrip {
  std::vector<Vec3d> points;
  std::vector<Mat3d> covariances;
};
NoisyStrip noisy_tube_strip(double a, double sigma, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> depth(0, sigma), lateral(0, 0.001);
  const double half_length = 0.034;
  NoisyStrip s;
  while (s.points.size() < 100) {
    const double x = a * u(rng), y = half_length * u(rng);
    if (x * x + y * y > half_length * half_length) continue;
    s.points.emplace_back(x + lateral(rng), y + lateral(rng), 2.0 - std::sqrt(a * a - x * x) + depth(rng));
    s.covariances.push_back(Vec3d(1e-6, 1e-6, sigma * sigma).asDiagonal());
  }
  return s;
}

TEST(FitPatch, DepthNoiseWiderThanTheTubeStillGivesTheNormal) {
  // A 3.6 cm wide tube under 1.5 cm of depth noise: the points' spread is
  // least across the tube, not along the ray. The plane start takes the
  // noise covariance out of the scatter, so LM starts facing the sensor.
  // Measured: 39 of 40 fits within 25 deg (median 7.6 deg over the fits
  // that succeeded); from the raw scatter's axes, 19 of 40 (median 20.8
  // deg) and 15 fits ran toward the curvature limit (kDegenerate).
  int facing = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const NoisyStrip s = noisy_tube_strip(0.018, 0.015, seed);
    FitWorkspace<double> ws;
    const auto r = fit_patch<double, double>(Span<const Vec3d>(s.points), Span<const Mat3d>(s.covariances),
                                             FitOptions(), ws);
    if (r.ok() && r.patch.normal().dot(-Vec3d::UnitZ()) > std::cos(25.0 * kPi<double> / 180.0)) ++facing;
  }
  EXPECT_GE(facing, 36);
}

TEST(FitPatch, StronglyCurvedPatchesAreWithinTheCurvatureLimit) {
  // |k| r = 3.5 (a 1.3 cm tube under a 4 cm patch, 6 cm deep at the
  // edge) is recovered (the quadric start is far off at such depths, and
  // LM stops at the function tolerance 1e-3 of k short of exact); the limit
  // (|k| r = 10 by default) stops only needles.
  const Patchd tube = posed(Surface<double>::cylindric_paraboloid(75), Bound<double>::rectangle(0.04, 0.04));
  FitOptions o;
  o.bound_type = BoundType::kRectangle;
  const auto r = fit(grid_samples(tube, 9), o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_NEAR(r.patch.surface().ky(), 75, 0.075);
  // A limit below the patch's own curvature refuses it, with the reason.
  o.max_curvature_ratio = 1;
  const auto capped = fit(grid_samples(tube, 9), o);
  EXPECT_EQ(capped.status, FitStatus::kDegenerate);
  EXPECT_NE(capped.message.find("curvature runs to the limit"), std::string::npos) << capped.message;
}

TEST(FitPatchBadInput, SubsamplesToMaxPoints) {
  const auto s = sample_patch(reference_patch(), 500, 4);
  FitOptions o;
  o.max_points = 100;
  const auto r = fit(s.points, o);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.points_used, 100);
  EXPECT_EQ(r.points_skipped, 400);
}

// ---- Type decision is scale-aware. --------------------------------------

TEST(FitPatchType, NearlyFlatIsAPlaneAtPatchScale) {
  // |k| r = 0.1 * 0.04 = 0.004 < 0.02: a plane for a 4 cm patch ...
  const Patchd gentle = posed(Surface<double>::elliptic_paraboloid(0.1, 0.12), Bound<double>::ellipse(0.04, 0.04));
  EXPECT_EQ(fit(grid_samples(gentle, 6)).patch.surface().type(), SurfaceType::kPlane);
  // ... but the same curvature over 40 cm is curved (|k| r = 0.04).
  const Patchd wide = posed(Surface<double>::elliptic_paraboloid(0.1, 0.2), Bound<double>::ellipse(0.4, 0.4));
  EXPECT_EQ(fit(grid_samples(wide, 6)).patch.surface().type(), SurfaceType::kEllipticParaboloid);
}

}  // namespace
}  // namespace cpatch

namespace cpatch {
namespace {

TEST(FitPatchGeometric, RecoversExactPatchesToo) {
  for (const auto& s : {Surface<double>::elliptic_paraboloid(8, 20), Surface<double>::hyperbolic_paraboloid(-9, 15),
                        Surface<double>::circular_paraboloid(-14)}) {
    const Patchd truth = posed(s, Bound<double>::ellipse(0.04, 0.04));
    FitOptions o;
    o.residual = ResidualKind::kGeometric;
    const auto r = fit(grid_samples(truth, 6), o);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_NEAR(r.patch.surface().ky(), truth.surface().ky(), 1e-8);
    EXPECT_LT(angle_between(r.patch.normal(), truth.normal()), 1e-9);
    EXPECT_LT(r.final_cost, 1e-16);
  }
}

TEST(FitPatchGeometric, AgreesWithAlgebraicOnNoisyData) {
  // The two residuals coincide to first order in the distance; at Kinect
  // noise (4 mm) on k = 20 1/m the second-order terms change each residual
  // by several per cent, so the fits may differ by a fraction of a sigma,
  // but never by more than the noise itself moves them.
  const SensorModel kinect = DisparityRangeError::kinect();
  const auto s = sample_patch(reference_patch(), 60, 21, &kinect);
  FitWorkspace<double> ws;
  FitOptions alg, geo;
  alg.surface_type = geo.surface_type = SurfaceType::kEllipticParaboloid;
  geo.residual = ResidualKind::kGeometric;
  const auto a = fit_patch<double, double>(Span<const Vec3d>(s.points), Span<const Mat3d>(s.covariances), alg, ws);
  const auto g = fit_patch<double, double>(Span<const Vec3d>(s.points), Span<const Mat3d>(s.covariances), geo, ws);
  ASSERT_TRUE(a.ok() && g.ok()) << g.message;
  const double sigma_ky = std::sqrt(a.covariance(kCovKy, kCovKy));
  EXPECT_LT(std::abs(a.patch.surface().ky() - g.patch.surface().ky()), sigma_ky);
  EXPECT_LT(angle_between(a.patch.normal(), g.patch.normal()), std::sqrt(a.covariance(kCovRotX, kCovRotX)));
}

}  // namespace
}  // namespace cpatch
