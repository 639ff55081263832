// Batch localization (Stage III): one fit and validation per neighbourhood,
// the same results for any thread count, and a status for every bad input.

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cpatch/refine/batch_localization.hpp"
#include "support/synthetic_patch.hpp"

namespace cpatch {
namespace {

/// Points of several known patches in one array, and neighbourhoods that
/// pick each patch's points (every other index of the patch, in reverse, so
/// the lists do not follow storage order), plus some NaN points mixed in.
struct Scene {
  std::vector<Vec3f> points;
  std::vector<Mat3d> covariances;
  NeighbourhoodList neighbourhoods;
};

Scene synthetic_scene(int patches, bool noisy = true, int points_per_patch = 120) {
  Scene s;
  const SensorModel sensor = DisparityRangeError::kinect();
  for (int k = 0; k < patches; ++k) {
    const Patchd base = testing::reference_patch();
    const Vec3d offset(0.15 * (k % 5) - 0.3, 0.12 * (k / 5) - 0.2, 0.1 * (k % 3));
    const Patchd patch(Surface<double>::elliptic_paraboloid(5.0 + k, 12.0 + 2 * k), base.bound(),
                       {base.pose().rotation, base.center() + offset});
    const testing::PatchSamples samples = testing::sample_patch(patch, points_per_patch, 100 + k, noisy ? &sensor : nullptr);
    const std::uint32_t first = static_cast<std::uint32_t>(s.points.size());
    for (std::size_t i = 0; i < samples.points.size(); ++i) {
      s.points.push_back(samples.points[i].cast<float>());
      s.covariances.push_back(covariance<double>(sensor, Vec3d(samples.points[i].cast<float>().cast<double>())));
    }
    s.points.push_back(Vec3f::Constant(std::numeric_limits<float>::quiet_NaN()));
    s.covariances.push_back(Mat3d::Identity());
    std::vector<std::uint32_t> nb;
    for (int i = points_per_patch; i >= 0; i -= 2) nb.push_back(first + static_cast<std::uint32_t>(i));
    s.neighbourhoods.add(nb);
  }
  return s;
}

bool same_bits(const void* a, const void* b, std::size_t n) { return std::memcmp(a, b, n) == 0; }

/// Bit-identical fits and validations.
void expect_identical(const LocalizedPatch<double>& a, const LocalizedPatch<double>& b) {
  EXPECT_EQ(a.fit.status, b.fit.status);
  EXPECT_EQ(a.fit.iterations, b.fit.iterations);
  EXPECT_EQ(a.fit.points_used, b.fit.points_used);
  EXPECT_TRUE(same_bits(&a.fit.final_cost, &b.fit.final_cost, sizeof(double)));
  EXPECT_TRUE(same_bits(a.fit.covariance.data(), b.fit.covariance.data(), sizeof(double) * 64));
  EXPECT_EQ(a.fit.patch.surface(), b.fit.patch.surface());
  EXPECT_EQ(a.fit.patch.bound(), b.fit.patch.bound());
  EXPECT_TRUE(same_bits(a.fit.patch.pose().rotation.data(), b.fit.patch.pose().rotation.data(), sizeof(double) * 9));
  EXPECT_TRUE(same_bits(a.fit.patch.center().data(), b.fit.patch.center().data(), sizeof(double) * 3));
  EXPECT_EQ(a.validation.verdict, b.validation.verdict);
  EXPECT_TRUE(same_bits(&a.validation.residual, &b.validation.residual, sizeof(double)));
  EXPECT_TRUE(same_bits(&a.validation.coverage, &b.validation.coverage, sizeof(double)));
  EXPECT_EQ(a.neighbourhood_size, b.neighbourhood_size);
}

TEST(BatchLocalization, EachResultIsTheFitOfItsOwnNeighbourhood) {
  const Scene s = synthetic_scene(6, /*noisy=*/false);
  BatchLocalizationOptions o;
  const BatchLocalizationResult<double> r =
      localize_patches<double, float>(s.points, DisparityRangeError::kinect(), s.neighbourhoods, o);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.patches.size(), 6u);
  EXPECT_EQ(r.fitted, 6);
  for (int k = 0; k < 6; ++k) {
    std::vector<Vec3f> gathered;
    for (const std::uint32_t i : s.neighbourhoods[k]) gathered.push_back(s.points[i]);
    LocalizedPatch<double> direct;
    FitWorkspace<double> ws;
    direct.fit = fit_patch<double, float>(gathered, DisparityRangeError::kinect(), o.fit, ws);
    direct.validation = validate_patch<double, float>(direct.fit.patch, gathered, o.validation);
    direct.neighbourhood_size = static_cast<int>(gathered.size());
    SCOPED_TRACE("neighbourhood " + std::to_string(k));
    expect_identical(r.patches[k], direct);
    EXPECT_EQ(r.patches[k].fit.points_skipped, 1);  // the NaN point
    // Exact points: the fit finds the generating patch, up to the bias of the
    // normal-line apex on a random (not centred) sample, a few per cent
    // (fit/ measures the accuracy; this checks the right points were used).
    ASSERT_TRUE(r.patches[k].fit.ok());
    EXPECT_NEAR(r.patches[k].fit.patch.surface().kx(), 5.0 + k, 0.05 * (5.0 + k));
    EXPECT_NEAR(r.patches[k].fit.patch.surface().ky(), 12.0 + 2 * k, 0.05 * (12.0 + 2 * k));
  }
}

TEST(BatchLocalization, BitIdenticalForAnyThreadCount) {
  const Scene s = synthetic_scene(23);
  BatchLocalizer<double, float> localizer;
  BatchLocalizationOptions o;
  BatchLocalizationResult<double> one, two, four;
  o.threads = 1;
  localizer.localize(s.points, DisparityRangeError::kinect(), s.neighbourhoods, o, &one);
  o.threads = 2;
  localizer.localize(s.points, DisparityRangeError::kinect(), s.neighbourhoods, o, &two);
  o.threads = 4;
  BatchLocalizer<double, float> fresh;
  fresh.localize(s.points, DisparityRangeError::kinect(), s.neighbourhoods, o, &four);
  ASSERT_TRUE(one.ok() && two.ok() && four.ok());
  EXPECT_EQ(one.threads_used, 1);
  EXPECT_EQ(two.threads_used, 2);
  EXPECT_EQ(four.threads_used, 4);
  for (std::size_t k = 0; k < one.patches.size(); ++k) {
    SCOPED_TRACE("neighbourhood " + std::to_string(k));
    expect_identical(one.patches[k], two.patches[k]);
    expect_identical(one.patches[k], four.patches[k]);
  }
  // Reusing a result (and a warm localizer) gives the same again.
  o.threads = 2;
  localizer.localize(s.points, DisparityRangeError::kinect(), s.neighbourhoods, o, &four);
  for (std::size_t k = 0; k < one.patches.size(); ++k) expect_identical(one.patches[k], four.patches[k]);
}

TEST(BatchLocalization, GivenCovariancesMatchTheSensorModel) {
  // The same covariances, given per point through the index lists, or
  // computed by the fit from the model: the same numbers in the same order.
  const Scene s = synthetic_scene(4);
  BatchLocalizationOptions o;
  o.threads = 2;
  const auto a = localize_patches<double, float>(s.points, DisparityRangeError::kinect(), s.neighbourhoods, o);
  const auto b = localize_patches<double, float>(s.points, Span<const Mat3d>(s.covariances), s.neighbourhoods, o);
  ASSERT_TRUE(a.ok() && b.ok());
  for (std::size_t k = 0; k < a.patches.size(); ++k) expect_identical(a.patches[k], b.patches[k]);
}

TEST(BatchLocalization, FloatFits) {
  const Scene s = synthetic_scene(3);
  BatchLocalizer<float, float> localizer;
  BatchLocalizationResult<float> r;
  localizer.localize(s.points, DisparityRangeError::kinect(), s.neighbourhoods, {}, &r);
  ASSERT_TRUE(r.ok());
  const auto d = localize_patches<double, float>(s.points, DisparityRangeError::kinect(), s.neighbourhoods);
  for (std::size_t k = 0; k < r.patches.size(); ++k) {
    ASSERT_TRUE(r.patches[k].fit.ok());
    // Float and double fits of the same points: within 1 % of the curvature.
    const double ky = d.patches[k].fit.patch.surface().ky();
    EXPECT_NEAR(r.patches[k].fit.patch.surface().ky(), ky, 0.01 * std::abs(ky));
  }
}

TEST(BatchLocalization, BadNeighbourhoodsGetAStatusEach) {
  Scene s = synthetic_scene(1);
  const std::uint32_t nan_index = static_cast<std::uint32_t>(s.points.size() - 1);
  s.neighbourhoods.add(std::vector<std::uint32_t>{});                                  // empty
  s.neighbourhoods.add(std::vector<std::uint32_t>(20, nan_index));                     // all NaN
  s.neighbourhoods.add(std::vector<std::uint32_t>(20, 3));                             // one point, repeated
  s.neighbourhoods.add(std::vector<std::uint32_t>{0, 1, 2, 3, 4});                     // too few
  const auto r = localize_patches<double, float>(s.points, DisparityRangeError::kinect(), s.neighbourhoods);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.patches.size(), 5u);
  EXPECT_TRUE(r.patches[0].accepted());
  EXPECT_EQ(r.patches[1].fit.status, FitStatus::kTooFewPoints);
  EXPECT_EQ(r.patches[2].fit.status, FitStatus::kNonFiniteInput);
  EXPECT_EQ(r.patches[3].fit.status, FitStatus::kDegenerate);
  EXPECT_EQ(r.patches[4].fit.status, FitStatus::kTooFewPoints);
  for (int k = 1; k < 5; ++k) {
    EXPECT_EQ(r.patches[k].validation.verdict, PatchVerdict::kNoPoints) << k;
    EXPECT_FALSE(r.patches[k].accepted());
  }
  EXPECT_EQ(r.patches[1].neighbourhood_size, 0);
  EXPECT_EQ(r.patches[2].neighbourhood_size, 20);
  EXPECT_EQ(r.fitted, 1);
  EXPECT_EQ(r.accepted, 1);

