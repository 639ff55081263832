#include "cpatch/cloud/seeds.hpp"

#include <set>

#include <gtest/gtest.h>

#include "cloud/synthetic_scene.hpp"

namespace cpatch {
namespace {

using testing::NoiseModel;
using testing::Scene;

std::vector<std::uint32_t> labelled(const OrganizedCloud& c, std::uint32_t label) {
  std::vector<std::uint32_t> out;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c.labels[i] == label && c.points[i].allFinite()) out.push_back(std::uint32_t(i));
  }
  return out;
}

TEST(ValveSeedCount, PaperEquation2) {
  // 1.2 * 2 pi 0.15 / (2 * 0.04) = 14.14 -> 15 seeds.
  EXPECT_EQ(valve_seed_count(0.15, 0.04), 15u);
  EXPECT_EQ(valve_seed_count(0.15, 0.04, 1.0), 12u);  // 11.78 -> 12
  EXPECT_EQ(valve_seed_count(0.0, 0.04), 0u);
  EXPECT_EQ(valve_seed_count(0.1, -1.0), 0u);
  EXPECT_EQ(valve_seed_count(std::nan(""), 0.04), 0u);
}

TEST(UniformSeeds, DistinctValidDeterministic) {
  Scene s;
  s.plane({0, 0, 1.2}, {0, 0, -1}, 1).sphere({0, 0, 0.9}, 0.1, 2);
  const OrganizedCloud cloud = s.render(NoiseModel{0.001, 0.1, 0, 6, 3});
  const OrganizedView view = OrganizedView::of(cloud);
  auto object = labelled(cloud, 2);
  const auto a = uniform_seeds(view, object, 50, 7);
  const auto b = uniform_seeds(view, object, 50, 7);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a.size(), 50u);
  EXPECT_EQ(std::set<std::uint32_t>(a.begin(), a.end()).size(), 50u);
  for (auto i : a) EXPECT_EQ(cloud.labels[i], 2u);
  EXPECT_NE(uniform_seeds(view, object, 50, 8), a);
  // The order and duplicates of the candidates do not matter.
  auto shuffled = object;
  std::reverse(shuffled.begin(), shuffled.end());
  shuffled.insert(shuffled.end(), object.begin(), object.begin() + 100);
  EXPECT_EQ(uniform_seeds(view, shuffled, 50, 7), a);
  // More asked than there are: all of them; invalid and out-of-range ones are skipped.
  std::vector<std::uint32_t> few = {object[0], object[1], std::uint32_t(view.size() + 5)};
  for (std::uint32_t i = 0; i < view.size(); ++i) {
    if (!view.is_valid(i)) {
      few.push_back(i);
      break;
    }
  }
  EXPECT_EQ(uniform_seeds(view, few, 10, 1).size(), 2u);
  EXPECT_TRUE(uniform_seeds(view, {}, 10, 1).empty());
}

TEST(SaliencySeeds, KeepSmoothAndLevelSurfaces) {
  // A table (level) with a box: the box edges fail the DoN test, its
  // vertical sides fail the gravity test.
  Scene s;
  const Vec3d up(0, -0.8, -0.6);
  s.plane({0, 0.25, 1.0}, up, 1);
  s.box(Vec3d(0, 0.25, 1.0) + 0.06 * up.normalized(), testing::frame_with_z(up), {0.08, 0.08, 0.06}, 2);
  OrganizedCloud cloud = s.render(NoiseModel{0.0005, 0, 0, 6, 1});
  const OrganizedView view = OrganizedView::of(cloud);
  std::vector<std::uint32_t> all;
  for (std::uint32_t i = 0; i < view.size(); ++i) {
    if (view.is_valid(i)) all.push_back(i);
  }
  SaliencySeedOptions o;
  o.stride = 16;
  o.gravity = Vec3f(-up.normalized().cast<float>());
  const SaliencySeeds r = saliency_seeds(view, all, o);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_GT(r.seeds.size(), 100u);
  const Vec3f upf = up.normalized().cast<float>();
  for (std::size_t k = 0; k < r.seeds.size(); ++k) {
    EXPECT_LE(r.don_deg[k], 15.3f);
    EXPECT_LE(detail::angle_deg(r.normals[k], upf), 35.0f);  // no seed on the box's sides
    if (k > 0) {
      EXPECT_GE(r.don_deg[k], r.don_deg[k - 1]);  // smoothest first
    }
  }
  // Near the box's top edges the two scales disagree: fewer seeds there than on open table.
  SaliencySeedOptions strict = o;
  strict.max_don_deg = 2.0;
  EXPECT_LT(saliency_seeds(view, all, strict).seeds.size(), r.seeds.size());
}

TEST(SaliencySeeds, SuppressionSpacesSeedsApart) {
  Scene s;
  s.plane({0, 0, 1.0}, {0, 0.2, -1}, 1);
  const OrganizedCloud cloud = s.render(NoiseModel{0.0005, 0, 0, 6, 2});
  const OrganizedView view = OrganizedView::of(cloud);
  std::vector<std::uint32_t> all;
  for (std::uint32_t i = 0; i < view.size(); i += 3) {
    if (view.is_valid(i)) all.push_back(i);
  }
  SaliencySeedOptions o;
  o.nms_radius = 0.05f;
  o.stride = 7;
  o.max_seeds = 40;
  const SaliencySeeds r = saliency_seeds(view, all, o);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.seeds.size(), 40u);
  for (std::size_t a = 0; a < r.seeds.size(); ++a) {
    for (std::size_t b = a + 1; b < r.seeds.size(); ++b) {
      EXPECT_GE((Vec3f(view.point(r.seeds[a])) - Vec3f(view.point(r.seeds[b]))).norm(), 0.05f);
    }
  }
}

TEST(SaliencySeeds, BadInput) {
  OrganizedCloud nan_cloud(64, 48);
  nan_cloud.intrinsics = PinholeIntrinsics{525, 525, 31.5, 23.5, 64, 48};
  std::vector<std::uint32_t> some = {0, 1, 2, 100000};
  SaliencySeeds r = saliency_seeds(OrganizedView::of(nan_cloud), some);
  EXPECT_TRUE(r.ok());
  EXPECT_TRUE(r.seeds.empty());
  OrganizedCloud no_k(64, 48);
  EXPECT_EQ(saliency_seeds(OrganizedView::of(no_k), some).status, SeedStatus::kNoIntrinsics);
  SaliencySeedOptions bad;
  bad.large_radius = bad.small_radius;
  std::string why;
  EXPECT_FALSE(bad.validate(&why));
  EXPECT_NE(why.find("large_radius"), std::string::npos);
  EXPECT_EQ(saliency_seeds(OrganizedView::of(nan_cloud), some, bad).status, SeedStatus::kInvalidOptions);
  bad = {};
  bad.gravity = Vec3f(0, 2, 0);  // not unit
  EXPECT_FALSE(bad.validate());
}

}  // namespace
}  // namespace cpatch
