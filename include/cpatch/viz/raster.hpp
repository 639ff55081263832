#pragma once
/// \file
/// 2D drawing on an Image in pixel coordinates (the intrinsics' u, v; pixel
/// centres at integers): antialiased lines and discs, filled polygons.
/// Coverage-based antialiasing: a pixel is painted with opacity alpha times
/// the fraction of it (approximated by its centre's distance to the shape's
/// edge) that the shape covers. Everything clips to the image; coordinates
/// far outside it (a point just in front of the camera projects to 1e6 px)
/// cost nothing beyond the clip. Non-finite coordinates draw nothing.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "cpatch/core/types.hpp"
#include "cpatch/viz/image.hpp"

namespace cpatch::viz {

using Vec2d = cpatch::Vec2<double>;

/// How a line is drawn.
struct Stroke {
  Rgb8 colour{255, 255, 255};
  double width_px = 1.5;  ///< full width [px]
  float alpha = 1.0f;     ///< opacity in [0, 1]
};

namespace detail {

/// floor(x) and ceil(x) as ints clamped to [lo, hi], NaN to lo: projected
/// coordinates can lie far beyond an int, and casting those is undefined.
inline int floor_clamped(double x, int lo, int hi) {
  const double f = std::floor(x);
  return f >= hi ? hi : f >= lo ? static_cast<int>(f) : lo;
}
inline int ceil_clamped(double x, int lo, int hi) {
  const double c = std::ceil(x);
  return c >= hi ? hi : c >= lo ? static_cast<int>(c) : lo;
}

/// Liang-Barsky: clips segment a-b to the box [lo, hi]^2 in place; false when nothing is left.
inline bool clip_segment(Vec2d* a, Vec2d* b, const Vec2d& lo, const Vec2d& hi) {
  const Vec2d d = *b - *a;
  double t0 = 0.0, t1 = 1.0;
  const auto edge = [&](double p, double q) {  // the part with p t <= q survives
    if (p == 0.0) return q >= 0.0;
    const double t = q / p;
    if (p < 0.0) {
      if (t > t1) return false;
      t0 = std::max(t0, t);
    } else {
      if (t < t0) return false;
      t1 = std::min(t1, t);
    }
    return true;
  };
  if (!edge(-d.x(), a->x() - lo.x()) || !edge(d.x(), hi.x() - a->x()) || !edge(-d.y(), a->y() - lo.y()) ||
      !edge(d.y(), hi.y() - a->y()))
    return false;
  const Vec2d a0 = *a;
  *a = a0 + t0 * d;
  *b = a0 + t1 * d;
  return true;
}

inline double segment_distance(const Vec2d& p, const Vec2d& a, const Vec2d& b) {
  const Vec2d d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}

inline float coverage(double half_width, double distance) {
  return static_cast<float>(std::clamp(half_width + 0.5 - distance, 0.0, 1.0));
}

}  // namespace detail

namespace detail {

/// Calls visit(u, v, coverage) for every image pixel the thick segment a-b
/// (half width hw, round caps) covers in part.
template <typename Visit>
void rasterize_segment(int width, int height, Vec2d a, Vec2d b, double hw, Visit&& visit) {
  if (width <= 0 || height <= 0 || !(a.allFinite() && b.allFinite()) || !(hw > 0.0)) return;
  const double pad = hw + 2.0;
  if (!clip_segment(&a, &b, Vec2d(-pad, -pad), Vec2d(width - 1 + pad, height - 1 + pad))) return;
  const Vec2d d = b - a;
  const bool steep = std::abs(d.y()) > std::abs(d.x());
  const double major = steep ? d.y() : d.x();
  const double a_major = steep ? a.y() : a.x(), b_major = steep ? b.y() : b.x();
  // Walk the major axis; across it, the thick line spans (hw + 1) / cos(angle) pixels.
  const double across = (hw + 1.0) * (std::abs(major) > 0.0 ? d.norm() / std::abs(major) : 1.0);
  const int m_size = steep ? height : width;
  const int m_lo = ceil_clamped(std::min(a_major, b_major) - hw - 1.0, 0, m_size);
  const int m_hi = floor_clamped(std::max(a_major, b_major) + hw + 1.0, -1, m_size - 1);
  const int k_max = (steep ? width : height) - 1;
  for (int m = m_lo; m <= m_hi; ++m) {
    const double s = std::abs(major) > 0.0 ? std::clamp((m - a_major) / major, 0.0, 1.0) : 0.0;
    const double c = steep ? a.x() + s * d.x() : a.y() + s * d.y();
    const int k_lo = ceil_clamped(c - across, 0, k_max + 1);
    const int k_hi = floor_clamped(c + across, -1, k_max);
    for (int k = k_lo; k <= k_hi; ++k) {
      const int u = steep ? k : m, v = steep ? m : k;
      const float cov = coverage(hw, segment_distance(Vec2d(u, v), a, b));
      if (cov > 0.0f) visit(u, v, cov);
    }
  }
}

}  // namespace detail

/// An antialiased segment from a to b with round caps.
inline void draw_line(Image& image, const Vec2d& a, const Vec2d& b, const Stroke& stroke) {
  detail::rasterize_segment(image.width(), image.height(), a, b, 0.5 * stroke.width_px,
                            [&](int u, int v, float cov) { image.blend(u, v, stroke.colour, stroke.alpha * cov); });
}

/// Segments drawn as one shape: each pixel is painted once, with the
/// largest coverage any segment gives it, so the joints of a polyline do
/// not darken and a translucent line is even. (A coverage buffer over the
/// shape's bounding box in the image collects the maxima.)
inline void draw_segments(Image& image, const std::vector<std::array<Vec2d, 2>>& segments, const Stroke& stroke) {
  if (segments.empty() || image.empty() || !(stroke.width_px > 0.0)) return;
  const double reach = 0.5 * stroke.width_px + 1.0;
  double lo_u = image.width(), lo_v = image.height(), hi_u = -1.0, hi_v = -1.0;
  for (const auto& s : segments) {
    for (const Vec2d& p : s) {
      if (!p.allFinite()) continue;
      lo_u = std::min(lo_u, p.x() - reach), hi_u = std::max(hi_u, p.x() + reach);
      lo_v = std::min(lo_v, p.y() - reach), hi_v = std::max(hi_v, p.y() + reach);
    }
  }
  const int u0 = detail::floor_clamped(lo_u, 0, image.width()), v0 = detail::floor_clamped(lo_v, 0, image.height());
  const int u1 = detail::ceil_clamped(hi_u, -1, image.width() - 1);
  const int v1 = detail::ceil_clamped(hi_v, -1, image.height() - 1);
  if (u1 < u0 || v1 < v0) return;
  const auto bw = static_cast<std::size_t>(u1 - u0 + 1);
  std::vector<float> cover(bw * static_cast<std::size_t>(v1 - v0 + 1), 0.0f);
  for (const auto& s : segments)
    detail::rasterize_segment(image.width(), image.height(), s[0], s[1], 0.5 * stroke.width_px, [&](int u, int v, float c) {
      if (u < u0 || u > u1 || v < v0 || v > v1) return;  // only where an endpoint was not finite
      float& m = cover[static_cast<std::size_t>(v - v0) * bw + static_cast<std::size_t>(u - u0)];
      m = std::max(m, c);
    });
  for (int v = v0; v <= v1; ++v) {
    const float* row = cover.data() + static_cast<std::size_t>(v - v0) * bw;
    for (int u = u0; u <= u1; ++u)
      if (row[u - u0] > 0.0f) image.blend(u, v, stroke.colour, stroke.alpha * row[u - u0]);
  }
}

/// Consecutive segments through `points`, and back to the first when `closed`, as one shape (draw_segments()).
inline void draw_polyline(Image& image, const std::vector<Vec2d>& points, bool closed, const Stroke& stroke) {
  const std::size_t n = points.size();
  std::vector<std::array<Vec2d, 2>> segments;
  if (n == 1) segments.push_back({points[0], points[0]});
  for (std::size_t i = 0; i + 1 < n; ++i) segments.push_back({points[i], points[i + 1]});
  if (closed && n > 2) segments.push_back({points[n - 1], points[0]});
  draw_segments(image, segments, stroke);
}

/// An antialiased filled disc of radius `radius_px` about `centre`.
inline void fill_disc(Image& image, const Vec2d& centre, double radius_px, Rgb8 colour, float alpha = 1.0f) {
  if (image.empty() || !centre.allFinite() || !(radius_px > 0.0)) return;
  const int u0 = detail::floor_clamped(centre.x() - radius_px - 1.0, 0, image.width());
  const int u1 = detail::ceil_clamped(centre.x() + radius_px + 1.0, -1, image.width() - 1);
  const int v0 = detail::floor_clamped(centre.y() - radius_px - 1.0, 0, image.height());
  const int v1 = detail::ceil_clamped(centre.y() + radius_px + 1.0, -1, image.height() - 1);
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u) {
      const float cov = detail::coverage(radius_px, (Vec2d(u, v) - centre).norm());
      if (cov > 0.0f) image.blend(u, v, colour, alpha * cov);
    }
}

