#include "cpatch/detect/grid_clustering.hpp"

#include <algorithm>
#include <limits>
#include <map>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "detect/table_scenes.hpp"

namespace cpatch {
namespace {

using testing::NoiseModel;
using testing::Scene;

// Two spheres in front of a wall: three surfaces separated by depth jumps.
OrganizedCloud spheres_scene() {
  Scene s;
  s.plane({0, 0, 2.0}, {0, 0, -1}, 1).sphere({-0.2, 0, 1.2}, 0.1, 2).sphere({0.2, 0.05, 1.0}, 0.08, 3);
  return s.render(NoiseModel{0.0015, 0.0, 0.0, 6.0, 9});
}

/// Fraction of each cluster's points that carry its majority label.
double purity(const GridClusters& c, const std::vector<std::uint32_t>& truth) {
  std::size_t agree = 0, total = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    std::map<std::uint32_t, std::size_t> votes;
    for (auto i : c.cluster(k)) ++votes[truth[i]];
    std::size_t best = 0;
    for (auto& [l, n] : votes) best = std::max(best, n);
    agree += best;
    total += c.cluster_size(k);
  }
  return double(agree) / double(total);
}

TEST(GridClusters, SeparatesSurfacesAtDepthJumps) {
  const OrganizedCloud cloud = spheres_scene();
  const GridClusters c = grid_clusters(OrganizedView::of(cloud));
  ASSERT_TRUE(c.ok()) << c.message;
  ASSERT_EQ(c.size(), 3u);
  // Largest first: the wall, then the nearer sphere (larger in the image).
  EXPECT_GT(c.cluster_size(0), c.cluster_size(1));
  EXPECT_GE(c.cluster_size(1), c.cluster_size(2));
  EXPECT_GT(purity(c, cloud.labels), 0.999);
  // Every valid point is in exactly one cluster, and labels agree with indices.
  std::size_t total = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    for (auto i : c.cluster(k)) EXPECT_EQ(c.labels[i], std::int32_t(k));
    total += c.cluster_size(k);
  }
  EXPECT_EQ(total + c.dropped_points, cloud.finite_count());
  const auto image = c.label_image();
  EXPECT_EQ(image.size(), cloud.size());
  EXPECT_EQ(*std::max_element(image.begin(), image.end()), 3u);
}

TEST(GridClusters, MaskSizeLimitsAndConnectivity) {
  const OrganizedCloud cloud = spheres_scene();
  const OrganizedView view = OrganizedView::of(cloud);
  std::vector<std::uint8_t> mask(cloud.size());
  for (std::size_t i = 0; i < mask.size(); ++i) mask[i] = cloud.labels[i] == 3;
  GridClusters c = grid_clusters(view, {}, mask);
  ASSERT_EQ(c.size(), 1u);
  for (auto i : c.cluster(0)) EXPECT_EQ(cloud.labels[i], 3u);

  GridClusteringOptions big_only;
  big_only.min_size = 50000;
  c = grid_clusters(view, big_only);
  ASSERT_EQ(c.size(), 1u);  // the wall only
  EXPECT_GT(c.dropped_points, 0u);
  GridClusteringOptions capped;
  capped.max_size = 50000;
  c = grid_clusters(view, capped);
  EXPECT_EQ(c.size(), 2u);  // the spheres only

  // A diagonal line of points is one cluster with 8-connectivity, many with 4.
  OrganizedCloud diag(64, 64);
  for (int k = 0; k < 64; ++k) diag.at(k, k) = Vec3f(k * 0.001f, k * 0.001f, 1.f);
  GridClusteringOptions single;
  single.min_size = 1;
  EXPECT_EQ(grid_clusters(OrganizedView::of(diag), single).size(), 64u);
  single.connectivity = 8;
  EXPECT_EQ(grid_clusters(OrganizedView::of(diag), single).size(), 1u);
}

TEST(GridClusters, ThresholdGrowsWithDepth) {
  // Neighbouring points 2 cm apart: linked at 2 m (1 cm + 1 cm * 4 = 5 cm), not at 0.5 m.
  for (float z : {0.5f, 2.0f}) {
    OrganizedCloud row(40, 2);
    for (int u = 0; u < 40; ++u) {
      row.at(u, 0) = Vec3f(u * 0.02f, 0.f, z);
      row.at(u, 1) = Vec3f(u * 0.02f, 0.001f, z);
    }
    GridClusteringOptions o;
    o.min_size = 1;
    const GridClusters c = grid_clusters(OrganizedView::of(row), o);
    EXPECT_EQ(c.size(), z < 1 ? 40u : 1u) << "z " << z;
  }
}

