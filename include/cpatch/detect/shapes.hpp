#pragma once
/// \file
/// The geometric models the detectors fit, as typed values in the sensor
/// frame (never positional coefficient vectors): Plane3, Sphere3, Circle3,
/// Cylinder3. Each has `distance(p)`, the unsigned Euclidean distance from a
/// point to the surface or curve, which is what RANSAC thresholds.

#include <cmath>

#include "cpatch/core/types.hpp"

namespace cpatch {

/// The plane {p : normal . p + offset = 0}, unit normal.
template <typename S>
struct Plane3 {
  Vec3<S> normal = Vec3<S>::UnitZ();
  S offset = S(0);  ///< [m]

  S signed_distance(const Vec3<S>& p) const { return normal.dot(p) + offset; }
  S distance(const Vec3<S>& p) const { return std::abs(signed_distance(p)); }
  /// The same plane with the normal flipped, if needed, to point toward `viewpoint`.
  Plane3 facing(const Vec3<S>& viewpoint) const {
    return signed_distance(viewpoint) >= S(0) ? *this : Plane3{-normal, -offset};
  }
  template <typename T>
  Plane3<T> cast() const {
    return {normal.template cast<T>(), T(offset)};
  }
};

template <typename S>
struct Sphere3 {
  Vec3<S> centre = Vec3<S>::Zero();  ///< [m]
  S radius = S(0);                   ///< [m]

  S distance(const Vec3<S>& p) const { return std::abs((p - centre).norm() - radius); }
};

/// A circle in 3D: centre, unit normal of its plane and radius. The detectors
/// orient the normal toward the sensor.
template <typename S>
struct Circle3 {
  Vec3<S> centre = Vec3<S>::Zero();  ///< [m]
  Vec3<S> normal = Vec3<S>::UnitZ();
  S radius = S(0);  ///< [m]

  /// Height of p above the circle's plane (along the normal) [m].
  S height(const Vec3<S>& p) const { return normal.dot(p - centre); }
  /// Distance of p's projection onto the circle's plane from the centre [m].
  S planar_radius(const Vec3<S>& p) const {
    const Vec3<S> d = p - centre;
    return (d - normal.dot(d) * normal).norm();
  }
  /// Distance from p to the nearest point of the circle (the curve) [m].
  S distance(const Vec3<S>& p) const {
    const Vec3<S> d = p - centre;
    const S h = normal.dot(d);
    const S rho = std::sqrt(std::max(S(0), d.squaredNorm() - h * h));
    return std::hypot(h, rho - radius);
  }
  template <typename T>
  Circle3<T> cast() const {
    return {centre.template cast<T>(), normal.template cast<T>(), T(radius)};
  }
};

/// An infinite circular cylinder: a point on the axis, unit axis direction, radius.
template <typename S>
struct Cylinder3 {
  Vec3<S> point = Vec3<S>::Zero();  ///< on the axis [m]
  Vec3<S> axis = Vec3<S>::UnitZ();
  S radius = S(0);  ///< [m]

  S axis_distance(const Vec3<S>& p) const { return (p - point).cross(axis).norm(); }
  S distance(const Vec3<S>& p) const { return std::abs(axis_distance(p) - radius); }
};

using Plane3d = Plane3<double>;
using Sphere3d = Sphere3<double>;
using Circle3d = Circle3<double>;
using Cylinder3d = Cylinder3<double>;

}  // namespace cpatch
