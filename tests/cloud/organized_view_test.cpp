#include "cpatch/cloud/organized_view.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace cpatch {
namespace {

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();

TEST(OrganizedView, ViewsAnOrganizedCloudWithoutCopy) {
  OrganizedCloud cloud(4, 3);
  cloud.at(2, 1) = Vec3f(1, 2, 3);
  const OrganizedView view = OrganizedView::of(cloud);
  EXPECT_EQ(view.width(), 4);
  EXPECT_EQ(view.height(), 3);
  EXPECT_EQ(view.size(), 12u);
  EXPECT_TRUE(view.is_organized());
  EXPECT_FALSE(view.has_intrinsics());
  EXPECT_EQ(view.raw(0), cloud.points.front().data());
  EXPECT_EQ(view.point(2, 1), Vec3f(1, 2, 3));
  EXPECT_TRUE(view.is_valid(view.index(2, 1)));
  EXPECT_FALSE(view.is_valid(0));
  EXPECT_EQ(view.valid_count(), 1u);
  EXPECT_EQ(view.pixel(view.index(2, 1)), (Pixel{2, 1}));
}

TEST(OrganizedView, StridedArrayLikePclPoints) {
  // x y z pad, as pcl::PointXYZ lays out its 16 bytes.
  std::vector<float> data = {1, 2, 3, 0, 4, 5, 6, 0, kNan, kNan, kNan, 0, 7, 8, 9, 0};
  const OrganizedView view = OrganizedView::from_xyz(data.data(), 2, 2, 4);
  EXPECT_EQ(view.point(1), Vec3f(4, 5, 6));
  EXPECT_EQ(view.point(1, 1), Vec3f(7, 8, 9));
  EXPECT_FALSE(view.is_valid(2));
  EXPECT_EQ(view.valid_count(), 3u);
}

TEST(OrganizedView, EveryNonFiniteCoordinateIsInvalid) {
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> data = {kNan, 0, 1, 0, kNan, 1, 0, 0, inf, -inf, 0, 1, 0.5f, 0.5f, 1};
  const OrganizedView view = OrganizedView::from_xyz(data.data(), 5, 1, 3);
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(view.is_valid(i)) << i;
  EXPECT_TRUE(view.is_valid(4));
  EXPECT_FALSE(view.is_organized());  // a single row
}

TEST(OrganizedView, IntrinsicsMustMatchTheGrid) {
  OrganizedCloud cloud(640, 480);
  const OrganizedView view = OrganizedView::of(cloud);
  const OrganizedView with = view.with_intrinsics(PinholeIntrinsics::kinect_vga());
  EXPECT_TRUE(with.has_intrinsics());
  EXPECT_DOUBLE_EQ(with.intrinsics().fx, 525.0);
  PinholeIntrinsics small = PinholeIntrinsics::kinect_vga();
  small.width = 320;
  EXPECT_THROW(view.with_intrinsics(small), std::invalid_argument);
  PinholeIntrinsics bad = PinholeIntrinsics::kinect_vga();
  bad.fx = -1;
  EXPECT_THROW(view.with_intrinsics(bad), std::invalid_argument);
  cloud.intrinsics = PinholeIntrinsics::kinect_vga();
  EXPECT_TRUE(OrganizedView::of(cloud).has_intrinsics());
}

TEST(OrganizedView, BadConstructionThrows) {
  std::vector<float> data(12, 0.f);
  EXPECT_THROW(OrganizedView::from_xyz(data.data(), -1, 2, 3), std::invalid_argument);
  EXPECT_THROW(OrganizedView::from_xyz(data.data(), 2, 2, 2), std::invalid_argument);
  EXPECT_THROW(OrganizedView::from_xyz(nullptr, 2, 2, 3), std::invalid_argument);
  EXPECT_NO_THROW(OrganizedView::from_xyz(nullptr, 0, 0, 3));
  OrganizedCloud broken(2, 2);
  broken.points.pop_back();
  EXPECT_THROW(OrganizedView::of(broken), std::invalid_argument);
}

TEST(OrganizedView, EmptyView) {
  const OrganizedView view;
  EXPECT_TRUE(view.empty());
  EXPECT_EQ(view.valid_count(), 0u);
  EXPECT_FALSE(view.is_organized());
}

}  // namespace
}  // namespace cpatch
