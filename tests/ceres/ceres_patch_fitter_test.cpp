// The Ceres backend against the fast solver on the same data (both minimise
// the same cost, so they must stop at the same minimum), its report and
// cost convention, its silence, and its bad-input statuses.
#include "cpatch/ceres/ceres_patch_fitter.hpp"

#include <limits>

#include <gtest/gtest.h>

#include "support/synthetic_patch.hpp"
#include "support/test_helpers.hpp"

namespace cpatch {
namespace {

using testing::angle_between;

using testing::reference_patch;
using testing::sample_patch;

Patchd posed(const Surface<double>& s, const Bound<double>& b) {
  const Mat3d R = so3_exp(Vec3d(0.2, 0.4, -0.7)) * Mat3d(Vec3d(-1, 1, -1).asDiagonal());
  return Patchd(s, b, RigidTransformd{R, Vec3d(-0.1, 0.08, 1.2)});
}

struct TypeCase {
  const char* name;
  Patchd truth;
  std::optional<SurfaceType> forced;
};

// Every surface type, at about 1.2 m. The cylinders' rectangles are 4 cm
// wide across the axis: at 3 cm a circular cylinder with k = 15 1/m sags
// 6.8 mm, 1.4 Kinect sigmas, and the robust (non-convex) costs then have
// several minima, of which the two solvers may find different ones (2 of 20
// seeds did); the cross-check needs one minimum to compare at.
std::vector<TypeCase> every_type() {
  return {
      {"reference_automatic", reference_patch(), std::nullopt},
      {"elliptic", reference_patch(), SurfaceType::kEllipticParaboloid},
      {"hyperbolic", posed(Surface<double>::hyperbolic_paraboloid(-9, 15), Bound<double>::ellipse(0.04, 0.035)),
       SurfaceType::kHyperbolicParaboloid},
      {"cylindric", posed(Surface<double>::cylindric_paraboloid(12), Bound<double>::rectangle(0.04, 0.04)),
       SurfaceType::kCylindricParaboloid},
      {"circular", posed(Surface<double>::circular_paraboloid(-14), Bound<double>::circle(0.04)),
       SurfaceType::kCircularParaboloid},
      {"plane", posed(Surface<double>::plane(), Bound<double>::ellipse(0.05, 0.03)), SurfaceType::kPlane},
      {"sphere", posed(Surface<double>::sphere(10), Bound<double>::circle(0.04)), SurfaceType::kSphere},
      {"circular_cylinder", posed(Surface<double>::circular_cylinder(-15), Bound<double>::rectangle(0.05, 0.04)),
       SurfaceType::kCircularCylinder},
  };
}

/// Both solvers to convergence at working precision: the fast path's
/// tolerances clamp to 100 eps (relative decrease) and 10 eps (steps);
/// Ceres's are 1e-15 relative in cost and step, 1e-13 in the gradient.
FitOptions tight(CentreMode mode, RobustLoss loss, std::optional<SurfaceType> type) {
  FitOptions o;
  o.centre = mode;
  o.robust_loss = loss;
  o.surface_type = type;
  o.function_tolerance = 1e-15;
  o.parameter_tolerance = 1e-15;
  o.max_iterations = 1000;
  return o;
}

CeresFitOptions tight_ceres() {
  CeresFitOptions c;
  c.gradient_tolerance = 1e-13;
  return c;
}

/// Differences between two fits of the same data, in units of the first
/// fit's standard deviations (and relative where stated).
struct Agreement {
  double k_sigma = 0, normal_sigma = 0, apex_sigma = 0;  ///< |difference| / sigma
  double k_rel = 0, cost_rel = 0, radius_rel = 0;
  double cov = 0;  ///< max |cov_a - cov_b|_ij / sqrt(cov_a_ii cov_a_jj)
};

/// b's covariance in a's frame: the frames may differ by a spin about the
/// normal where that spin is a gauge freedom (circular and spherical types).
Eigen::Matrix<double, 8, 8> in_frame_of(const FitResult<double>& a, const FitResult<double>& b) {
  const Mat3d M = a.patch.pose().rotation.transpose() * b.patch.pose().rotation;
  Eigen::Matrix<double, 8, 8> Q = Eigen::Matrix<double, 8, 8>::Identity();
  Q.block<3, 3>(2, 2) = M;
  Q.block<3, 3>(5, 5) = M;
  return Q * b.covariance * Q.transpose();
}

Agreement compare(const FitResult<double>& a, const FitResult<double>& b) {
  Agreement g;
  const auto& C = a.covariance;
  auto ratio = [](double d, double sigma) { return sigma > 0 ? d / sigma : (d == 0 ? 0.0 : HUGE_VAL); };
  const double dk = std::max(std::abs(a.patch.surface().kx() - b.patch.surface().kx()),
                             std::abs(a.patch.surface().ky() - b.patch.surface().ky()));
  g.k_sigma = ratio(dk, std::sqrt(std::max(C(kCovKx, kCovKx), C(kCovKy, kCovKy))));
  g.k_rel = dk / std::max(1.0, a.patch.surface().max_abs_curvature());
  g.normal_sigma = ratio(angle_between(a.patch.normal(), b.patch.normal()),
                         std::sqrt(std::max(C(kCovRotX, kCovRotX), C(kCovRotY, kCovRotY))));
  g.apex_sigma = ratio((a.patch.center() - b.patch.center()).norm(),
                       std::sqrt(C(kCovCx, kCovCx) + C(kCovCy, kCovCy) + C(kCovCz, kCovCz)));
  g.cost_rel = std::abs(a.final_cost - b.final_cost) / a.final_cost;
  Vec2<double> lo_a = Vec2<double>::Zero(), hi_a = lo_a, lo_b = lo_a, hi_b = lo_a;
  a.patch.bound().extent(lo_a, hi_a);
  b.patch.bound().extent(lo_b, hi_b);
  g.radius_rel = (hi_a - hi_b).cwiseAbs().maxCoeff() / hi_a.maxCoeff();
  // Parameters held fixed have zero rows in both; the others are compared
  // in a's frame, relative to their standard deviations.
  const Eigen::Matrix<double, 8, 8> D = C - in_frame_of(a, b);
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 8; ++j) {
      const double s = std::sqrt(C(i, i) * C(j, j));
      const double d = s > 0 ? std::abs(D(i, j)) / s : std::abs(b.covariance(i, j)) > 0 ? HUGE_VAL : 0.0;
      g.cov = std::max(g.cov, d);
    }
  }
  return g;
}