  // Candidates: failed fits are dropped before any stage.
  const CandidateSet<double> set = make_candidates(r);
  ASSERT_EQ(set.candidates.size(), 5u);
  EXPECT_TRUE(set.candidates[0].kept());
  EXPECT_EQ(set.candidates[0].seed, 0);
  EXPECT_EQ(set.candidates[0].patch.center(), r.patches[0].fit.patch.center());
  EXPECT_EQ(set.candidates[0].T_sensor_hand.translation, r.patches[0].fit.patch.center());
  for (int k = 1; k < 5; ++k) {
    EXPECT_EQ(set.candidates[k].reason, DropReason::kFitFailed);
    EXPECT_EQ(set.candidates[k].dropped_by, kDroppedBeforePipeline);
    EXPECT_EQ(set.candidates[k].seed, k);
  }
}

TEST(BatchLocalization, NoNeighbourhoods) {
  const Scene s = synthetic_scene(1);
  BatchLocalizationOptions o;
  o.threads = 4;
  const auto r = localize_patches<double, float>(s.points, DisparityRangeError::kinect(), NeighbourhoodList(), o);
  EXPECT_TRUE(r.ok());
  EXPECT_TRUE(r.patches.empty());
  EXPECT_EQ(r.threads_used, 1);
}

TEST(BatchLocalization, InvalidInputAndOptions) {
  Scene s = synthetic_scene(2);
  BatchLocalizer<double, float> localizer;
  BatchLocalizationResult<double> r;
  BatchLocalizationOptions o;

  NeighbourhoodList bad = s.neighbourhoods;
  bad.add(std::vector<std::uint32_t>{1, 2, static_cast<std::uint32_t>(s.points.size())});
  localizer.localize(s.points, DisparityRangeError::kinect(), bad, o, &r);
  EXPECT_EQ(r.status, LocalizationStatus::kInvalidInput);
  EXPECT_NE(r.message.find("neighbourhood 2 has index " + std::to_string(s.points.size())), std::string::npos)
      << r.message;
  EXPECT_TRUE(r.patches.empty());

  const std::vector<Mat3d> short_covariances(3, Mat3d::Identity());
  localizer.localize(s.points, Span<const Mat3d>(short_covariances), s.neighbourhoods, o, &r);
  EXPECT_EQ(r.status, LocalizationStatus::kInvalidInput);
  EXPECT_NE(r.message.find("covariances has 3 entries"), std::string::npos);

  o.threads = -1;
  localizer.localize(s.points, DisparityRangeError::kinect(), s.neighbourhoods, o, &r);
  EXPECT_EQ(r.status, LocalizationStatus::kInvalidOptions);
  EXPECT_NE(r.message.find("BatchLocalizationOptions.threads = -1"), std::string::npos);
  o = {};
  o.fit.min_points = 2;
  localizer.localize(s.points, DisparityRangeError::kinect(), s.neighbourhoods, o, &r);
  EXPECT_EQ(r.status, LocalizationStatus::kInvalidOptions);
  EXPECT_NE(r.message.find("FitOptions.min_points"), std::string::npos);
  o = {};
  o.validation.min_coverage = 2.0;
  localizer.localize(s.points, DisparityRangeError::kinect(), s.neighbourhoods, o, &r);
  EXPECT_NE(r.message.find("ValidationOptions.min_coverage"), std::string::npos);
  o = {};
  DisparityRangeError broken;
  broken.baseline_m = 0.0;
  localizer.localize(s.points, broken, s.neighbourhoods, o, &r);
  EXPECT_EQ(r.status, LocalizationStatus::kInvalidOptions);
  EXPECT_NE(r.message.find("DisparityRangeError.baseline_m"), std::string::npos);

  // The localizer still works after failures.
  localizer.localize(s.points, DisparityRangeError::kinect(), s.neighbourhoods, o, &r);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.fitted, 2);
}

TEST(NeighbourhoodList, StoresListsFlat) {
  NeighbourhoodList list;
  EXPECT_TRUE(list.empty());
  EXPECT_EQ(list.largest(), 0u);
  list.add(std::vector<std::uint32_t>{4, 5, 6});
  list.add(std::vector<std::uint32_t>{});
  list.add(std::vector<std::uint32_t>{9});
  ASSERT_EQ(list.size(), 3);
  EXPECT_EQ(list.largest(), 3u);
  EXPECT_EQ(list.total_indices(), 4u);
  EXPECT_EQ(list[0].size(), 3u);
  EXPECT_EQ(list[0][2], 6u);
  EXPECT_TRUE(list[1].empty());
  EXPECT_EQ(list[2][0], 9u);
  list.clear();
  EXPECT_EQ(list.size(), 0);
  EXPECT_EQ(list.total_indices(), 0u);
  EXPECT_EQ(list.largest(), 0u);
  list.add(std::vector<std::uint32_t>{1, 2});
  EXPECT_EQ(list.largest(), 2u);
}

}  // namespace
}  // namespace cpatch
