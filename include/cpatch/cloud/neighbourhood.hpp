#pragma once
/// \file
/// r-ball neighbourhoods on an organized grid by image-plane back-projection
/// (paper, Stage III step 6): the ball of radius r around the query point is
/// projected into the image, only the pixels of its bounding window are
/// scanned, and the points within r in 3D are kept. No k-d tree, and no
/// allocation once the output buffer has grown to the largest window seen.
///
/// The window is exact for a pinhole camera: its u limits are the tangents
/// to the ball from the optical centre in the x-z plane (angle of the centre
/// +- asin(r / |(x, z)|)), widened by kWindowSlackPx; v likewise in y-z. A
/// ball that reaches behind the camera plane scans to the image border on
/// that side. Preconditions: the view's intrinsics are the ones the cloud
/// was computed with, or estimated from it (estimate_intrinsics); a grid
/// point must project to within kWindowSlackPx of its own pixel.
///
///     Neighbourhood nb;                       // reuse across queries
///     auto s = radius_neighbourhood(view, view.index(u, v), 0.02f, &nb);
///     if (s == NeighbourhoodStatus::kOk) fit(nb.points());
///
/// Thread safety: queries on one view from many threads are safe with one
/// Neighbourhood per thread.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "cpatch/cloud/organized_view.hpp"
#include "cpatch/core/span.hpp"
#include "cpatch/core/types.hpp"

namespace cpatch {

enum class NeighbourhoodStatus {
  kOk,
  kNoIntrinsics,     ///< the view has no intrinsics (set or estimate them first)
  kSeedOutOfRange,   ///< seed index >= width*height
  kSeedInvalid,      ///< the seed point or query centre is not finite
  kInvalidRadius,    ///< radius not finite or <= 0
};

inline const char* to_string(NeighbourhoodStatus s) {
  switch (s) {
    case NeighbourhoodStatus::kOk: return "ok";
    case NeighbourhoodStatus::kNoIntrinsics: return "no_intrinsics";
    case NeighbourhoodStatus::kSeedOutOfRange: return "seed_out_of_range";
    case NeighbourhoodStatus::kSeedInvalid: return "seed_invalid";
    case NeighbourhoodStatus::kInvalidRadius: return "invalid_radius";
  }
  return "unknown";
}

/// Inclusive pixel rectangle [u0, u1] x [v0, v1]; empty when u0 > u1 or v0 > v1.
struct PixelWindow {
  int u0 = 0, u1 = -1, v0 = 0, v1 = -1;
  bool empty() const { return u0 > u1 || v0 > v1; }
  std::size_t area() const { return empty() ? 0 : std::size_t(u1 - u0 + 1) * std::size_t(v1 - v0 + 1); }
};

namespace detail {

/// Pixel interval [lo, hi] covered by the ball (a, z, r) in one image axis:
/// a is x (for u) or y (for v), f and c that axis's focal length and centre.
inline void projected_interval(float a, float z, float r, double f, double c, double* lo, double* hi) {
  const float d2 = a * a + z * z;
  const float r2 = r * r;
  const double inf = std::numeric_limits<double>::infinity();
  if (!(d2 > r2)) {  // the ball contains the optical centre's line: everything
    *lo = -inf;
    *hi = inf;
    return;
  }
  const float s = std::sqrt(d2 - r2);
  // tan(theta_c + delta) and tan(theta_c - delta) as ratios of sin / cos.
  const float cos_hi = z * s - a * r, cos_lo = z * s + a * r;
  *hi = cos_hi > 0 ? c + f * double((a * s + z * r) / cos_hi) : inf;
  *lo = cos_lo > 0 ? c + f * double((a * s - z * r) / cos_lo) : -inf;
}

inline int clamp_floor(double x, int lo, int hi) {
  if (!(x > lo)) return lo;  // also -inf and NaN
  if (x > hi) return hi;
  return static_cast<int>(std::floor(x));
}
inline int clamp_ceil(double x, int lo, int hi) {
  if (!(x < hi)) return hi;
  if (x < lo) return lo;
  return static_cast<int>(std::ceil(x));
}

}  // namespace detail

/// Pixels of slack around the exact projected window.
constexpr double kWindowSlackPx = 0.1;

/// The pixel window that holds every point of the grid within `radius` of
/// `centre` (clipped to the image; empty when the ball projects outside it).
inline PixelWindow projected_ball_window(const PinholeIntrinsics& k, const Vec3f& centre, float radius) {
  double ulo, uhi, vlo, vhi;
  detail::projected_interval(centre.x(), centre.z(), radius, k.fx, k.cx, &ulo, &uhi);
  detail::projected_interval(centre.y(), centre.z(), radius, k.fy, k.cy, &vlo, &vhi);
  PixelWindow w;
  const double e = kWindowSlackPx;
  if (uhi + e < 0 || vhi + e < 0 || ulo - e > k.width - 1 || vlo - e > k.height - 1) return w;  // empty
  // A grid point projects onto its own pixel centre, so the integer pixels
  // inside [lo, hi] suffice; kWindowSlackPx covers intrinsics estimated from
  // the cloud (their error is ~0.01 px) and float rounding.
  w.u0 = detail::clamp_ceil(ulo - e, 0, k.width - 1);
  w.u1 = detail::clamp_floor(uhi + e, 0, k.width - 1);
  w.v0 = detail::clamp_ceil(vlo - e, 0, k.height - 1);
  w.v1 = detail::clamp_floor(vhi + e, 0, k.height - 1);
  return w;
}

/// The points of one r-ball: their grid indices and coordinates, in row-major
/// order of the pixels. Reuse one buffer across queries: it grows to the
/// largest window scanned and then never allocates again.
class Neighbourhood {
 public:
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  /// Points inside the ball [m], in the view's frame.
  Span<const Vec3f> points() const { return {points_.data(), size_}; }
  /// Grid indices (v * width + u) of the points.
  Span<const std::uint32_t> indices() const { return {indices_.data(), size_}; }
  const Vec3f& point(std::size_t k) const { return points_[k]; }
  std::uint32_t index(std::size_t k) const { return indices_[k]; }
  /// Pixel coordinates of the k-th point.
  Pixel pixel(std::size_t k) const { return {int(indices_[k] % width_), int(indices_[k] / width_)}; }
  /// The query centre and radius of the last query.
  const Vec3f& centre() const { return centre_; }
  float radius() const { return radius_; }
  /// Pixels scanned by the last query (the projected window's area).
  std::size_t pixels_scanned() const { return scanned_; }