std::string describe(const FitResult<double>& r) {
  return std::string(to_string(r.status)) + " it " + std::to_string(r.iterations) + " cost " +
         std::to_string(r.final_cost) + " k " + std::to_string(r.patch.surface().kx()) + ", " +
         std::to_string(r.patch.surface().ky());
}

/// Kinect noise scaled by `noise_sd` (1 = the Kinect), with 10 % of the
/// points moved 3 cm * noise_sd behind the surface when a loss is on.
void run_agreement(RobustLoss loss, double noise_sd) {
  DisparityRangeError sensor = DisparityRangeError::kinect();
  sensor.disparity_variance_px2 *= noise_sd * noise_sd;
  sensor.pixel_variance_px2 *= noise_sd * noise_sd;
  const SensorModel model = sensor;
  const bool print = std::getenv("CPATCH_PRINT_AGREEMENT") != nullptr;
  for (const TypeCase& c : every_type()) {
    for (std::uint64_t seed : {11u, 12u, 13u}) {
      auto s = sample_patch(c.truth, 60, seed, &model);
      if (loss != RobustLoss::kNone) {
        for (int i = 0; i < 6; ++i) s.points[static_cast<std::size_t>(i * 10)] -= c.truth.normal() * 0.03 * noise_sd;
      }
      const FitOptions o = tight(CentreMode::kOnNormalLine, loss, c.forced);
      FitWorkspace<double> ws;
      const auto fast = fit_patch<double, double>(Span<const Vec3d>(s.points), Span<const Mat3d>(s.covariances), o, ws);
      CeresFitReport report;
      const auto slow = fit_patch_ceres<double>(Span<const Vec3d>(s.points), Span<const Mat3d>(s.covariances), o,
                                                tight_ceres(), &report);
      const std::string what = std::string(c.name) + " seed " + std::to_string(seed) + " loss " + to_string(loss) +
                               " [fast " + describe(fast) +
                               "; ceres " + describe(slow) + "]";
      // The same start, the same cost: the initial costs are the same sum.
      EXPECT_NEAR(slow.initial_cost, fast.initial_cost, 1e-12 * fast.initial_cost) << what;
      if (!fast.ok()) {  // e.g. a forced elliptic fit whose noisy kx comes out negative: both must say so
        EXPECT_EQ(slow.status, fast.status) << what;
        continue;
      }
      ASSERT_EQ(slow.status, FitStatus::kConverged) << what << ": " << report.solves.back().BriefReport();
      ASSERT_EQ(fast.status, FitStatus::kConverged) << what;
      ASSERT_EQ(fast.patch.surface().type(), slow.patch.surface().type()) << what;
      const Agreement g = compare(fast, slow);
      // Tolerances: see the comment above the tests.
      EXPECT_LT(g.k_sigma, 1e-4) << what;
      EXPECT_LT(g.normal_sigma, 1e-4) << what;
      EXPECT_LT(g.apex_sigma, 1e-4) << what;
      EXPECT_LT(g.k_rel, loss == RobustLoss::kNone ? 2e-6 : 2e-5) << what;
      EXPECT_LT(g.cost_rel, 1e-9) << what;
      EXPECT_LT(g.radius_rel, 1e-5) << what;
      EXPECT_LT(g.cov, 1e-4) << what;
      EXPECT_EQ(slow.parameters, fast.parameters) << what;
      EXPECT_EQ(slow.points_used, fast.points_used) << what;
      if (print) {
        std::printf("%-52s k %.1e s (%.1e rel)  n %.1e s  c %.1e s  cost %.1e  r %.1e  cov %.1e  it %d/%d\n",
                    what.substr(0, what.find(" [")).c_str(), g.k_sigma, g.k_rel, g.normal_sigma, g.apex_sigma,
                    g.cost_rel, g.radius_rel, g.cov, fast.iterations, slow.iterations);
      }
    }
  }
}

