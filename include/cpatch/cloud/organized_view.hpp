#pragma once
/// \file
/// A non-owning view of an organized point cloud: a row-major width x height
/// grid of xyz points in the sensor frame, plus the pinhole intrinsics that
/// map each pixel to its viewing ray.
///
/// The view reads `x, y, z` as the first three floats of each element, with a
/// fixed stride between elements, so one view type serves
/// - cpatch::OrganizedCloud (stride 3 floats): `OrganizedView::of(cloud)`;
/// - plain float arrays (any stride >= 3): `OrganizedView::from_xyz(...)`;
/// - pcl::PointCloud<PointT> of any PCL point type with x, y, z first:
///   `cpatch::pcl_view(cloud)` in cpatch/pcl/organized_view.hpp.
///
/// Non-finite points (NaN or inf in any coordinate) are "no return": every
/// algorithm in cloud/ and detect/ skips them. `is_valid(i)` is the one test.
///
/// Thread safety: a view is an immutable value; many threads may read it.
/// Preconditions: the viewed storage outlives the view and is not resized.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include "cpatch/cloud/organized_cloud.hpp"
#include "cpatch/core/types.hpp"
#include "cpatch/sensor/pinhole_intrinsics.hpp"

namespace cpatch {

/// Integer pixel coordinates: u = column, v = row.
struct Pixel {
  int u = 0;
  int v = 0;
  friend bool operator==(const Pixel& a, const Pixel& b) { return a.u == b.u && a.v == b.v; }
};

class OrganizedView {
 public:
  /// An empty 0x0 view.
  OrganizedView() = default;

  /// Views width*height elements starting at `xyz`, each `stride` floats
  /// apart, whose first three floats are x, y, z [m]. Throws
  /// std::invalid_argument on a negative size, a stride below 3, a null
  /// pointer for a non-empty grid, or intrinsics whose size differs from the
  /// grid's.
  static OrganizedView from_xyz(const float* xyz, int width, int height, std::size_t stride,
                                const PinholeIntrinsics* intrinsics = nullptr) {
    if (width < 0 || height < 0) {
      throw std::invalid_argument("OrganizedView: size must be non-negative, got " + std::to_string(width) + "x" +
                                  std::to_string(height));
    }
    if (stride < 3) throw std::invalid_argument("OrganizedView: stride must be >= 3 floats, got " + std::to_string(stride));
    if (xyz == nullptr && width * static_cast<std::size_t>(height) > 0) {
      throw std::invalid_argument("OrganizedView: null point array for a non-empty grid");
    }
    OrganizedView view;
    view.data_ = xyz;
    view.width_ = width;
    view.height_ = height;
    view.stride_ = stride;
    if (intrinsics) view = view.with_intrinsics(*intrinsics);
    return view;
  }

  /// Views an OrganizedCloud (with its intrinsics when it has them). Throws
  /// std::invalid_argument when the cloud's arrays disagree with its size.
  static OrganizedView of(const OrganizedCloud& cloud) {
    std::string why;
    if (!cloud.validate(&why)) throw std::invalid_argument("OrganizedView: " + why);
    const float* data = cloud.points.empty() ? nullptr : cloud.points.front().data();
    return from_xyz(data, cloud.width, cloud.height, 3, cloud.intrinsics ? &*cloud.intrinsics : nullptr);
  }

  /// The same view with the given intrinsics. Throws std::invalid_argument
  /// when they are invalid or their size is not the grid's.
  OrganizedView with_intrinsics(const PinholeIntrinsics& intrinsics) const {
    std::string why;
    if (!intrinsics.validate(&why)) throw std::invalid_argument("OrganizedView: " + why);
    if (intrinsics.width != width_ || intrinsics.height != height_) {
      throw std::invalid_argument("OrganizedView: intrinsics are for " + std::to_string(intrinsics.width) + "x" +
                                  std::to_string(intrinsics.height) + ", the grid is " + std::to_string(width_) +
                                  "x" + std::to_string(height_));
    }
    OrganizedView view = *this;
    view.intrinsics_ = intrinsics;
    view.has_intrinsics_ = true;
    return view;
  }

  int width() const { return width_; }
  int height() const { return height_; }
  std::size_t size() const { return static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_); }
  bool empty() const { return size() == 0; }
  /// Distance between consecutive points [floats].
  std::size_t stride() const { return stride_; }
  /// True for a grid of more than one row (PCL's notion of organized).
  bool is_organized() const { return height_ > 1 && width_ > 1; }

  bool has_intrinsics() const { return has_intrinsics_; }
  /// The intrinsics; meaningful only when has_intrinsics().
  const PinholeIntrinsics& intrinsics() const { return intrinsics_; }

  std::size_t index(int u, int v) const { return static_cast<std::size_t>(v) * static_cast<std::size_t>(width_) + u; }
  std::size_t index(Pixel p) const { return index(p.u, p.v); }
  Pixel pixel(std::size_t i) const {
    return {static_cast<int>(i % static_cast<std::size_t>(width_)), static_cast<int>(i / static_cast<std::size_t>(width_))};
  }
  bool contains(int u, int v) const { return u >= 0 && v >= 0 && u < width_ && v < height_; }

  /// Point i (no bounds check). Non-finite when the sensor gave no return.
  Eigen::Map<const Vec3f> point(std::size_t i) const { return Eigen::Map<const Vec3f>(data_ + i * stride_); }
  Eigen::Map<const Vec3f> point(int u, int v) const { return point(index(u, v)); }
  /// Raw pointer to point i's x (y and z follow).
  const float* raw(std::size_t i) const { return data_ + i * stride_; }

  /// True when point i has three finite coordinates. (The sum of three
  /// floats is finite exactly when each is, short of overflow at 1e38 m.)
  bool is_valid(std::size_t i) const { return is_valid_xyz(data_ + i * stride_); }
  /// The same test on a raw point (for loops that walk raw() themselves).
  static bool is_valid_xyz(const float* p) { return std::isfinite(p[0] + p[1] + p[2]); }

  /// Number of valid points (a full pass over the grid).
  std::size_t valid_count() const {
    std::size_t n = 0;
    for (std::size_t i = 0; i < size(); ++i) n += is_valid(i) ? 1 : 0;
    return n;
  }

 private:
  const float* data_ = nullptr;
  int width_ = 0;
  int height_ = 0;
  std::size_t stride_ = 3;
  PinholeIntrinsics intrinsics_{};
  bool has_intrinsics_ = false;
};

}  // namespace cpatch
