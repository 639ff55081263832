#pragma once
/// \file
/// Drawing sensor-frame geometry through pinhole intrinsics: segments,
/// polylines and filled polygons clipped at a near plane (z = kNearPlane_m)
/// so that geometry behind the camera never wraps onto the image; 3D
/// circles, patch outlines and translucent patch fills, coordinate frames
/// (x red, y green, z blue, each tip lettered).
///
/// Points are in the sensor frame (x right, y down, z forward) [m]; pixels
/// as PinholeIntrinsics::project() gives them. The image need not have the
/// intrinsics' size: drawing clips to the image.

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "cpatch/core/patch.hpp"
#include "cpatch/core/patch_sampling.hpp"
#include "cpatch/core/rigid_transform.hpp"
#include "cpatch/detect/shapes.hpp"
#include "cpatch/sensor/pinhole_intrinsics.hpp"
#include "cpatch/viz/image.hpp"
#include "cpatch/viz/raster.hpp"
#include "cpatch/viz/text.hpp"

namespace cpatch::viz {

/// Depth of the clipping plane in front of the camera [m].
constexpr double kNearPlane_m = 1e-3;

/// Clips the sensor-frame segment a-b to z >= kNearPlane_m and projects it;
/// false when it lies wholly behind the plane (or is not finite).
inline bool project_segment(const PinholeIntrinsics& K, Vec3d a, Vec3d b, Vec2d* pa, Vec2d* pb) {
  if (!(a.allFinite() && b.allFinite())) return false;
  if (a.z() < kNearPlane_m && b.z() < kNearPlane_m) return false;
  if (a.z() < kNearPlane_m) a = a + (kNearPlane_m - a.z()) / (b.z() - a.z()) * (b - a);
  if (b.z() < kNearPlane_m) b = b + (kNearPlane_m - b.z()) / (a.z() - b.z()) * (a - b);
  *pa = K.project(a);
  *pb = K.project(b);
  return true;
}

/// The polygon clipped to z >= kNearPlane_m (Sutherland-Hodgman) and projected.
inline std::vector<Vec2d> project_polygon(const PinholeIntrinsics& K, const std::vector<Vec3d>& polygon) {
  std::vector<Vec2d> out;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3d& p = polygon[i];
    const Vec3d& q = polygon[(i + 1) % n];
    if (!(p.allFinite() && q.allFinite())) return {};
    const bool p_in = p.z() >= kNearPlane_m, q_in = q.z() >= kNearPlane_m;
    if (p_in) out.push_back(K.project(p));
    if (p_in != q_in) out.push_back(K.project(Vec3d(p + (kNearPlane_m - p.z()) / (q.z() - p.z()) * (q - p))));
  }
  return out;
}

inline void draw_segment_3d(Image& image, const PinholeIntrinsics& K, const Vec3d& a, const Vec3d& b,
                            const Stroke& stroke) {
  Vec2d pa, pb;
  if (project_segment(K, a, b, &pa, &pb)) draw_line(image, pa, pb, stroke);
}

inline void draw_polyline_3d(Image& image, const PinholeIntrinsics& K, const std::vector<Vec3d>& points, bool closed,
                             const Stroke& stroke) {
  const std::size_t n = points.size();
  std::vector<std::array<Vec2d, 2>> segments;
  segments.reserve(n);
  const auto add = [&](const Vec3d& a, const Vec3d& b) {
    std::array<Vec2d, 2> s;
    if (project_segment(K, a, b, &s[0], &s[1])) segments.push_back(s);
  };
  for (std::size_t i = 0; i + 1 < n; ++i) add(points[i], points[i + 1]);
  if (closed && n > 2) add(points[n - 1], points[0]);
  draw_segments(image, segments, stroke);  // one shape: even joints
}

/// Fills a planar-ish sensor-frame polygon (see fill_polygon()).
inline void fill_polygon_3d(Image& image, const PinholeIntrinsics& K, const std::vector<Vec3d>& polygon, Rgb8 colour,
                            float alpha) {
  fill_polygon(image, project_polygon(K, polygon), colour, alpha);
}

/// `segments` points on a 3D circle, counter-clockwise about its normal.
/// Empty when the circle is not finite, its radius not positive or its normal zero.
template <typename S>
std::vector<Vec3d> circle_points(const Circle3<S>& circle, int segments = 96) {
  const Circle3<double> c = circle.template cast<double>();
  if (!(c.centre.allFinite() && c.normal.allFinite() && std::isfinite(c.radius) && c.radius > 0.0) ||
      c.normal.norm() == 0.0 || segments < 3)
    return {};
  const Vec3d n = c.normal.normalized();
  const Vec3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  std::vector<Vec3d> out(static_cast<std::size_t>(segments));
  for (int k = 0; k < segments; ++k) {
    const double a = 2.0 * kPi<double> * k / segments;
    out[static_cast<std::size_t>(k)] = c.centre + c.radius * (std::cos(a) * e1 + std::sin(a) * e2);
  }
  return out;
}