  /// Pre-grows the buffer so that windows of up to `n` pixels never allocate.
  void reserve(std::size_t n) {
    if (points_.size() < n) {
      points_.resize(n);
      indices_.resize(n);
    }
  }
  void clear() {
    size_ = 0;
    scanned_ = 0;
  }

 private:
  friend NeighbourhoodStatus radius_neighbourhood(const OrganizedView&, const Vec3f&, float, Neighbourhood*);
  std::vector<Vec3f> points_;
  std::vector<std::uint32_t> indices_;
  std::size_t size_ = 0;
  std::size_t scanned_ = 0;
  std::uint32_t width_ = 1;
  Vec3f centre_ = Vec3f::Zero();
  float radius_ = 0;
};

/// All valid points within `radius` [m] of `centre` (any point, not
/// necessarily on the grid). On failure `out` is left empty.
inline NeighbourhoodStatus radius_neighbourhood(const OrganizedView& view, const Vec3f& centre, float radius,
                                                Neighbourhood* out) {
  out->clear();
  if (!view.has_intrinsics()) return NeighbourhoodStatus::kNoIntrinsics;
  if (!(std::isfinite(radius) && radius > 0)) return NeighbourhoodStatus::kInvalidRadius;
  if (!centre.allFinite()) return NeighbourhoodStatus::kSeedInvalid;
  out->width_ = static_cast<std::uint32_t>(std::max(view.width(), 1));
  out->centre_ = centre;
  out->radius_ = radius;
  const PixelWindow w = projected_ball_window(view.intrinsics(), centre, radius);
  out->scanned_ = w.area();
  if (w.empty()) return NeighbourhoodStatus::kOk;
  out->reserve(w.area());
  const float r2 = radius * radius;
  const float cx = centre.x(), cy = centre.y(), cz = centre.z();
  const std::size_t stride = view.stride();
  Vec3f* dst = out->points_.data();
  std::uint32_t* dst_index = out->indices_.data();
  std::size_t n = 0;
  for (int v = w.v0; v <= w.v1; ++v) {
    const std::size_t first = view.index(w.u0, v);
    const float* p = view.raw(first);
    const int count = w.u1 - w.u0 + 1;
    for (int j = 0; j < count; ++j, p += stride) {
      const float x = p[0], y = p[1], z = p[2];
      const float dx = x - cx, dy = y - cy, dz = z - cz;
      // Branch-free: always write, advance only for points inside. The
      // buffer holds a whole window, so the write never overflows. NaN
      // compares false, so points without a return drop out here.
      dst[n] = Vec3f(x, y, z);
      dst_index[n] = static_cast<std::uint32_t>(first + std::size_t(j));
      n += (dx * dx + dy * dy + dz * dz <= r2) ? 1 : 0;
    }
  }
  out->size_ = n;
  return NeighbourhoodStatus::kOk;
}

/// The r-ball around the grid point `seed_index` (which must be valid).
inline NeighbourhoodStatus radius_neighbourhood(const OrganizedView& view, std::size_t seed_index, float radius,
                                                Neighbourhood* out) {
  out->clear();
  if (seed_index >= view.size()) return NeighbourhoodStatus::kSeedOutOfRange;
  if (!view.is_valid(seed_index)) return NeighbourhoodStatus::kSeedInvalid;
  return radius_neighbourhood(view, Vec3f(view.point(seed_index)), radius, out);
}

}  // namespace cpatch
