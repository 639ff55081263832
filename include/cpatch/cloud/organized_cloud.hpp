#pragma once
/// \file
/// An owned organized point cloud: a row-major width x height grid of points
/// in the sensor frame, with NaN coordinates where the sensor gave no return.
/// This is what the PCD loader returns and what the simulator renders; the
/// algorithms take views (see organized_view.hpp) so they also run on PCL
/// clouds without a copy.

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "cpatch/core/types.hpp"
#include "cpatch/sensor/pinhole_intrinsics.hpp"

namespace cpatch {

struct OrganizedCloud {
  int width = 0;
  int height = 0;
  std::vector<Vec3f> points;                       ///< width*height, row-major, [m]; NaN = no return
  std::vector<std::array<std::uint8_t, 3>> colors;  ///< empty, or width*height RGB
  std::vector<std::uint32_t> labels;                ///< empty, or width*height per-point labels
  std::optional<PinholeIntrinsics> intrinsics;      ///< known intrinsics, if any

  OrganizedCloud() = default;
  OrganizedCloud(int w, int h)
      : width(w), height(h),
        points(static_cast<std::size_t>(w) * static_cast<std::size_t>(h),
               Vec3f::Constant(std::numeric_limits<float>::quiet_NaN())) {}

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool has_colors() const { return !colors.empty(); }
  bool has_labels() const { return !labels.empty(); }
  /// Index of pixel (u = column, v = row).
  std::size_t index(int u, int v) const { return static_cast<std::size_t>(v) * width + u; }
  const Vec3f& at(int u, int v) const { return points[index(u, v)]; }
  Vec3f& at(int u, int v) { return points[index(u, v)]; }

  /// Number of points with finite coordinates.
  std::size_t finite_count() const {
    std::size_t n = 0;
    for (const auto& p : points) n += p.allFinite() ? 1 : 0;
    return n;
  }

  /// False (reason in `why`) when the sizes of the arrays disagree.
  bool validate(std::string* why = nullptr) const {
    const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    auto fail = [&](const std::string& m) {
      if (why) *why = m;
      return false;
    };
    if (width < 0 || height < 0) return fail("cloud size must be non-negative");
    if (points.size() != n)
      return fail("cloud has " + std::to_string(points.size()) + " points, expected width*height = " + std::to_string(n));
    if (!colors.empty() && colors.size() != n) return fail("cloud colors size does not match width*height");
    if (!labels.empty() && labels.size() != n) return fail("cloud labels size does not match width*height");
    return true;
  }
};

}  // namespace cpatch
