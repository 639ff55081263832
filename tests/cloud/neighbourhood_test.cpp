#include "cpatch/cloud/neighbourhood.hpp"

#include <algorithm>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "cloud/synthetic_scene.hpp"
#include "cpatch/cloud/intrinsics_estimation.hpp"

namespace cpatch {
namespace {

using testing::NoiseModel;
using testing::Scene;

OrganizedCloud test_scene(double noise = 0.002) {
  Scene scene;
  scene.plane({0, 0, 2.5}, {0.1, -0.4, -1}, 1)
      .sphere({-0.2, 0.05, 1.0}, 0.12, 2)
      .box({0.3, 0.1, 1.4}, testing::frame_with_z({0.3, 0.2, -1}), {0.1, 0.08, 0.06}, 3)
      .sphere({0.0, -0.1, 0.35}, 0.05, 4);  // close to the camera: large windows
  return scene.render(NoiseModel{noise, 0.05, 0.01, 6.0, 3});
}

std::vector<std::uint32_t> brute_force(const OrganizedView& view, const Vec3f& c, float r) {
  std::vector<std::uint32_t> out;
  for (std::size_t i = 0; i < view.size(); ++i) {
    if (view.is_valid(i) && (Vec3f(view.point(i)) - c).squaredNorm() <= r * r) out.push_back(std::uint32_t(i));
  }
  return out;
}

std::vector<std::uint32_t> sorted(Span<const std::uint32_t> s) {
  std::vector<std::uint32_t> v(s.begin(), s.end());
  std::sort(v.begin(), v.end());
  return v;
}

TEST(RadiusNeighbourhood, MatchesBruteForceOnEverySeed) {
  const OrganizedCloud cloud = test_scene();
  const OrganizedView view = OrganizedView::of(cloud);
  std::mt19937 rng(11);
  std::vector<std::size_t> valid;
  for (std::size_t i = 0; i < view.size(); ++i) {
    if (view.is_valid(i)) valid.push_back(i);
  }
  Neighbourhood nb;
  for (int trial = 0; trial < 60; ++trial) {
    const std::size_t seed = valid[rng() % valid.size()];
    const float r = std::vector<float>{0.005f, 0.02f, 0.05f, 0.2f}[trial % 4];
    ASSERT_EQ(radius_neighbourhood(view, seed, r, &nb), NeighbourhoodStatus::kOk);
    const auto expected = brute_force(view, Vec3f(view.point(seed)), r);
    ASSERT_EQ(sorted(nb.indices()), expected) << "seed " << seed << " r " << r;
    ASSERT_FALSE(nb.empty());  // the seed itself
    for (std::size_t k = 0; k < nb.size(); ++k) {
      EXPECT_EQ(nb.point(k), Vec3f(view.point(nb.index(k))));
      EXPECT_EQ(view.index(nb.pixel(k)), nb.index(k));
    }
    EXPECT_LE(nb.size(), nb.pixels_scanned());
  }
}

TEST(RadiusNeighbourhood, WindowIsTightForAFrontoParallelPlane) {
  Scene scene;
  scene.plane({0, 0, 1.0}, {0, 0, -1}, 1);
  const OrganizedCloud cloud = scene.render();
  const OrganizedView view = OrganizedView::of(cloud);
  Neighbourhood nb;
  ASSERT_EQ(radius_neighbourhood(view, view.index(320, 240), 0.01f, &nb), NeighbourhoodStatus::kOk);
  // r = 1 cm at 1 m is 5.25 px: a disc of ~87 pixels in a window of at most
  // (2*5.3 + 1 + 2 slack + 1)^2 = 15^2 pixels.
  EXPECT_NEAR(double(nb.size()), kPi<double> * 5.25 * 5.25, 8.0);
  EXPECT_LE(nb.pixels_scanned(), 15u * 15u);
}

TEST(RadiusNeighbourhood, QueryAtAnyPointAndAtTheImageBorder) {
  const OrganizedCloud cloud = test_scene(0.0);
  const OrganizedView view = OrganizedView::of(cloud);
  Neighbourhood nb;
  for (const Vec3f& c : {Vec3f(0.f, 0.f, 1.0f), Vec3f(-1.2f, -0.9f, 2.4f), Vec3f(0.f, 0.f, 0.05f), Vec3f(3.f, 0.f, 0.1f),
                        Vec3f(0.f, 0.f, -1.f)}) {
    ASSERT_EQ(radius_neighbourhood(view, c, 0.3f, &nb), NeighbourhoodStatus::kOk);
    EXPECT_EQ(sorted(nb.indices()), brute_force(view, c, 0.3f)) << c.transpose();
  }
  // A ball containing the optical centre scans everything.
  ASSERT_EQ(radius_neighbourhood(view, Vec3f(0.f, 0.f, 0.1f), 0.5f, &nb), NeighbourhoodStatus::kOk);
  EXPECT_EQ(nb.pixels_scanned(), view.size());
  // Corner seeds.
  for (std::size_t seed : {view.index(0, 0), view.index(639, 479), view.index(639, 0)}) {
    if (!view.is_valid(seed)) continue;
    ASSERT_EQ(radius_neighbourhood(view, seed, 0.05f, &nb), NeighbourhoodStatus::kOk);
    EXPECT_EQ(sorted(nb.indices()), brute_force(view, Vec3f(view.point(seed)), 0.05f));
  }
}

TEST(RadiusNeighbourhood, WorksWithEstimatedIntrinsics) {
  OrganizedCloud cloud = test_scene();
  cloud.intrinsics.reset();
  const OrganizedView raw = OrganizedView::of(cloud);
  const IntrinsicsEstimate k = estimate_intrinsics(raw);
  ASSERT_TRUE(k.ok()) << k.message;
  const OrganizedView view = raw.with_intrinsics(k.intrinsics);
  Neighbourhood nb;
  for (int v = 20; v < 480; v += 61) {
    for (int u = 10; u < 640; u += 53) {
      const std::size_t seed = view.index(u, v);
      if (!view.is_valid(seed)) continue;
      ASSERT_EQ(radius_neighbourhood(view, seed, 0.03f, &nb), NeighbourhoodStatus::kOk);
      EXPECT_EQ(sorted(nb.indices()), brute_force(view, Vec3f(view.point(seed)), 0.03f));
    }
  }
}

TEST(RadiusNeighbourhood, BufferStopsGrowing) {
  const OrganizedCloud cloud = test_scene();
  const OrganizedView view = OrganizedView::of(cloud);
  Neighbourhood nb;
  nb.reserve(100000);
  const Vec3f* storage = nb.points().data();
  for (int v = 0; v < 480; v += 7) {
    for (int u = 0; u < 640; u += 7) {
      if (view.is_valid(view.index(u, v))) radius_neighbourhood(view, view.index(u, v), 0.02f, &nb);
    }
  }
  EXPECT_EQ(nb.points().data(), storage);  // no reallocation
}

TEST(RadiusNeighbourhood, BadInput) {
  const OrganizedCloud cloud = test_scene();
  const OrganizedView view = OrganizedView::of(cloud);
  Neighbourhood nb;
  std::size_t valid = 0;
  while (!view.is_valid(valid)) ++valid;
  std::size_t invalid = 0;
  while (view.is_valid(invalid)) ++invalid;
  EXPECT_EQ(radius_neighbourhood(view, view.size(), 0.02f, &nb), NeighbourhoodStatus::kSeedOutOfRange);
  EXPECT_EQ(radius_neighbourhood(view, invalid, 0.02f, &nb), NeighbourhoodStatus::kSeedInvalid);
  EXPECT_EQ(radius_neighbourhood(view, valid, 0.f, &nb), NeighbourhoodStatus::kInvalidRadius);
  EXPECT_EQ(radius_neighbourhood(view, valid, -1.f, &nb), NeighbourhoodStatus::kInvalidRadius);
  EXPECT_EQ(radius_neighbourhood(view, valid, std::numeric_limits<float>::quiet_NaN(), &nb),
            NeighbourhoodStatus::kInvalidRadius);
  EXPECT_EQ(radius_neighbourhood(view, Vec3f::Constant(std::numeric_limits<float>::quiet_NaN()), 0.02f, &nb),
            NeighbourhoodStatus::kSeedInvalid);
  OrganizedCloud no_k = cloud;
  no_k.intrinsics.reset();
  EXPECT_EQ(radius_neighbourhood(OrganizedView::of(no_k), valid, 0.02f, &nb), NeighbourhoodStatus::kNoIntrinsics);
  EXPECT_TRUE(nb.empty());
  EXPECT_STREQ(to_string(NeighbourhoodStatus::kNoIntrinsics), "no_intrinsics");
  // A ball that projects entirely outside the image.
  EXPECT_EQ(radius_neighbourhood(view, Vec3f(50.f, 0.f, 1.f), 0.1f, &nb), NeighbourhoodStatus::kOk);
  EXPECT_TRUE(nb.empty());
  EXPECT_EQ(nb.pixels_scanned(), 0u);
}

}  // namespace
}  // namespace cpatch
