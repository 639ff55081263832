// Method I's plane removal (remove_planes) against the sequential search it
// replaces: find_dominant_plane on the pixels no earlier plane's band
// holds, a full pass per plane for the points behind it, and the window
// test counted pixel by pixel. The two must agree exactly, mask and planes.
#include <gtest/gtest.h>

#include "cloud/synthetic_scene.hpp"
#include "cpatch/detect/cluster_models.hpp"

namespace cpatch {
namespace {

using testing::NoiseModel;
using testing::Scene;

struct Removal {
  std::vector<std::uint8_t> mask;
  std::vector<Plane3d> planes;
};

/// The sequential search, written for clarity.
Removal sequential_removal(const OrganizedView& view, const ClusterModelOptions& o) {
  Removal r;
  r.mask.assign(view.size(), 0);
  std::size_t valid = 0;
  for (std::size_t i = 0; i < view.size(); ++i) valid += r.mask[i] = view.is_valid(i) ? 1 : 0;
  std::vector<std::uint8_t> search = r.mask;
  const float keep = float(o.plane_keep_sigmas * o.refinement.axial_sigma_per_m2);
  for (int k = 0; k < o.max_planes; ++k) {
    const DominantPlaneResult pl = find_dominant_plane(view, o.plane, search);
    if (!pl.ok() || double(pl.inliers) < o.min_plane_fraction * double(valid)) break;
    const Vec3f n = pl.plane.normal.cast<float>();
    const float d = float(pl.plane.offset);
    std::size_t behind = 0;
    for (std::size_t i = 0; i < view.size(); ++i) {
      const Vec3f p = view.point(i);
      behind += n.dot(p) + d < -2.0f * o.plane.band(p.z()) ? 1 : 0;
    }
    const bool background = double(behind) <= 0.1 * double(pl.inliers);
    if (background) r.planes.push_back(pl.plane);
    auto in_front = [&](std::size_t j) {
      if (!view.is_valid(j)) return false;
      const Vec3f q = view.point(j);
      return n.dot(q) + d > keep * q.z() * q.z();
    };
    const int half = o.plane_keep_window;
    for (std::size_t i = 0; i < view.size(); ++i) {
      if (!search[i]) continue;
      const Vec3f p = view.point(i);
      if (std::abs(n.dot(p) + d) > o.plane.band(p.z())) continue;
      search[i] = 0;
      if (!background) continue;
      if (o.plane_keep_fraction < 1 && half > 0 && in_front(i)) {
        const Pixel px = view.pixel(i);
        int front = 0, seen = 0;
        for (int v = px.v - half; v <= px.v + half; ++v) {
          for (int u = px.u - half; u <= px.u + half; ++u) {
            if (!view.contains(u, v) || !view.is_valid(view.index(u, v))) continue;
            ++seen;
            front += in_front(view.index(u, v)) ? 1 : 0;
          }
        }
        if (double(front) > o.plane_keep_fraction * double(seen)) continue;
      }
      r.mask[i] = 0;
    }
  }
  return r;
}

/// A wall and a floor at range `z`, a valve ring off the wall, a box on
/// the floor, a slab in front (a plane that is not background) and noise.
OrganizedCloud wall_and_floor(double z, std::uint64_t seed) {
  Scene s;
  const Vec3d wall_n = Vec3d(0.15, -0.05, -1).normalized();
  s.plane(Vec3d(0, 0, z), wall_n, 1);
  s.plane(Vec3d(0, 0.35 * z, 0), Vec3d(0, -1, -0.05).normalized(), 2);
  testing::add_valve(s, Vec3d(0, -0.05 * z, z) + 0.10 * wall_n, wall_n, 0.12, 0.02, 0.10, 20);
  s.box(Vec3d(0.2 * z, 0.3 * z, 0.8 * z), testing::frame_with_z(Vec3d(0, -1, 0)), {0.1, 0.1, 0.05}, 30);
  s.rectangle(Vec3d(-0.25 * z, -0.1 * z, 0.6 * z), Vec3d(0, 0, -1), Vec3d(1, 0, 0), 0.1 * z, 0.15 * z, 40);
  return s.render(NoiseModel{0.002, 0.01, 0.005, 6.0, seed});
}

void expect_same_removal(const OrganizedCloud& cloud, const ClusterModelOptions& o, const std::string& what) {
  const OrganizedView view = OrganizedView::of(cloud);
  const Removal want = sequential_removal(view, o);
  ClusterModelsWorkspace ws;
  ClusterModelsResult out;
  ASSERT_TRUE(detail::cluster_models_planes(view, o, &ws, &out)) << what << ": " << out.message;
  ASSERT_EQ(out.planes.size(), want.planes.size()) << what;
  for (std::size_t k = 0; k < want.planes.size(); ++k) {
    EXPECT_EQ(out.planes[k].normal, want.planes[k].normal) << what << " plane " << k;
    EXPECT_EQ(out.planes[k].offset, want.planes[k].offset) << what << " plane " << k;
  }
  std::size_t differ = 0, removed = 0;
  for (std::size_t i = 0; i < view.size(); ++i) {
    differ += ws.mask[i] != want.mask[i] ? 1 : 0;
    removed += want.mask[i] == 0 ? 1 : 0;
  }
  EXPECT_EQ(differ, 0u) << what;
  EXPECT_GT(removed, view.size() / 4) << what << ": the scene should lose its planes";
}

TEST(PlaneRemoval, EqualsTheSequentialSearch) {
  for (double z : {1.0, 2.8}) {
    const OrganizedCloud cloud = wall_and_floor(z, 11);
    for (int window : {0, 1, 2, 3, 4, 8}) {  // 8: rows wider than one 8-byte word
      ClusterModelOptions o;
      o.plane_keep_window = window;
      expect_same_removal(cloud, o, "z " + std::to_string(z) + " window " + std::to_string(window));
    }
  }
}

TEST(PlaneRemoval, EqualsTheSequentialSearchForEveryPlaneCount) {
  const OrganizedCloud cloud = wall_and_floor(1.6, 12);
  for (int planes : {1, 2, 3, 5, 8}) {  // beyond 4: the 8-lane pass
    ClusterModelOptions o;
    o.max_planes = planes;
    o.min_plane_fraction = 0.002;  // let small planes count, so that later lanes are used
    expect_same_removal(cloud, o, "max_planes " + std::to_string(planes));
  }
  ClusterModelOptions no_rescue;
  no_rescue.plane_keep_fraction = 1.0;
  expect_same_removal(cloud, no_rescue, "no window test");
}

// A curved scene alone: whatever planes the search accepts on it, both agree.
TEST(PlaneRemoval, EqualsTheSequentialSearchOnACurvedScene) {
  Scene s;
  s.sphere(Vec3d(0, 0, 1.0), 0.3, 1);
  const OrganizedCloud cloud = s.render(NoiseModel{0.002, 0.0, 0.0, 6.0, 3});
  const OrganizedView view = OrganizedView::of(cloud);
  ClusterModelsWorkspace ws;
  ClusterModelsResult out;
  ASSERT_TRUE(detail::cluster_models_planes(view, ClusterModelOptions{}, &ws, &out)) << out.message;
  const Removal want = sequential_removal(view, ClusterModelOptions{});
  EXPECT_EQ(ws.mask, want.mask);
  EXPECT_EQ(out.planes.size(), want.planes.size());
}

// The word-at-a-time run test against a byte loop, on every length and
// alignment, with and without a foreign byte.
TEST(PlaneRemoval, SameClaimRunMatchesAByteLoop) {
  std::uint64_t state = 0x9e3779b97f4a7c15ull;
  auto next = [&] { return state = state * 6364136223846793005ull + 1442695040888963407ull; };
  std::vector<std::uint8_t> bytes(64 + 8);
  for (int trial = 0; trial < 2000; ++trial) {
    const std::uint8_t mine = std::uint8_t(1 + next() % 4);
    for (auto& b : bytes) {
      const std::uint64_t r = next() >> 33;
      b = std::uint8_t((r % 10 == 0 ? r % 5 : mine) | ((r >> 8) % 3 == 0 ? detail::kClaimInFront : 0));
    }
    const int start = int(next() % 56), len = 1 + int(next() % 8);
    bool same = true;
    int want = 0;
    for (int x = start; x < start + len; ++x) {
      same = same && (bytes[std::size_t(x)] & 0x7f) == mine;
      want += bytes[std::size_t(x)] >> 7;
    }
    int front = 0;
    ASSERT_EQ(detail::same_claim_run(bytes.data() + start, len, mine, &front), same) << trial;
    if (same) {
      EXPECT_EQ(front, want) << trial;
    } else {
      EXPECT_EQ(front, 0) << trial;
    }
  }
}

}  // namespace
}  // namespace cpatch
