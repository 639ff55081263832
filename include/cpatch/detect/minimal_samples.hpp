#pragma once
/// \file
/// Models from minimal samples, the hypotheses of RANSAC: a plane through 3
/// points, a circle through 3 points, a sphere through 4 points, a cylinder
/// through 2 points with their normals.
///
/// Every degeneracy test is scale-invariant (a ratio of lengths or a sine),
/// so small shapes are treated like large ones. (PCL 1.13's Circle3D model
/// compares an absolute cross product with a fixed epsilon and so rejects
/// most samples of circles under about 5 cm radius.)

#include <cmath>

#include <Eigen/LU>

#include "cpatch/core/types.hpp"
#include "cpatch/detect/shapes.hpp"

namespace cpatch {

/// Triangle shape quality 2 * area / (longest edge)^2, in [0, sqrt(3)/2]:
/// the height over the longest edge relative to that edge. Points along an
/// arc of angle theta score about theta / 8.
inline double triangle_quality(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  const double area2 = (b - a).cross(c - a).norm();
  const double longest = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
  return longest > 0 ? area2 / longest : 0.0;
}

/// The plane through a, b, c; false when the triangle quality is below `min_quality`.
inline bool plane_through(const Vec3d& a, const Vec3d& b, const Vec3d& c, Plane3d* out, double min_quality = 0.01) {
  if (!(triangle_quality(a, b, c) >= min_quality)) return false;
  const Vec3d n = (b - a).cross(c - a).normalized();
  *out = Plane3d{n, -n.dot(a)};
  return true;
}

/// The circle through a, b, c (its circumcircle); false when the triangle
/// quality is below `min_quality` (default: arcs shorter than about 25 deg).
/// The normal's sign is arbitrary.
inline bool circle_through(const Vec3d& a, const Vec3d& b, const Vec3d& c, Circle3d* out, double min_quality = 0.05) {
  if (!(triangle_quality(a, b, c) >= min_quality)) return false;
  const Vec3d u = b - a, v = c - a, w = u.cross(v);
  const double w2 = w.squaredNorm();
  const Vec3d offset = (u.squaredNorm() * v.cross(w) + v.squaredNorm() * w.cross(u)) / (2.0 * w2);
  *out = Circle3d{a + offset, w / std::sqrt(w2), offset.norm()};
  return true;
}

/// The sphere through p0..p3; false when the tetrahedron is flat: its volume
/// relative to the cube of its mean edge is below `min_quality`.
inline bool sphere_through(const Vec3d& p0, const Vec3d& p1, const Vec3d& p2, const Vec3d& p3, Sphere3d* out,
                           double min_quality = 0.01) {
  Mat3d a;
  a.row(0) = (p1 - p0).transpose();
  a.row(1) = (p2 - p0).transpose();
  a.row(2) = (p3 - p0).transpose();
  const double scale = (a.row(0).norm() + a.row(1).norm() + a.row(2).norm()) / 3.0;
  const double det = a.determinant();
  if (!(scale > 0) || !(std::abs(det) >= min_quality * scale * scale * scale)) return false;
  // |p - c|^2 = R^2 for all four: 2 (p_i - p_0) . c = |p_i|^2 - |p_0|^2.
  const Vec3d rhs(p1.squaredNorm() - p0.squaredNorm(), p2.squaredNorm() - p0.squaredNorm(),
                  p3.squaredNorm() - p0.squaredNorm());
  const Vec3d c = a.inverse() * (0.5 * rhs);
  *out = Sphere3d{c, (p0 - c).norm()};
  return true;
}

/// The cylinder whose surface holds p1 and p2 with unit normals n1 and n2:
/// axis along n1 x n2, centre where the two normal lines pass closest in
/// the plane across the axis. False when the normals are within
/// `min_angle_rad` of parallel or the normal lines do not meet (parallel in
/// that plane).
inline bool cylinder_through(const Vec3d& p1, const Vec3d& n1, const Vec3d& p2, const Vec3d& n2, Cylinder3d* out,
                             double min_angle_rad = 0.05) {
  const Vec3d axis_raw = n1.cross(n2);
  const double s = axis_raw.norm();
  if (!(s >= std::sin(min_angle_rad))) return false;
  const Vec3d axis = axis_raw / s;
  // Lines p1 + t n1 and p2 + k n2 projected across the axis: solve for t.
  const Vec3d m1 = n1 - n1.dot(axis) * axis, m2 = n2 - n2.dot(axis) * axis;
  const Vec3d d = (p2 - p1) - (p2 - p1).dot(axis) * axis;
  const Vec3d m2_perp = axis.cross(m2);
  const double den = m1.dot(m2_perp);
  if (std::abs(den) < 1e-12) return false;
  const double t = d.dot(m2_perp) / den;
  const Vec3d centre = p1 + t * m1;  // on the axis
  const Vec3d q1 = p1 - centre, q2 = p2 - centre;
  const double r1 = (q1 - q1.dot(axis) * axis).norm(), r2 = (q2 - q2.dot(axis) * axis).norm();
  *out = Cylinder3d{centre, axis, 0.5 * (r1 + r2)};
  return true;
}

}  // namespace cpatch