// Both solvers minimise the same cost from the same start and run to
// working precision, so they differ only by where each stops in the
// minimum's basin. Near the minimum the cost rises by (delta / sigma)^2 per
// parameter, so stopping once the relative decrease is ~1e-15 of a cost of
// ~30-200 leaves each parameter within ~1e-6 of its standard deviation,
// somewhat more under a robust loss, where the fast path's reweighting
// converges linearly. Measured when these cases also ran with a free centre
// (144 cases): curvature, normal and apex within 1.7e-6 sigma without a
// loss and 3.4e-6 sigma with one; curvatures within 3.2e-7 (1.2e-6)
// relative; costs within 8e-14; boundary radii within 7e-7; covariance
// entries within 3e-5 of their sigmas (3e-7 for least squares on the
// normal line). The tolerances are therefore in sigmas, 1e-4 of the fit's
// own standard deviation for curvature, normal and apex (at 1 m that is
// ~3e-4 1/m, ~2e-6 rad and ~0.3 um), 2e-6 (2e-5 under a loss) relative in
// curvature, 1e-9 in cost, 1e-5 in radii, 1e-4 of the sigmas in the
// covariance. The Kinect's own noise. (A free centre is refined on the
// geometric residual, which the Ceres backend does not have: it rejects
// the option, see InvalidOptionsNameTheField.)
TEST(CeresPatchFitter, AgreesWithTheFastSolverOnTheNormalLine) { run_agreement(RobustLoss::kNone, 1.0); }
TEST(CeresPatchFitter, AgreesWithTheFastSolverUnderHuberLoss) { run_agreement(RobustLoss::kHuber, 1.0); }
TEST(CeresPatchFitter, AgreesWithTheFastSolverUnderCauchyLoss) { run_agreement(RobustLoss::kCauchy, 1.0); }

// ---- Report, cost convention, defaults, silence. -------------------------