TEST(GridClusters, BadInput) {
  OrganizedCloud nan_cloud(64, 48);
  GridClusters c = grid_clusters(OrganizedView::of(nan_cloud));
  EXPECT_TRUE(c.ok());
  EXPECT_TRUE(c.empty());
  EXPECT_EQ(c.labels.size(), nan_cloud.size());

  OrganizedCloud row(100, 1);
  EXPECT_EQ(grid_clusters(OrganizedView::of(row)).status, ClusteringStatus::kNotOrganized);
  EXPECT_TRUE(grid_clusters(OrganizedView{}).ok());

  const OrganizedCloud cloud = spheres_scene();
  std::vector<std::uint8_t> short_mask(10, 1);
  c = grid_clusters(OrganizedView::of(cloud), {}, short_mask);
  EXPECT_EQ(c.status, ClusteringStatus::kMaskSizeMismatch);
  EXPECT_FALSE(c.message.empty());

  for (auto mutate : std::vector<void (*)(GridClusteringOptions&)>{
           [](GridClusteringOptions& o) { o.distance_threshold = 0; },
           [](GridClusteringOptions& o) { o.distance_per_metre2 = -1; },
           [](GridClusteringOptions& o) { o.connectivity = 6; },
           [](GridClusteringOptions& o) { o.min_size = 0; },
           [](GridClusteringOptions& o) { o.max_size = 5; }}) {
    GridClusteringOptions o;
    mutate(o);
    std::string why;
    EXPECT_FALSE(o.validate(&why));
    EXPECT_NE(why.find("GridClusteringOptions."), std::string::npos);
    EXPECT_EQ(grid_clusters(OrganizedView::of(cloud), o).status, ClusteringStatus::kInvalidOptions);
  }
}

// A refused input empties a reused result: no clusters, every label -1
// (the label image is written, not filled, on the way to clusters).
TEST(GridClusters, RefusedInputEmptiesAReusedResult) {
  const OrganizedCloud cloud = spheres_scene();
  GridClusters c;
  grid_clusters(OrganizedView::of(cloud), {}, {}, &c);
  ASSERT_TRUE(c.ok());
  ASSERT_FALSE(c.empty());
  const std::vector<std::uint8_t> short_mask(10, 1);
  grid_clusters(OrganizedView::of(cloud), {}, short_mask, &c);
  EXPECT_EQ(c.status, ClusteringStatus::kMaskSizeMismatch);
  EXPECT_NE(c.message.find("mask has 10 entries"), std::string::npos) << c.message;
  EXPECT_TRUE(c.empty());
  EXPECT_TRUE(c.indices.empty());
  EXPECT_EQ(c.dropped_points, 0u);
  ASSERT_EQ(c.labels.size(), cloud.size());
  EXPECT_TRUE(std::all_of(c.labels.begin(), c.labels.end(), [](std::int32_t l) { return l == -1; }));
  GridClusteringOptions bad;
  bad.connectivity = 6;
  grid_clusters(OrganizedView::of(cloud), {}, {}, &c);
  grid_clusters(OrganizedView::of(cloud), bad, {}, &c);
  EXPECT_EQ(c.status, ClusteringStatus::kInvalidOptions);
  EXPECT_NE(c.message.find("connectivity"), std::string::npos) << c.message;
  EXPECT_TRUE(c.empty());
  EXPECT_TRUE(std::all_of(c.labels.begin(), c.labels.end(), [](std::int32_t l) { return l == -1; }));
}

TEST(GridClusters, ResultBuffersAreReused) {
  const OrganizedCloud cloud = spheres_scene();
  const OrganizedView view = OrganizedView::of(cloud);
  GridClusters c;
  grid_clusters(view, {}, {}, &c);
  const auto* labels = c.labels.data();
  const auto* indices = c.indices.data();
  grid_clusters(view, {}, {}, &c);
  EXPECT_EQ(c.labels.data(), labels);
  EXPECT_EQ(c.indices.data(), indices);
  EXPECT_EQ(c.size(), 3u);
}

