#include "cpatch/pcl/organized_view.hpp"

#include <limits>

#include <gtest/gtest.h>
#include <pcl/point_types.h>

#include "cpatch/cloud/intrinsics_estimation.hpp"
#include "cpatch/cloud/neighbourhood.hpp"

namespace cpatch {
namespace {

template <typename PointT>
pcl::PointCloud<PointT> pinhole_grid(int w, int h) {
  pcl::PointCloud<PointT> c;
  c.width = std::uint32_t(w);
  c.height = std::uint32_t(h);
  c.points.resize(std::size_t(w) * h);
  const PinholeIntrinsics k{500, 500, (w - 1) / 2.0, (h - 1) / 2.0, w, h};
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Vec3f p = k.back_project<float>(float(u), float(v), 1.0f + 0.001f * u);
      PointT& q = c.points[std::size_t(v) * w + u];
      q.x = p.x();
      q.y = p.y();
      q.z = p.z();
    }
  }
  return c;
}

template <typename PointT>
void check_view() {
  pcl::PointCloud<PointT> c = pinhole_grid<PointT>(64, 48);
  c.points[5].x = std::numeric_limits<float>::quiet_NaN();
  c.is_dense = true;  // wrong on purpose: the view tests every point
  const OrganizedView view = pcl_view(c);
  EXPECT_EQ(view.width(), 64);
  EXPECT_EQ(view.height(), 48);
  EXPECT_EQ(view.stride(), sizeof(PointT) / sizeof(float));
  EXPECT_FALSE(view.is_valid(5));
  EXPECT_EQ(view.valid_count(), c.size() - 1);
  EXPECT_EQ(view.point(10, 7), Vec3f(c.points[7 * 64 + 10].x, c.points[7 * 64 + 10].y, c.points[7 * 64 + 10].z));
  const IntrinsicsEstimate k = estimate_intrinsics(view);
  ASSERT_TRUE(k.ok()) << k.message;
  EXPECT_NEAR(k.intrinsics.fx, 500.0, 1e-2);
  const OrganizedView with = pcl_view(c, k.intrinsics);
  Neighbourhood nb;
  ASSERT_EQ(radius_neighbourhood(with, with.index(30, 20), 0.01f, &nb), NeighbourhoodStatus::kOk);
  EXPECT_GT(nb.size(), 10u);
}

TEST(PclView, EveryPointTypeWithXyzFirst) {
  check_view<pcl::PointXYZ>();
  check_view<pcl::PointXYZRGBA>();
  check_view<pcl::PointXYZI>();
  check_view<pcl::PointXYZL>();
  check_view<pcl::PointNormal>();
  check_view<pcl::PointXYZRGBNormal>();
}

TEST(PclView, BadClouds) {
  pcl::PointCloud<pcl::PointXYZ> c = pinhole_grid<pcl::PointXYZ>(8, 8);
  c.width = 9;  // width*height no longer matches
  EXPECT_THROW(pcl_view(c), std::invalid_argument);
  pcl::PointCloud<pcl::PointXYZ> empty;
  EXPECT_TRUE(pcl_view(empty).empty());
  pcl::PointCloud<pcl::PointXYZ> g = pinhole_grid<pcl::PointXYZ>(8, 8);
  PinholeIntrinsics wrong = PinholeIntrinsics::kinect_vga();
  EXPECT_THROW(pcl_view(g, wrong), std::invalid_argument);  // 640x480 intrinsics for an 8x8 grid
}

}  // namespace
}  // namespace cpatch