template <typename S>
void draw_circle_3d(Image& image, const PinholeIntrinsics& K, const Circle3<S>& circle, const Stroke& stroke,
                    int segments = 96) {
  draw_polyline_3d(image, K, circle_points(circle, segments), true, stroke);
}

/// The patch's boundary curve on its surface, sensor frame: the outer ring
/// of triangulate()'s mesh (through every corner of rectangles and quads).
/// Samples off the surface sheet (a sphere smaller than its bound) are left out.
template <typename S>
std::vector<Vec3d> patch_boundary(const Patch<S>& patch, int segments = 64) {
  std::vector<Vec3d> out;
  if (segments < 3) return out;
  for (const S t : cpatch::detail::boundary_params(patch.bound(), segments)) {
    const Vec2<S> xy = patch.bound().boundary_point(t);
    const Vec3<S> p = patch.surface().point_at(xy.x(), xy.y());
    if (p.allFinite()) out.push_back(patch.to_sensor(p).template cast<double>());
  }
  return out;
}

template <typename S>
void draw_patch_outline(Image& image, const PinholeIntrinsics& K, const Patch<S>& patch, const Stroke& stroke,
                        int segments = 64) {
  draw_polyline_3d(image, K, patch_boundary(patch, segments), true, stroke);
}

/// The region inside the patch's projected boundary, painted once with
/// opacity `alpha` (the patches this draws face the sensor, so their
/// boundary projects to a simple closed curve).
template <typename S>
void fill_patch(Image& image, const PinholeIntrinsics& K, const Patch<S>& patch, Rgb8 colour, float alpha,
                int segments = 64) {
  fill_polygon_3d(image, K, patch_boundary(patch, segments), colour, alpha);
}

struct FrameStyle {
  double axis_length_m = 0.05;  ///< length of each drawn axis [m]
  double width_px = 3.0;
  bool letters = true;          ///< "X", "Y", "Z" at the tips (hue is not the only cue)
  bool halo = true;             ///< a dark outline under each axis, for contrast
};

/// The frame T_sensor_frame as three axes from its origin: x red, y green,
/// z blue. Axes pointing away from the camera are drawn first so nearer
/// ones stay on top.
template <typename S>
void draw_frame(Image& image, const PinholeIntrinsics& K, const RigidTransform<S>& T_sensor_frame,
                const FrameStyle& style = {}) {
  const RigidTransformd T = T_sensor_frame.template cast<double>();
  if (!(T.rotation.allFinite() && T.translation.allFinite()) || !(style.axis_length_m > 0.0)) return;
  static constexpr std::array<Rgb8, 3> kAxisColours{{{230, 30, 30}, {40, 200, 40}, {40, 90, 255}}};
  static constexpr std::array<const char*, 3> kLetters{{"X", "Y", "Z"}};
  std::array<int, 3> order{{0, 1, 2}};
  std::sort(order.begin(), order.end(), [&](int a, int b) { return T.rotation(2, a) > T.rotation(2, b); });
  const Vec3d o = T.translation;
  for (const int k : order) {
    const Vec3d tip = o + style.axis_length_m * T.rotation.col(k);
    if (style.halo) draw_segment_3d(image, K, o, tip, {Rgb8{0, 0, 0}, style.width_px + 2.0, 0.8f});
    draw_segment_3d(image, K, o, tip, {kAxisColours[static_cast<std::size_t>(k)], style.width_px, 1.0f});
    Vec2d po, pt;
    if (style.letters && project_segment(K, o, tip, &po, &pt) && tip.z() >= kNearPlane_m) {
      const Vec2d dir = (pt - po).norm() > 1e-9 ? Vec2d((pt - po).normalized()) : Vec2d(1.0, 0.0);
      const Vec2d at = pt + 7.0 * dir;
      TextStyle ts;
      ts.colour = kAxisColours[static_cast<std::size_t>(k)];
      constexpr int kFar = 1 << 20;  // far outside any image; keeps the int arithmetic defined
      draw_text(image, detail::floor_clamped(at.x() + 0.5, -kFar, kFar) - 2, detail::floor_clamped(at.y() + 0.5, -kFar, kFar) - 3,
                kLetters[static_cast<std::size_t>(k)], ts);
    }
  }
  Vec2d po, unused;
  if (project_segment(K, o, o, &po, &unused)) {
    fill_disc(image, po, 0.5 * style.width_px + 2.0, Rgb8{0, 0, 0});
    fill_disc(image, po, 0.5 * style.width_px + 1.0, Rgb8{255, 255, 255});
  }
}

}  // namespace cpatch::viz
