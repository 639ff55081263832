// Recovery of every surface and bound type from samples with Kinect noise.
//
// Tolerances come from the fit itself: with the sensor covariances as
// weights, the fit's parameter covariance is the Cramer-Rao bound (checked
// against the scatter in fit_accuracy_test.cpp), so each error divided by
// its reported standard deviation is close to a unit Gaussian. Over 100
// trials we require the median |z| below 1.0 (0.67 for a unit Gaussian; the
// median's own sampling deviation is ~0.08) and the mean z, the bias, within
// +-0.45 (its sampling deviation is 0.1). A fit that ignored the weights, was
// biased, or reported a covariance too small by 1.5x would fail.
#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include <gtest/gtest.h>

#include "cpatch/fit/patch_fitter.hpp"
#include "support/synthetic_patch.hpp"
#include "support/test_helpers.hpp"

namespace cpatch {
namespace {

using testing::median;
using testing::angle_between;

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / v.size();
}
struct NoisyCase {
  const char* name;
  Surface<double> surface;
  Bound<double> bound;
};

void PrintTo(const NoisyCase& c, std::ostream* os) { *os << c.name; }

// The bound follows the notes' rule: radii are moments scaled to contain 95 %
// of a Gaussian (1.96 sigma per axis; the chi-square(2) quantile 2.45 sigma
// for planes). For points uniform over the true bound, sigma is a/2 for an
// ellipse or circle and w/sqrt(3) for a rectangle, so the fitted size is the
// true one times this factor.
double expected_size_factor(SurfaceType s, BoundType b) {
  const double per_axis = 1.959964, chi2 = std::sqrt(-2.0 * std::log(0.05));
  const double lambda = s == SurfaceType::kPlane && b != BoundType::kRectangle ? chi2 : per_axis;
  return lambda * (b == BoundType::kRectangle ? 1.0 / std::sqrt(3.0) : 0.5);
}

class NoisyRecovery : public ::testing::TestWithParam<NoisyCase> {};

// About 1.1 m in front of the sensor, tilted 25 degrees away from it.
Patchd posed(const NoisyCase& c) {
  const Mat3d R = so3_exp(Vec3d(0.3, -0.25, 0.5)) * Mat3d(Vec3d(-1, 1, -1).asDiagonal());
  return Patchd(c.surface, c.bound, RigidTransformd{R, Vec3d(0.08, -0.05, 1.1)});
}

TEST_P(NoisyRecovery, ErrorsMatchTheReportedCovariance) {
  const NoisyCase c = GetParam();
  const Patchd truth = posed(c);
  const SensorModel kinect = DisparityRangeError::kinect();
  FitOptions o;
  o.surface_type = c.surface.type();
  o.bound_type = c.bound.type();
  FitWorkspace<double> ws;
  const bool has_kx = c.surface.type() == SurfaceType::kEllipticParaboloid ||
                      c.surface.type() == SurfaceType::kHyperbolicParaboloid;
  const bool has_ky = c.surface.type() != SurfaceType::kPlane;
  std::vector<double> zkx, zky, zn, size_err;
  int failures = 0;
  for (int t = 0; t < 100; ++t) {
    const auto s = testing::sample_patch(truth, 150, 900 + 31 * t, &kinect);
    const auto r = fit_patch<double, double>(Span<const Vec3d>(s.points), Span<const Mat3d>(s.covariances), o, ws);
    if (!r.ok()) {
      ++failures;
      continue;
    }
    const Patchd& p = r.patch;
    ASSERT_EQ(p.surface().type(), c.surface.type());
    ASSERT_EQ(p.bound().type(), c.bound.type());
    if (has_kx) zkx.push_back((p.surface().kx() - c.surface.kx()) / std::sqrt(r.covariance(kCovKx, kCovKx)));
    if (has_ky) zky.push_back((p.surface().ky() - c.surface.ky()) / std::sqrt(r.covariance(kCovKy, kCovKy)));
    // The normal against the true surface's normal where the fitted apex
    // meets it, in units of the reported tilt deviation.
    const Vec3d a = truth.to_local(p.center());
    const double tilt_var = 0.5 * (r.covariance(kCovRotX, kCovRotX) + r.covariance(kCovRotY, kCovRotY));
    zn.push_back(angle_between(p.normal(), truth.normal_at(a.x(), a.y())) / std::sqrt(tilt_var));
    const double factor = expected_size_factor(c.surface.type(), c.bound.type());
    size_err.push_back(std::abs(p.bound().equivalent_radius() / (factor * c.bound.equivalent_radius()) - 1));
  }
  EXPECT_LE(failures, 1);
  for (const auto* z : {&zkx, &zky}) {
    if (z->empty()) continue;
    std::vector<double> az;
    for (double v : *z) az.push_back(std::abs(v));
    EXPECT_LT(median(az), 1.0) << c.name;
    EXPECT_LT(std::abs(mean(*z)), 0.45) << c.name;
  }
  // The tilt error is the norm of two such Gaussians (Rayleigh: median 1.18).
  EXPECT_LT(median(zn), 1.6) << c.name;
  // The bound's equivalent radius against the rule's expectation: within 6 %
  // in median (150 samples estimate a second moment to ~8 %, its root to ~4 %).
  EXPECT_LT(median(size_err), 0.06) << c.name;
}

INSTANTIATE_TEST_SUITE_P(
    EveryType, NoisyRecovery,
    ::testing::Values(
        NoisyCase{"elliptic_ellipse", Surface<double>::elliptic_paraboloid(8, 20), Bound<double>::ellipse(0.05, 0.04)},
        NoisyCase{"hyperbolic_ellipse", Surface<double>::hyperbolic_paraboloid(-9, 15), Bound<double>::ellipse(0.05, 0.045)},
        NoisyCase{"cylindric_rectangle", Surface<double>::cylindric_paraboloid(12), Bound<double>::rectangle(0.05, 0.035)},
        NoisyCase{"circular_circle", Surface<double>::circular_paraboloid(-14), Bound<double>::circle(0.045)},
        NoisyCase{"plane_ellipse", Surface<double>::plane(), Bound<double>::ellipse(0.05, 0.03)},
        NoisyCase{"plane_rectangle", Surface<double>::plane(), Bound<double>::rectangle(0.05, 0.04)},
        NoisyCase{"sphere_circle", Surface<double>::sphere(10), Bound<double>::circle(0.045)},
        NoisyCase{"cylinder_rectangle", Surface<double>::circular_cylinder(-15), Bound<double>::rectangle(0.05, 0.035)}),
    [](const ::testing::TestParamInfo<NoisyCase>& info) { return std::string(info.param.name); });

// Automatic type choice on noisy data: a flat patch is a plane (its
// curvatures are only noise), a strongly curved one keeps both curvatures.
TEST(NoisyRecovery, AutomaticTypeSeesThroughTheNoise) {
  const SensorModel kinect = DisparityRangeError::kinect();
  FitWorkspace<double> ws;
  int planes = 0, elliptic = 0;
  const Patchd flat = posed({"", Surface<double>::plane(), Bound<double>::ellipse(0.04, 0.04)});
  const Patchd curved = posed({"", Surface<double>::elliptic_paraboloid(15, 25), Bound<double>::ellipse(0.04, 0.04)});
  for (int t = 0; t < 100; ++t) {
    const auto a = testing::sample_patch(flat, 80, 100 + t, &kinect);
    const auto b = testing::sample_patch(curved, 80, 500 + t, &kinect);
    const auto ra = fit_patch<double, double>(Span<const Vec3d>(a.points), Span<const Mat3d>(a.covariances), FitOptions{}, ws);
    const auto rb = fit_patch<double, double>(Span<const Vec3d>(b.points), Span<const Mat3d>(b.covariances), FitOptions{}, ws);
    ASSERT_TRUE(ra.ok() && rb.ok()) << ra.message << rb.message;
    planes += ra.patch.surface().type() == SurfaceType::kPlane;
    elliptic += rb.patch.surface().type() == SurfaceType::kEllipticParaboloid;
  }
  // At significance 2 a flat patch passes as a plane unless a curvature
  // deviates by > 2 sigma: ~91 % of trials for two independent Gaussians.
  EXPECT_GE(planes, 80);
  EXPECT_GE(elliptic, 95);
}

}  // namespace
}  // namespace cpatch
