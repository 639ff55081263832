#include "cpatch/detect/plane_segmentation.hpp"

#include <gtest/gtest.h>

#include "cpatch/detect/segmentation_score.hpp"
#include "detect/table_scenes.hpp"

namespace cpatch {
namespace {

using testing::NoiseModel;
using testing::Scene;
using testing::Table;

SegmentationScore score(const OrganizedCloud& cloud, const GridClusters& objects) {
  SegmentationScoreOptions o;
  o.min_part_size = 100;
  return score_segmentation(cloud.labels, objects.label_image(), o);
}

TEST(PlaneSegmentation, FindsSeparateObjectsOnATable) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const OrganizedCloud cloud = testing::three_objects_scene(seed);
    const PlaneSegmentation r = segment_plane_objects(OrganizedView::of(cloud));
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_EQ(r.size(), 3u);
    const SegmentationScore s = score(cloud, r.objects);
    EXPECT_EQ(s.parts_found, 3u);
    EXPECT_EQ(s.clusters_matched, s.clusters);
    EXPECT_GT(r.plane.normal.dot(Table{}.normal), 0.999);
    for (std::size_t k = 0; k < r.size(); ++k) {
      for (auto i : r.object(k)) EXPECT_EQ(r.objects.labels[i], std::int32_t(k));
    }
  }
}

TEST(PlaneSegmentation, SplitsTouchingObjectsAtTheConcaveCrease) {
  const OrganizedCloud cloud = testing::stacked_boxes_scene();
  const OrganizedView view = OrganizedView::of(cloud);
  const PlaneSegmentation convex = segment_plane_objects(view);
  ASSERT_TRUE(convex.ok()) << convex.message;
  EXPECT_EQ(score(cloud, convex.objects).parts_found, 2u);
  EXPECT_EQ(convex.size(), 2u);

  PlaneSegmentationOptions plain;
  plain.split_concave = false;
  const PlaneSegmentation euclid = segment_plane_objects(view, plain);
  ASSERT_TRUE(euclid.ok());
  EXPECT_EQ(euclid.size(), 1u);  // Euclidean clustering merges the stack
}

TEST(ConvexSegmentation, KeepsConvexEdgesTogether) {
  // One box showing three faces, a sphere and a cylinder: all convex, each one part.
  Scene s;
  Table t;
  t.add_to(s);
  t.box(s, 0.0, 0.05, {0.08, 0.06, 0.07}, 0.7, 20);
  const OrganizedCloud cloud = s.render(NoiseModel{0.0015, 0.0, 0.0, 6.0, 5});
  const PlaneSegmentation r = segment_plane_objects(OrganizedView::of(cloud));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.size(), 1u);
  EXPECT_EQ(score(cloud, r.objects).parts_found, 1u);
}

TEST(ConvexSegmentation, WorksWithoutAMaskAndValidatesOptions) {
  const OrganizedCloud cloud = testing::stacked_boxes_scene();
  const GridClusters all = convex_segmentation(OrganizedView::of(cloud));
  ASSERT_TRUE(all.ok());
  EXPECT_GE(all.size(), 3u);  // the table is a part too
  ConvexSegmentationOptions bad;
  bad.cell_size = 1;
  std::string why;
  EXPECT_FALSE(bad.validate(&why));
  EXPECT_NE(why.find("cell_size"), std::string::npos);
  EXPECT_EQ(convex_segmentation(OrganizedView::of(cloud), bad).status, ClusteringStatus::kInvalidOptions);
  bad = {};
  bad.linking.distance_threshold = -1;
  EXPECT_FALSE(bad.validate(&why));
  EXPECT_NE(why.find("linking"), std::string::npos);
}

TEST(PlaneSegmentation, BadInput) {
  OrganizedCloud nan_cloud(640, 480);
  PlaneSegmentation r = segment_plane_objects(OrganizedView::of(nan_cloud));
  EXPECT_EQ(r.status, DetectStatus::kNoValidPoints);
  EXPECT_FALSE(r.message.empty());
  OrganizedCloud row(640, 1);
  EXPECT_EQ(segment_plane_objects(OrganizedView::of(row)).status, DetectStatus::kNotOrganized);
  Scene s;
  s.sphere({0, 0, 1.0}, 0.02, 1);  // ~350 points: no plane of 1000 inliers
  const OrganizedCloud ball = s.render();
  EXPECT_EQ(segment_plane_objects(OrganizedView::of(ball)).status, DetectStatus::kNoPlane);
  PlaneSegmentationOptions bad;
  bad.max_height = 0.001f;  // below min_height
  r = segment_plane_objects(OrganizedView::of(ball), bad);
  EXPECT_EQ(r.status, DetectStatus::kInvalidOptions);
  EXPECT_NE(r.message.find("max_height"), std::string::npos);
  bad = {};
  bad.enclosed_fraction = 1.0;
  EXPECT_FALSE(bad.validate());
  bad = {};
  bad.plane.sample_step = 0;
  std::string why;
  EXPECT_FALSE(bad.validate(&why));
  EXPECT_NE(why.find("plane: DominantPlaneOptions.sample_step"), std::string::npos);
}

TEST(PlaneSegmentation, MaxHeightAndWorkspaceReuse) {
  const OrganizedCloud cloud = testing::three_objects_scene();
  const OrganizedView view = OrganizedView::of(cloud);
  PlaneSegmentationOptions low;
  low.max_height = 0.03f;  // cuts every object to its bottom 3 cm
  PlaneSegmentationWorkspace ws;
  PlaneSegmentation r;
  segment_plane_objects(view, low, &ws, &r);
  ASSERT_TRUE(r.ok());
  for (std::size_t k = 0; k < r.size(); ++k) {
    for (auto i : r.object(k)) EXPECT_LE(r.plane.signed_distance(Vec3f(view.point(i)).cast<double>()), 0.03 + 1e-6);
  }
  segment_plane_objects(view, {}, &ws, &r);
  EXPECT_EQ(r.size(), 3u);
}

}  // namespace
}  // namespace cpatch
