// Properties of the patch fit that hold for any input, checked on many
// random patches (fixed seeds): invariance under rigid motions of the input
// and under permutations of the points, bit-identical results across runs,
// fresh and warm workspaces and thread counts, and float/double agreement.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "cpatch/fit/patch_fitter.hpp"
#include "cpatch/refine/batch_localization.hpp"
#include "support/synthetic_patch.hpp"
#include "support/test_helpers.hpp"

namespace cpatch {
namespace {

using testing::angle_between;

constexpr int kCases = 40;  // random patches per property

/// A random patch in front of the sensor: curvatures up to 25 1/m of either
/// sign, radius 3-5 cm, 0.6-2 m away, normal within 60 degrees of the view.
Patchd random_patch(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  const double kx = 25 * u(rng), ky = 25 * u(rng);
  const Surface<double> s = Surface<double>::paraboloid(std::min(kx, ky), std::max(kx, ky));
  const double r = 0.04 + 0.01 * u(rng);
  const Mat3d R = so3_exp(Vec3d(0.6 * u(rng), 0.6 * u(rng), kPi<double> * u(rng))) * Mat3d(Vec3d(-1, 1, -1).asDiagonal());
  return Patchd(s, Bound<double>::ellipse(r, r * (0.7 + 0.3 * std::abs(u(rng)))),
                RigidTransformd{R, Vec3d(0.3 * u(rng), 0.3 * u(rng), 1.3 + 0.7 * u(rng))});
}

/// Noisy samples (Kinect disparity noise), as the fit sees them in practice.
testing::PatchSamples noisy_samples(const Patchd& p, int n, std::uint64_t seed) {
  const SensorModel sensor = DisparityRangeError::kinect();
  return testing::sample_patch(p, n, seed, &sensor);
}

RigidTransformd random_motion(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  return RigidTransformd::from_rotation_vector(Vec3d(u(rng), u(rng), u(rng)) * 1.5, Vec3d(u(rng), u(rng), u(rng)) * 2.0);
}

/// Angle between two unit vectors [rad].
/// Two fits of the same points in different frames (or orders) describe the
/// same patch. Tolerances: the two solves see the same chi-square surface but
/// sum in a different order and stop at a relative cost decrease of 1e-6,
/// so the parameters agree far inside their standard deviations (a curvature
/// sigma is ~1 1/m for 100 noisy Kinect points at 1.5 m); we allow 1e-3
/// relative + 1e-3 1/m for curvatures, 1e-5 rad for the normal, 1e-6 m for
/// the apex, 1e-4 relative for the bound. The surface type must match
/// except when a curvature sits on the type threshold (then both are valid).
void expect_same_patch(const FitResult<double>& a, const FitResult<double>& b) {
  ASSERT_TRUE(a.ok()) << a.message;
  ASSERT_TRUE(b.ok()) << b.message;
  const Patchd& p = a.patch;
  const Patchd& q = b.patch;
  EXPECT_EQ(p.surface().type(), q.surface().type());
  if (p.surface().type() != q.surface().type()) return;
  EXPECT_NEAR(p.surface().kx(), q.surface().kx(), 1e-3 + 1e-3 * std::abs(p.surface().kx()));
  EXPECT_NEAR(p.surface().ky(), q.surface().ky(), 1e-3 + 1e-3 * std::abs(p.surface().ky()));
  EXPECT_LT(angle_between(p.normal(), q.normal()), 1e-5);
  EXPECT_LT((p.center() - q.center()).norm(), 1e-6);
  EXPECT_NEAR(p.bound().params()[0], q.bound().params()[0], 1e-4 * p.bound().params()[0]);
  EXPECT_NEAR(p.bound().params()[1], q.bound().params()[1], 1e-4 * std::abs(p.bound().params()[1]) + 1e-12);
  EXPECT_EQ(a.points_used, b.points_used);
}

FitResult<double> fit(const std::vector<Vec3d>& pts, const FitOptions& o) {
  FitWorkspace<double> ws;
  return fit_patch<double, double>(pts, Span<const Mat3d>{}, o, ws);
}

class FitProperty : public ::testing::TestWithParam<CentreMode> {};

TEST_P(FitProperty, InvariantUnderRigidMotions) {
  std::mt19937_64 rng(11);
  FitOptions o;
  o.centre = GetParam();
  o.function_tolerance = 1e-12;  // converge fully: both fits then sit at the same minimum
  int undetermined = 0;
  for (int c = 0; c < kCases; ++c) {
    SCOPED_TRACE("case " + std::to_string(c));
    const Patchd patch = random_patch(rng);
    // Unit weights (empty covariances): the cost is then itself invariant.
    // A sensor model is not (its noise depends on the position).
    const std::vector<Vec3d> pts = noisy_samples(patch, 120, 1000 + c).points;
    const RigidTransformd T = random_motion(rng);
    std::vector<Vec3d> moved(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) moved[i] = T * pts[i];
    FitOptions om = o;
    om.viewpoint = T * o.viewpoint;  // the viewpoint moves with the points
    const FitResult<double> a = fit(pts, o);
    const FitResult<double> b = fit(moved, om);
    // Kinect noise at up to 2 m is a quarter of a 3 cm patch's radius: with
    // unit weights some of these patches are not determined (the cost falls
    // toward infinite curvature; 7 of 40 on the normal line, 16 of 40 with
    // the free centre's two more degrees of freedom). Both frames must
    // then say so.
    if (!a.ok()) {
      EXPECT_EQ(a.status, FitStatus::kDegenerate) << a.message;
      EXPECT_EQ(b.status, a.status) << b.message;
      ++undetermined;
      continue;
    }
    ASSERT_TRUE(b.ok()) << b.message;
    FitResult<double> a_moved = a;
    a_moved.patch = a.patch.transformed(T);
    expect_same_patch(a_moved, b);
  }
  EXPECT_LE(undetermined, kCases / 2);  // most cases are compared
}

TEST_P(FitProperty, InvariantUnderPermutations) {
  std::mt19937_64 rng(12);
  FitOptions o;
  o.centre = GetParam();
  o.function_tolerance = 1e-12;
  int undetermined = 0;
  for (int c = 0; c < kCases; ++c) {
    SCOPED_TRACE("case " + std::to_string(c));
    // At most max_points points: more are subsampled with a fixed stride,
    // which by design picks different points from a different order.
    const std::vector<Vec3d> pts = noisy_samples(random_patch(rng), o.max_points, 2000 + c).points;
    std::vector<Vec3d> shuffled = pts;
    std::shuffle(shuffled.begin(), shuffled.end(), rng);
    const FitResult<double> a = fit(pts, o);
    const FitResult<double> b = fit(shuffled, o);
    if (!a.ok()) {  // not determined (see above): in every order
      EXPECT_EQ(a.status, FitStatus::kDegenerate) << a.message;
      EXPECT_EQ(b.status, a.status) << b.message;
      ++undetermined;
      continue;
    }
    expect_same_patch(a, b);
  }
  EXPECT_LE(undetermined, kCases / 2);
}

INSTANTIATE_TEST_SUITE_P(CentreModes, FitProperty, ::testing::Values(CentreMode::kOnNormalLine, CentreMode::kFree),
                         [](const auto& info) { return info.param == CentreMode::kFree ? "Free" : "OnNormalLine"; });

bool same_bits(const FitResult<double>& a, const FitResult<double>& b) {
  auto eq = [](const auto& x, const auto& y) { return std::memcmp(&x, &y, sizeof x) == 0; };
  return a.status == b.status && a.iterations == b.iterations && a.points_used == b.points_used &&
         eq(a.final_cost, b.final_cost) && a.patch.surface() == b.patch.surface() && a.patch.bound() == b.patch.bound() &&
         std::memcmp(a.patch.pose().rotation.data(), b.patch.pose().rotation.data(), 9 * sizeof(double)) == 0 &&
         std::memcmp(a.patch.center().data(), b.patch.center().data(), 3 * sizeof(double)) == 0 &&
         std::memcmp(a.covariance.data(), b.covariance.data(), 64 * sizeof(double)) == 0;
}

TEST(FitDeterminism, BitIdenticalAcrossRunsAndWorkspaces) {
  std::mt19937_64 rng(13);
  FitWorkspace<double> warm;
  const SensorModel sensor = DisparityRangeError::kinect();
  for (int c = 0; c < kCases; ++c) {
    SCOPED_TRACE("case " + std::to_string(c));
    // Sizes that cross the SIMD block boundary and the subsampling limit.
    const int n = 7 + (c * 37) % 400;
    const std::vector<Vec3d> pts = noisy_samples(random_patch(rng), n, 3000 + c).points;
    FitWorkspace<double> fresh;
    const FitResult<double> a = fit_patch<double, double>(pts, sensor, FitOptions{}, fresh);
    const FitResult<double> b = fit_patch<double, double>(pts, sensor, FitOptions{}, warm);
    const FitResult<double> c2 = fit_patch<double, double>(pts, sensor, FitOptions{}, warm);
    EXPECT_TRUE(same_bits(a, b));
    EXPECT_TRUE(same_bits(a, c2));
  }
}

TEST(FitDeterminism, BatchResultsIndependentOfTheThreadCount) {
  // Many neighbourhoods of different sizes (so threads finish out of order).
  std::mt19937_64 rng(14);
  std::vector<Vec3f> points;
  NeighbourhoodList list;
  for (int k = 0; k < 97; ++k) {
    const int n = 20 + (k * 53) % 300;
    const auto s = noisy_samples(random_patch(rng), n, 4000 + k);
    std::vector<std::uint32_t> idx;
    for (const Vec3d& p : s.points) {
      idx.push_back(static_cast<std::uint32_t>(points.size()));
      points.push_back(p.cast<float>());
    }
    std::reverse(idx.begin(), idx.end());
    list.add(idx);
  }
  const SensorModel sensor = DisparityRangeError::kinect();
  BatchLocalizationOptions o;
  std::vector<BatchLocalizationResult<double>> runs;
  for (int threads : {1, 2, 3, 8, 0, 1}) {
    o.threads = threads;
    BatchLocalizer<double, float> localizer;
    runs.emplace_back();
    localizer.localize(points, sensor, list, o, &runs.back());
    ASSERT_TRUE(runs.back().ok()) << runs.back().message;
  }
  for (std::size_t r = 1; r < runs.size(); ++r) {
    ASSERT_EQ(runs[r].patches.size(), runs[0].patches.size());
    EXPECT_EQ(runs[r].fitted, runs[0].fitted);
    EXPECT_EQ(runs[r].accepted, runs[0].accepted);
    for (std::size_t k = 0; k < runs[0].patches.size(); ++k) {
      SCOPED_TRACE("run " + std::to_string(r) + ", neighbourhood " + std::to_string(k));
      EXPECT_TRUE(same_bits(runs[r].patches[k].fit, runs[0].patches[k].fit));
      EXPECT_EQ(runs[r].patches[k].validation.verdict, runs[0].patches[k].validation.verdict);
    }
  }
}

TEST(FitPrecision, FloatAndDoubleAgree) {
  // The same float points fitted in float and in double. Float carries 7
  // digits; the LM normal equations lose about 3-4 of them to conditioning
  // for 100 points (design.md), so we allow 2% + 0.2 1/m on curvatures,
  // 2 mrad on the normal and 0.1 mm on the apex: far inside the noise-driven
  // uncertainty (~1 1/m, ~10 mrad) of these fits.
  std::mt19937_64 rng(15);
  const SensorModel sensor = DisparityRangeError::kinect();
  int compared = 0;
  for (int c = 0; c < kCases; ++c) {
    SCOPED_TRACE("case " + std::to_string(c));
    const auto s = noisy_samples(random_patch(rng), 150, 5000 + c);
    std::vector<Vec3f> pts(s.points.size());
    for (std::size_t i = 0; i < pts.size(); ++i) pts[i] = s.points[i].cast<float>();
    FitWorkspace<double> wd;
    FitWorkspace<float> wf;
    const FitResult<double> d = fit_patch<double, float>(pts, sensor, FitOptions{}, wd);
    const FitResult<float> f = fit_patch<float, float>(pts, sensor, FitOptions{}, wf);
    ASSERT_TRUE(d.ok() && f.ok()) << d.message << " / " << f.message;
    const Patchd pf = f.patch.cast<double>();
    if (pf.surface().type() != d.patch.surface().type()) continue;  // on a type threshold: both valid
    ++compared;
    EXPECT_NEAR(pf.surface().kx(), d.patch.surface().kx(), 0.2 + 0.02 * std::abs(d.patch.surface().kx()));
    EXPECT_NEAR(pf.surface().ky(), d.patch.surface().ky(), 0.2 + 0.02 * std::abs(d.patch.surface().ky()));
    EXPECT_LT(angle_between(pf.normal(), d.patch.normal()), 2e-3);
    EXPECT_LT((pf.center() - d.patch.center()).norm(), 1e-4);
  }
  EXPECT_GE(compared, kCases * 9 / 10);
}

}  // namespace
}  // namespace cpatch
