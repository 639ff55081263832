#include "cpatch/detect/grid_clustering.hpp"

#include <algorithm>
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

}  // namespace
}  // namespace cpatch
