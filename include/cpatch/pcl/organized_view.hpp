#pragma once
/// \file
/// OrganizedView over a pcl::PointCloud<PointT>, without a copy.
///
/// Works for every PCL point type whose first three floats are x, y, z
/// (PointXYZ, PointXYZI, PointXYZL, PointXYZRGB(A), PointXYZRGBL,
/// PointNormal, PointXYZRGBNormal, ...). Includes only <pcl/point_cloud.h>,
/// which any PCL user has already paid for; the algorithms themselves stay
/// in PCL-free headers.
///
///     pcl::PointCloud<pcl::PointXYZRGBA> cloud = ...;   // organized 640x480
///     auto view = cpatch::pcl_view(cloud);                // no intrinsics yet
///     auto k = cpatch::estimate_intrinsics(view);         // or pass known ones
///     if (k.ok()) view = view.with_intrinsics(k.intrinsics);
///
/// The view refers to cloud.points; it is invalidated when the cloud is
/// resized or destroyed. PCL's is_dense flag is ignored: validity is tested
/// per point.

#include <cstddef>
#include <stdexcept>

#include <pcl/point_cloud.h>

#include "cpatch/cloud/organized_view.hpp"

namespace cpatch {

/// A view of `cloud` (with `intrinsics` when given). Throws
/// std::invalid_argument when the cloud's width x height does not match its
/// point count, or when PointT does not start with three floats x, y, z.
template <typename PointT>
OrganizedView pcl_view(const pcl::PointCloud<PointT>& cloud, const PinholeIntrinsics* intrinsics = nullptr) {
  static_assert(sizeof(PointT) % sizeof(float) == 0, "PCL point type size must be a multiple of sizeof(float)");
  if (static_cast<std::size_t>(cloud.width) * cloud.height != cloud.points.size()) {
    throw std::invalid_argument("pcl_view: cloud width*height (" + std::to_string(cloud.width) + "x" +
                                std::to_string(cloud.height) + ") does not match its " +
                                std::to_string(cloud.points.size()) + " points");
  }
  if (cloud.points.empty()) return OrganizedView::from_xyz(nullptr, 0, 0, 3, nullptr);
  const PointT& first = cloud.points.front();
  const char* base = reinterpret_cast<const char*>(&first);
  if (reinterpret_cast<const char*>(&first.x) != base ||
      reinterpret_cast<const char*>(&first.y) != base + sizeof(float) ||
      reinterpret_cast<const char*>(&first.z) != base + 2 * sizeof(float)) {
    throw std::invalid_argument("pcl_view: point type does not start with x, y, z floats");
  }
  return OrganizedView::from_xyz(&first.x, static_cast<int>(cloud.width), static_cast<int>(cloud.height),
                                 sizeof(PointT) / sizeof(float), intrinsics);
}

template <typename PointT>
OrganizedView pcl_view(const pcl::PointCloud<PointT>& cloud, const PinholeIntrinsics& intrinsics) {
  return pcl_view(cloud, &intrinsics);
}

}  // namespace cpatch