TEST(CeresPatchFitter, ReportsTwiceCeresCostAndEverySolve) {
  const SensorModel kinect = DisparityRangeError::kinect();
  const auto s = sample_patch(reference_patch(), 50, 7, &kinect);
  CeresFitReport report;
  const auto r = fit_patch_ceres<double>(Span<const Vec3d>(s.points), Span<const Mat3d>(s.covariances), FitOptions{},
                                         CeresFitOptions{}, &report);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.message.empty());
  ASSERT_EQ(report.solves.size(), 1u);  // elliptic: no reduced refit
  const auto& sum = report.solves.front();
  EXPECT_EQ(r.initial_cost, 2.0 * sum.initial_cost);
  EXPECT_EQ(r.final_cost, 2.0 * sum.final_cost);
  EXPECT_EQ(r.iterations, sum.num_successful_steps + sum.num_unsuccessful_steps - 1);  // Ceres counts its start
  EXPECT_EQ(sum.linear_solver_type_used, ceres::DENSE_QR);
  EXPECT_EQ(sum.num_threads_used, 1);
  // A chi-square: about one per degree of freedom with the right sensor model.
  EXPECT_GT(r.reduced_chi_square(), 0.5);
  EXPECT_LT(r.reduced_chi_square(), 2.0);
}

TEST(CeresPatchFitter, AutomaticTypeRefitsInTheReducedForm) {
  // A noise-free cylindric paraboloid: the general fit finds kx ~ 0, the
  // type decision reduces the model, and Ceres solves a second problem.
  const Patchd truth = posed(Surface<double>::cylindric_paraboloid(12), Bound<double>::rectangle(0.04, 0.03));
  const auto pts = testing::grid_samples(truth, 6);
  CeresFitReport report;
  const auto r = fit_patch_ceres<double>(Span<const Vec3d>(pts), Span<const Mat3d>(), FitOptions{}, CeresFitOptions{},
                                         &report);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.patch.surface().type(), SurfaceType::kCylindricParaboloid);
  EXPECT_EQ(report.solves.size(), 2u);
  EXPECT_NEAR(r.patch.surface().ky(), 12.0, 1e-8);
  EXPECT_LT(angle_between(r.patch.normal(), truth.normal()), 1e-9);
  EXPECT_EQ(r.parameters, 5);
}

// The type decision is the fast path's, the curvature sigmas included: on
// a flat 4 cm patch with Kinect noise the measured |k| of a few 1/m is far
// above the tolerance (|k| r < 0.02, 0.5 1/m) and only the significance
// test calls it a plane. A curved patch stays curved.
TEST(CeresPatchFitter, AutomaticTypeIsTheFastPathsOnNoisyPatches) {
  const SensorModel kinect = DisparityRangeError::kinect();
  FitWorkspace<double> ws;
  const Patchd flat = posed(Surface<double>::plane(), Bound<double>::ellipse(0.04, 0.04));
  const Patchd curved = posed(Surface<double>::elliptic_paraboloid(15, 25), Bound<double>::ellipse(0.04, 0.04));
  int planes = 0, elliptic = 0, same = 0;
  for (int t = 0; t < 100; ++t) {
    for (const bool is_flat : {true, false}) {
      const auto s = sample_patch(is_flat ? flat : curved, 80, 300 + t, &kinect);
      const auto c = fit_patch_ceres<double>(Span<const Vec3d>(s.points), Span<const Mat3d>(s.covariances),
                                             FitOptions{}, CeresFitOptions{});
      const auto f = fit_patch<double, double>(Span<const Vec3d>(s.points), Span<const Mat3d>(s.covariances),
                                               FitOptions{}, ws);
      ASSERT_TRUE(c.ok() && f.ok()) << c.message << f.message;
      const SurfaceType type = c.patch.surface().type();
      same += type == f.patch.surface().type();
      (is_flat ? planes : elliptic) += type == (is_flat ? SurfaceType::kPlane : SurfaceType::kEllipticParaboloid);
    }
  }
  // Both backends call 74 of the flat patches planes at this pose (both
  // curvatures within 2 sigma of zero; the tolerance alone called 1 a plane).
  EXPECT_GE(planes, 65);
  EXPECT_GE(elliptic, 95);
  // Default tolerances stop both solvers within ~1e-3 sigma of the minimum:
  // only a patch within that of the 2 sigma line could go either way
  // (measured: all 200 agree; 127 did under the old rule).
  EXPECT_GE(same, 198);
}