// The clusters of a plain flood fill over the same links: a pixel is
// linked to each earlier neighbour (left, up, and with 8-connectivity the
// two upper diagonals) within the threshold at its own depth. Labels by
// decreasing size, ties by first pixel; -1 off every cluster.
std::vector<std::int32_t> flood_fill_labels(const OrganizedView& view, const std::vector<std::uint8_t>& mask,
                                            const GridClusteringOptions& o) {
  const int w = view.width(), h = view.height();
  const std::size_t n = view.size();
  auto usable = [&](std::size_t i) { return (mask.empty() || mask[i]) && view.is_valid(i); };
  std::vector<std::vector<std::size_t>> links(n);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = view.index(u, v);
      if (!usable(i)) continue;
      const float step = o.max_step(view.point(i).z());
      auto link = [&](int du, int dv) {
        const int uu = u + du, vv = v + dv;
        if (!view.contains(uu, vv)) return;
        const std::size_t j = view.index(uu, vv);
        if (usable(j) && (view.point(i) - view.point(j)).squaredNorm() <= step * step) {
          links[i].push_back(j);
          links[j].push_back(i);
        }
      };
      link(-1, 0);
      link(0, -1);
      if (o.connectivity == 8) {
        link(-1, -1);
        link(1, -1);
      }
    }
  }
  std::vector<std::int32_t> component(n, -1);
  std::vector<std::vector<std::size_t>> members;
  for (std::size_t s = 0; s < n; ++s) {
    if (!usable(s) || component[s] >= 0) continue;
    const std::int32_t id = std::int32_t(members.size());
    members.emplace_back(1, s);
    component[s] = id;
    for (std::size_t k = 0; k < members.back().size(); ++k) {
      for (std::size_t j : links[members.back()[k]]) {
        if (component[j] < 0) {
          component[j] = id;
          members.back().push_back(j);
        }
      }
    }
  }
  std::vector<std::size_t> order;  // components in order of first pixel, then by size
  for (std::size_t k = 0; k < members.size(); ++k) {
    const std::size_t size = members[k].size();
    if (size >= o.min_size && (o.max_size == 0 || size <= o.max_size)) order.push_back(k);
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return members[a].size() > members[b].size(); });
  std::vector<std::int32_t> labels(n, -1);
  for (std::size_t k = 0; k < order.size(); ++k) {
    for (std::size_t i : members[order[k]]) labels[i] = std::int32_t(k);
  }
  return labels;
}

// Random grids against the flood fill: widths that are not a multiple of
// the mask's 8-pixel skip, masks with long empty runs and single pixels,
// invalid points, depth jumps, a stride of 4 floats, both connectivities.
TEST(GridClusters, EqualsAFloodFill) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> unit(0.f, 1.f);
  for (int trial = 0; trial < 24; ++trial) {
    const int w = 8 + int(rng() % 60), h = 2 + int(rng() % 30);
    std::vector<float> xyz(std::size_t(w) * std::size_t(h) * 4, 0.f);
    std::vector<std::uint8_t> mask(std::size_t(w) * std::size_t(h), 1);
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const std::size_t i = std::size_t(v) * std::size_t(w) + std::size_t(u);
        float* p = &xyz[4 * i];
        // Depth in steps of a few centimetres (near the 1 cm + 1 cm/m^2 threshold), with NaN holes.
        const float z = 1.0f + 0.03f * float(int(unit(rng) * 3)) + 0.002f * float(u % 5);
        p[0] = 0.002f * float(u);
        p[1] = 0.002f * float(v);
        p[2] = unit(rng) < 0.05f ? std::numeric_limits<float>::quiet_NaN() : z;
        // Runs of masked-out pixels (some longer than 8) and isolated ones.
        if ((u / 11 + v) % 3 == 0 || unit(rng) < 0.1f) mask[i] = 0;
      }
    }
    const OrganizedView view = OrganizedView::from_xyz(xyz.data(), w, h, 4);
    for (int connectivity : {4, 8}) {
      for (bool masked : {false, true}) {
        GridClusteringOptions o;
        o.min_size = 1 + rng() % 3;
        o.connectivity = connectivity;
        const std::vector<std::uint8_t> m = masked ? mask : std::vector<std::uint8_t>{};
        const GridClusters c = grid_clusters(view, o, m);
        ASSERT_TRUE(c.ok()) << c.message;
        ASSERT_EQ(c.labels, flood_fill_labels(view, m, o))
            << "trial " << trial << " " << w << "x" << h << " connectivity " << connectivity << " masked " << masked;
        ASSERT_GT(c.size(), 1u) << "trial " << trial;
      }
    }
  }
}

}  // namespace
}  // namespace cpatch
