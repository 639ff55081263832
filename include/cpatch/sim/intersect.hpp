#pragma once
/// \file
/// Exact ray intersection with each shape of shapes.hpp, in the shape's local
/// frame. The ray is o + t d (d need not be unit: the renderer passes the
/// pixel ray scaled so that t is the depth along the optical axis); each
/// function reports the nearest hit with t in (t_min, t_max) and the unit
/// surface normal there (sign arbitrary; the renderer faces it to the ray).
/// Passing the current depth-buffer value as t_max rejects hidden hits early.

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "cpatch/core/types.hpp"
#include "cpatch/sim/detail/polynomial_roots.hpp"
#include "cpatch/sim/shapes.hpp"

namespace cpatch::sim {

struct Hit {
  double t = 0.0;                    ///< ray parameter of the hit
  Vec3d normal = Vec3d::UnitZ();     ///< unit normal, local frame
};

namespace detail {
inline bool in_range(double t, double t_min, double t_max) { return t > t_min && t < t_max; }

/// Nearest root of a t^2 + 2 b t + c = 0 in (t_min, t_max) accepted by `keep(t)`.
template <typename Keep>
inline bool nearest_quadratic_root(double a, double b, double c, double t_min, double t_max, Keep keep, double* t) {
  if (a == 0.0) return false;
  const double disc = b * b - a * c;
  if (disc < 0.0) return false;
  const double q = -(b + std::copysign(std::sqrt(disc), b));  // no cancellation
  double r0 = q / a, r1 = q != 0.0 ? c / q : r0;
  if (r0 > r1) std::swap(r0, r1);
  if (in_range(r0, t_min, t_max) && keep(r0)) {
    *t = r0;
    return true;
  }
  if (in_range(r1, t_min, t_max) && keep(r1)) {
    *t = r1;
    return true;
  }
  return false;
}
}  // namespace detail

inline bool intersect(const Rectangle& s, const Vec3d& o, const Vec3d& d, double t_min, double t_max, Hit* hit) {
  if (d.z() == 0.0) return false;
  const double t = -o.z() / d.z();
  if (!detail::in_range(t, t_min, t_max)) return false;
  const double x = o.x() + t * d.x(), y = o.y() + t * d.y();
  if (std::abs(x) > s.half_x || std::abs(y) > s.half_y) return false;
  *hit = {t, Vec3d::UnitZ()};
  return true;
}

/// Slab method; when the ray starts inside the box the exit face is the hit.
inline bool intersect(const Box& s, const Vec3d& o, const Vec3d& d, double t_min, double t_max, Hit* hit) {
  double t_near = -std::numeric_limits<double>::infinity(), t_far = std::numeric_limits<double>::infinity();
  int near_axis = -1, far_axis = -1;
  for (int i = 0; i < 3; ++i) {
    const double h = s.half_extents[i];
    if (d[i] == 0.0) {
      if (std::abs(o[i]) > h) return false;
      continue;
    }
    double t0 = (-h - o[i]) / d[i], t1 = (h - o[i]) / d[i];
    if (t0 > t1) std::swap(t0, t1);
    if (t0 > t_near) t_near = t0, near_axis = i;
    if (t1 < t_far) t_far = t1, far_axis = i;
    if (t_near > t_far) return false;
  }
  double t;
  int axis;
  if (detail::in_range(t_near, t_min, t_max)) {
    t = t_near, axis = near_axis;
  } else if (detail::in_range(t_far, t_min, t_max)) {
    t = t_far, axis = far_axis;
  } else {
    return false;
  }
  if (axis < 0) return false;
  Vec3d n = Vec3d::Zero();
  n[axis] = 1.0;
  *hit = {t, n};
  return true;
}

inline bool intersect(const Sphere& s, const Vec3d& o, const Vec3d& d, double t_min, double t_max, Hit* hit) {
  double t;
  if (!detail::nearest_quadratic_root(d.squaredNorm(), o.dot(d), o.squaredNorm() - s.radius * s.radius, t_min, t_max,
                                      [](double) { return true; }, &t))
    return false;
  *hit = {t, (o + t * d) / s.radius};
  return true;
}

inline bool intersect(const Cylinder& s, const Vec3d& o, const Vec3d& d, double t_min, double t_max, Hit* hit) {
  bool found = false;
  const double r2 = s.radius * s.radius, h = s.half_length;
  double t;
  if (detail::nearest_quadratic_root(
          d.x() * d.x() + d.y() * d.y(), o.x() * d.x() + o.y() * d.y(), o.x() * o.x() + o.y() * o.y() - r2, t_min,
          t_max, [&](double tt) { return std::abs(o.z() + tt * d.z()) <= h; }, &t)) {
    const Vec3d p = o + t * d;
    *hit = {t, Vec3d(p.x(), p.y(), 0.0) / s.radius};
    t_max = t;
    found = true;
  }
  if (d.z() != 0.0) {
    for (int side = 0; side < 2; ++side) {
      if (!(side == 0 ? s.cap_bottom : s.cap_top)) continue;
      const double zc = side == 0 ? -h : h;
      const double tc = (zc - o.z()) / d.z();
      if (!detail::in_range(tc, t_min, t_max)) continue;
      const double x = o.x() + tc * d.x(), y = o.y() + tc * d.y();
      if (x * x + y * y > r2) continue;
      *hit = {tc, Vec3d::UnitZ()};
      t_max = tc;
      found = true;
    }
  }
  return found;
}

inline bool intersect(const Disk& s, const Vec3d& o, const Vec3d& d, double t_min, double t_max, Hit* hit) {
  if (d.z() == 0.0) return false;
  const double t = -o.z() / d.z();
  if (!detail::in_range(t, t_min, t_max)) return false;
  const double x = o.x() + t * d.x(), y = o.y() + t * d.y();
  const double q = x * x + y * y;
  if (q > s.radius * s.radius || q < s.inner_radius * s.inner_radius) return false;
  *hit = {t, Vec3d::UnitZ()};
  return true;
}

inline bool intersect(const SphericalCap& s, const Vec3d& o, const Vec3d& d, double t_min, double t_max, Hit* hit) {
  double t;
  if (!detail::nearest_quadratic_root(d.squaredNorm(), o.dot(d), o.squaredNorm() - s.radius * s.radius, t_min, t_max,
                                      [&](double tt) { return o.z() + tt * d.z() <= s.cut_z; }, &t))
    return false;
  *hit = {t, (o + t * d) / s.radius};
  return true;
}

namespace detail {
/// The piece [s0, s1] of the unit-speed ray o + s u inside the torus's
/// bounding sphere and its slab |z| <= r, both grown by 1e-6 (R + r) so the
/// piece starts strictly outside the surface (the top of the tube touches
/// the slab, its outer equator the sphere: without the margin f would be
/// zero to rounding at the start, of either sign, and a ray onto the very
/// top of the tube could be lost), clipped to [s_min, s_max]; false when
/// empty or when the piece stays inside the hole's cylinder (the distance
/// from the axis is convex along a ray, so both ends decide).
inline bool torus_segment(const Torus& s, const Vec3d& o, const Vec3d& u, double s_min, double s_max, double* s0,
                          double* s1) {
  const double R = s.ring_radius, margin = 1e-6 * (R + s.tube_radius);
  const double r = s.tube_radius + margin, outer = R + r;
  const double b = o.dot(u), disc = b * b - (o.squaredNorm() - outer * outer);
  if (disc <= 0.0) return false;
  const double sq = std::sqrt(disc);
  double lo = std::max(-b - sq, s_min), hi = std::min(-b + sq, s_max);
  if (u.z() != 0.0) {
    const double za = (-r - o.z()) / u.z(), zb = (r - o.z()) / u.z();
    lo = std::max(lo, std::min(za, zb));
    hi = std::min(hi, std::max(za, zb));
  } else if (std::abs(o.z()) > r) {
    return false;
  }
  if (!(lo < hi)) return false;
  const Vec3d a = o + lo * u, e = o + hi * u;
  const double hole2 = (R - r) * (R - r);  // the hole shrunk by the margin too
  if (a.x() * a.x() + a.y() * a.y() < hole2 && e.x() * e.x() + e.y() * e.y() < hole2) return false;
  *s0 = lo;
  *s1 = hi;
  return true;
}

/// Coefficients c[0..4] of f(q + s u) in s for the unit direction u:
/// f = g^2 - 4 R^2 (x^2 + y^2), g = |p|^2 + R^2 - r^2.
inline void torus_quartic(const Torus& s, const Vec3d& q, const Vec3d& u, double* c) {
  const double R = s.ring_radius, r = s.tube_radius;
  const double a = u.squaredNorm(), b1 = 2.0 * q.dot(u), c1 = q.squaredNorm() + R * R - r * r;
  const double k = 4.0 * R * R;
  const double e2 = u.x() * u.x() + u.y() * u.y(), e1 = 2.0 * (q.x() * u.x() + q.y() * u.y());
  const double e0 = q.x() * q.x() + q.y() * q.y();
  c[0] = c1 * c1 - k * e0;
  c[1] = 2.0 * b1 * c1 - k * e1;
  c[2] = b1 * b1 + 2.0 * a * c1 - k * e2;
  c[3] = 2.0 * a * b1;
  c[4] = a * a;
}
}  // namespace detail

/// The torus quartic f(p) = (|p|^2 + R^2 - r^2)^2 - 4 R^2 (x^2 + y^2) (< 0
/// inside the tube) along the ray, solved by bracketing (see
/// detail/polynomial_roots.hpp) on the piece of the ray inside the bounding
/// sphere and the slab |z| <= r. The ray origin is moved to the entry point
/// first so the quartic's coefficients stay of the torus's size (no
/// cancellation from a sensor metres away); roots are located to 1e-10 m.
inline bool intersect(const Torus& s, const Vec3d& o, const Vec3d& d, double t_min, double t_max, Hit* hit) {
  const double dn = d.norm();
  const Vec3d u = d / dn;  // unit direction; distance along it is dn * t
  double s0 = 0.0, s1 = 0.0;
  if (!detail::torus_segment(s, o, u, t_min * dn, t_max * dn, &s0, &s1)) return false;
  const Vec3d q = o + s0 * u;
  double c[5], roots[5];
  detail::torus_quartic(s, q, u, c);
  const int n = detail::polynomial_roots_in<4>(c, 0.0, s1 - s0, 1e-10, roots);
  for (int i = 0; i < n; ++i) {
    const Vec3d p = q + roots[i] * u;
    if (s.sweep_rad < 2.0 * kPi<double>) {
      double angle = std::atan2(p.y(), p.x());
      if (angle < 0.0) angle += 2.0 * kPi<double>;
      if (angle > s.sweep_rad) continue;
    }
    const double t = (s0 + roots[i]) / dn;
    if (!detail::in_range(t, t_min, t_max)) continue;
    // The normal points from the nearest centre-circle point to p.
    const double rho = std::sqrt(p.x() * p.x() + p.y() * p.y()), k = rho > 0.0 ? s.ring_radius / rho : 0.0;
    *hit = {t, Vec3d(p.x() - k * p.x(), p.y() - k * p.y(), p.z()).normalized()};
    return true;
  }
  return false;
}

/// Visits the shape held by the variant (once per call; the renderer calls
/// the typed overloads in its per-shape pixel loop instead).
inline bool intersect(const Shape& shape, const Vec3d& o, const Vec3d& d, double t_min, double t_max, Hit* hit) {
  return std::visit([&](const auto& s) { return intersect(s, o, d, t_min, t_max, hit); }, shape);
}

}  // namespace cpatch::sim