TEST(CeresPatchFitter, SensorModelOverloadAndFloatPoints) {
  const SensorModel kinect = DisparityRangeError::kinect();
  const auto s = sample_patch(reference_patch(), 50, 8, &kinect);
  std::vector<Vec3f> pf;
  for (const auto& p : s.points) pf.push_back(p.cast<float>());
  const auto a = fit_patch_ceres<double>(Span<const Vec3d>(s.points), kinect, FitOptions{});
  const auto b = fit_patch_ceres<float>(Span<const Vec3f>(pf), kinect, FitOptions{});
  FitWorkspace<double> ws;
  const auto fast = fit_patch<double, double>(Span<const Vec3d>(s.points), kinect, FitOptions{}, ws);
  ASSERT_TRUE(a.ok() && b.ok() && fast.ok()) << a.message << b.message;
  // Default tolerances (relative decrease 1e-6): both stop within ~1e-3 sigma
  // of the minimum, sigma_k ~ 3 1/m.
  EXPECT_NEAR(a.patch.surface().ky(), fast.patch.surface().ky(), 0.02);
  EXPECT_NEAR(a.patch.surface().kx(), fast.patch.surface().kx(), 0.02);
  // float coordinates carry ~6e-8 m of rounding at 1 m (see FitPatch.FloatAgreesWithDouble).
  EXPECT_NEAR(b.patch.surface().ky(), a.patch.surface().ky(), 0.05);
}

TEST(CeresPatchFitter, MaxIterationsIsReported) {
  const SensorModel kinect = DisparityRangeError::kinect();
  const auto s = sample_patch(reference_patch(), 50, 9, &kinect);
  FitOptions o;
  o.max_iterations = 1;
  o.function_tolerance = 0;
  o.parameter_tolerance = 0;
  CeresFitReport report;
  const auto r = fit_patch_ceres<double>(Span<const Vec3d>(s.points), Span<const Mat3d>(s.covariances), o,
                                         CeresFitOptions{}, &report);
  EXPECT_EQ(r.status, FitStatus::kMaxIterations) << report.solves.back().FullReport();
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.iterations, 1);
}

// ---- Bad input: the fast path's statuses and messages. -------------------

FitResult<double> fast_fit(const std::vector<Vec3d>& pts, const std::vector<Mat3d>& cov, const FitOptions& o) {
  FitWorkspace<double> ws;
  return fit_patch<double, double>(Span<const Vec3d>(pts), Span<const Mat3d>(cov), o, ws);
}

/// Runs the Ceres backend with stdout and stderr captured: nothing may be
/// printed, on any path.
FitResult<double> ceres_fit(const std::vector<Vec3d>& pts, const std::vector<Mat3d>& cov, const FitOptions& o,
                            const CeresFitOptions& c = {}) {
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  auto r = fit_patch_ceres<double>(Span<const Vec3d>(pts), Span<const Mat3d>(cov), o, c);
  const std::string out = ::testing::internal::GetCapturedStdout();
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(out, "");
  EXPECT_EQ(err, "");
  return r;
}

void expect_same_failure(const std::vector<Vec3d>& pts, const std::vector<Mat3d>& cov, const FitOptions& o,
                         FitStatus expected) {
  const auto fast = fast_fit(pts, cov, o);
  const auto slow = ceres_fit(pts, cov, o);
  EXPECT_EQ(fast.status, expected) << fast.message;
  EXPECT_EQ(slow.status, expected) << slow.message;
  EXPECT_EQ(slow.message, fast.message);
  EXPECT_EQ(slow.points_used, fast.points_used);
  EXPECT_EQ(slow.points_skipped, fast.points_skipped);
  EXPECT_FALSE(slow.ok());
}