/// Fills the polygon through `points` (even-odd rule, pixel centres
/// inside; each pixel is painted once, so a translucent fill is even).
/// Edges are not antialiased: draw the outline on top for that.
inline void fill_polygon(Image& image, const std::vector<Vec2d>& points, Rgb8 colour, float alpha = 1.0f) {
  const std::size_t n = points.size();
  if (image.empty() || n < 3) return;
  double y_lo = points[0].y(), y_hi = points[0].y();
  for (const Vec2d& p : points) {
    if (!p.allFinite()) return;
    y_lo = std::min(y_lo, p.y());
    y_hi = std::max(y_hi, p.y());
  }
  const int v0 = detail::ceil_clamped(y_lo, 0, image.height());
  const int v1 = detail::floor_clamped(y_hi, -1, image.height() - 1);
  std::vector<double> xs;
  for (int v = v0; v <= v1; ++v) {
    xs.clear();
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2d& p = points[i];
      const Vec2d& q = points[(i + 1) % n];
      if ((p.y() <= v) != (q.y() <= v)) xs.push_back(p.x() + (v - p.y()) * (q.x() - p.x()) / (q.y() - p.y()));
    }
    std::sort(xs.begin(), xs.end());
    for (std::size_t k = 0; k + 1 < xs.size(); k += 2) {
      const int u0 = detail::ceil_clamped(xs[k], 0, image.width());
      const int u1 = detail::ceil_clamped(xs[k + 1], 0, image.width()) - 1;
      for (int u = u0; u <= u1; ++u) image.blend(u, v, colour, alpha);
    }
  }
}

/// Fills the axis-aligned rectangle [u0, u1] x [v0, v1] (inclusive, clipped).
inline void fill_rect(Image& image, int u0, int v0, int u1, int v1, Rgb8 colour, float alpha = 1.0f) {
  for (int v = std::max(0, v0); v <= std::min(image.height() - 1, v1); ++v)
    for (int u = std::max(0, u0); u <= std::min(image.width() - 1, u1); ++u) image.blend(u, v, colour, alpha);
}

}  // namespace cpatch::viz