TEST(CeresPatchFitterBadInput, SameStatusesAsTheFastPath) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expect_same_failure({}, {}, FitOptions{}, FitStatus::kTooFewPoints);
  expect_same_failure({Vec3d(0, 0, 1), Vec3d(0.01, 0, 1), Vec3d(0, 0.01, 1)}, {}, FitOptions{},
                      FitStatus::kTooFewPoints);
  std::vector<Vec3d> line;
  for (int i = 0; i < 30; ++i) line.emplace_back(0.001 * i, 0.002 * i, 1.0 + 0.0005 * i);
  expect_same_failure(line, {}, FitOptions{}, FitStatus::kDegenerate);
  expect_same_failure(std::vector<Vec3d>(40, Vec3d(0.1, 0.2, 1.3)), {}, FitOptions{}, FitStatus::kDegenerate);
  expect_same_failure(std::vector<Vec3d>(40, Vec3d(nan, 0, 1)), {}, FitOptions{}, FitStatus::kNonFiniteInput);
  // A covariance list of the wrong length.
  const auto s = sample_patch(reference_patch(), 30, 2);
  expect_same_failure(s.points, std::vector<Mat3d>(29, Mat3d::Identity()), FitOptions{}, FitStatus::kInvalidOptions);
  // A forced type the points do not fit.
  const Patchd saddle = posed(Surface<double>::hyperbolic_paraboloid(-10, 15), Bound<double>::ellipse(0.04, 0.04));
  FitOptions elliptic;
  elliptic.surface_type = SurfaceType::kEllipticParaboloid;
  expect_same_failure(testing::grid_samples(saddle, 6), {}, elliptic, FitStatus::kDegenerate);
}

TEST(CeresPatchFitterBadInput, NonFiniteAndBadCovariancesAreSkipped) {
  auto pts = testing::grid_samples(reference_patch(), 6);
  const std::size_t n = pts.size();
  pts.insert(pts.begin() + 3, Vec3d(std::numeric_limits<double>::quiet_NaN(), 0, 1));
  pts.push_back(Vec3d(0, std::numeric_limits<double>::infinity(), 1));
  std::vector<Mat3d> cov(pts.size(), Mat3d::Identity() * 1e-6);
  cov[0] = -Mat3d::Identity();
  const auto r = ceres_fit(pts, cov, FitOptions{});
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.points_used, static_cast<int>(n) - 1);
  EXPECT_EQ(r.points_skipped, 3);
}

TEST(CeresPatchFitterBadInput, InvalidOptionsNameTheField) {
  const auto pts = testing::grid_samples(reference_patch(), 5);
  struct Case {
    FitOptions fit;
    CeresFitOptions ceres;
    const char* field;
  };
  std::vector<Case> cases;
  auto add = [&](const char* field, auto apply_fit, auto apply_ceres) {
    Case c{FitOptions{}, CeresFitOptions{}, field};
    apply_fit(c.fit);
    apply_ceres(c.ceres);
    cases.push_back(c);
  };
  auto none_fit = [](FitOptions&) {};
  auto none_ceres = [](CeresFitOptions&) {};
  add("min_points", [](FitOptions& o) { o.min_points = 2; }, none_ceres);
  add("robust_scale", [](FitOptions& o) { o.robust_scale = -1; }, none_ceres);
  add("max_iterations", [](FitOptions& o) { o.max_iterations = 0; }, none_ceres);
  add("initial_lambda", [](FitOptions& o) { o.initial_lambda = 0; }, none_ceres);
  add("residual", [](FitOptions& o) { o.residual = ResidualKind::kGeometric; }, none_ceres);
  add("centre", [](FitOptions& o) { o.centre = CentreMode::kFree; }, none_ceres);
  add("linear_solver", none_fit, [](CeresFitOptions& c) { c.linear_solver = ceres::SPARSE_SCHUR; });
  add("gradient_tolerance", none_fit, [](CeresFitOptions& c) { c.gradient_tolerance = -1; });
  add("num_threads", none_fit, [](CeresFitOptions& c) { c.num_threads = 0; });
  for (const Case& c : cases) {
    const auto r = ceres_fit(pts, {}, c.fit, c.ceres);
    EXPECT_EQ(r.status, FitStatus::kInvalidOptions) << c.field;
    EXPECT_NE(r.message.find(c.field), std::string::npos) << r.message;
  }
  // The fast path's own option messages come through unchanged.
  FitOptions o;
  o.lambda_factor = 1;
  EXPECT_EQ(ceres_fit(pts, {}, o).message, fast_fit(pts, {}, o).message);
}

}  // namespace
}  // namespace cpatch
