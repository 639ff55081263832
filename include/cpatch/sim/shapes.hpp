#pragma once
/// \file
/// The simulator's primitive shapes, each in its own local frame (metres).
/// A closed set held in a std::variant so the renderer dispatches once per
/// shape and frame, never per pixel. All surfaces are two-sided (a ray hits
/// the inside of an open mug or a bowl as well as the outside).
///
/// | shape        | local geometry                                                       |
/// |--------------|----------------------------------------------------------------------|
/// | Rectangle    | plane z = 0, |x| <= half_x, |y| <= half_y (walls, floors)            |
/// | Box          | |x|, |y|, |z| <= half_extents (oriented by the part's pose)          |
/// | Sphere       | |p| = radius                                                         |
/// | Cylinder     | x^2 + y^2 = radius^2, |z| <= half_length, optional caps at z = +-h   |
/// | Disk         | plane z = 0, inner_radius <= sqrt(x^2 + y^2) <= radius (annulus)     |
/// | Torus        | (sqrt(x^2 + y^2) - ring_radius)^2 + z^2 = tube_radius^2, axis z,     |
/// |              | kept where atan2(y, x) in [0, sweep_rad] (2 pi: the whole ring)      |
/// | SphericalCap | |p| = radius and z <= cut_z (a bowl opening toward +z)               |

#include <algorithm>
#include <cmath>
#include <string>
#include <variant>

#include "cpatch/core/types.hpp"
#include "cpatch/sim/detail/field_error.hpp"

namespace cpatch::sim {

struct Rectangle {
  double half_x = 0.5;  ///< [m]
  double half_y = 0.5;  ///< [m]
};
struct Box {
  Vec3d half_extents = Vec3d::Constant(0.05);  ///< [m]
};
struct Sphere {
  double radius = 0.05;  ///< [m]
};
struct Cylinder {
  double radius = 0.05;       ///< [m]
  double half_length = 0.05;  ///< half the length along local z [m]
  bool cap_bottom = true;     ///< disk at z = -half_length
  bool cap_top = true;        ///< disk at z = +half_length
};
struct Disk {
  double radius = 0.05;        ///< [m]
  double inner_radius = 0.0;   ///< > 0 makes an annulus [m]
};
struct Torus {
  double ring_radius = 0.15;          ///< R: radius of the tube's centre circle [m]
  double tube_radius = 0.02;          ///< r: radius of the tube, r < R [m]
  double sweep_rad = 2.0 * kPi<double>;  ///< angular extent from local +x toward +y (pipe elbows, handles)
};
struct SphericalCap {
  double radius = 0.08;  ///< [m]
  double cut_z = 0.0;    ///< keep z <= cut_z, in (-radius, radius] [m]
};

using Shape = std::variant<Rectangle, Box, Sphere, Cylinder, Disk, Torus, SphericalCap>;

/// Axis-aligned bounds of a shape in its local frame.
struct LocalBounds {
  Vec3d lo = Vec3d::Zero();
  Vec3d hi = Vec3d::Zero();
};

namespace detail {
inline bool positive(double v) { return std::isfinite(v) && v > 0.0; }
}  // namespace detail

inline bool validate(const Rectangle& s, std::string* why) {
  if (!detail::positive(s.half_x)) return detail::field_error(why, "Rectangle", "half_x", s.half_x, "> 0");
  if (!detail::positive(s.half_y)) return detail::field_error(why, "Rectangle", "half_y", s.half_y, "> 0");
  return true;
}
inline bool validate(const Box& s, std::string* why) {
  for (int i = 0; i < 3; ++i) {
    if (!detail::positive(s.half_extents[i])) {
      static const char* kNames[] = {"half_extents.x", "half_extents.y", "half_extents.z"};
      return detail::field_error(why, "Box", kNames[i], s.half_extents[i], "> 0");
    }
  }
  return true;
}
inline bool validate(const Sphere& s, std::string* why) {
  if (!detail::positive(s.radius)) return detail::field_error(why, "Sphere", "radius", s.radius, "> 0");
  return true;
}
inline bool validate(const Cylinder& s, std::string* why) {
  if (!detail::positive(s.radius)) return detail::field_error(why, "Cylinder", "radius", s.radius, "> 0");
  if (!detail::positive(s.half_length)) return detail::field_error(why, "Cylinder", "half_length", s.half_length, "> 0");
  return true;
}
inline bool validate(const Disk& s, std::string* why) {
  if (!detail::positive(s.radius)) return detail::field_error(why, "Disk", "radius", s.radius, "> 0");
  if (!(std::isfinite(s.inner_radius) && s.inner_radius >= 0.0 && s.inner_radius < s.radius))
    return detail::field_error(why, "Disk", "inner_radius", s.inner_radius, "in [0, radius = " + detail::number(s.radius) + ")");
  return true;
}
inline bool validate(const Torus& s, std::string* why) {
  if (!detail::positive(s.ring_radius)) return detail::field_error(why, "Torus", "ring_radius", s.ring_radius, "> 0");
  if (!(detail::positive(s.tube_radius) && s.tube_radius < s.ring_radius))
    return detail::field_error(why, "Torus", "tube_radius", s.tube_radius,
                               "in (0, ring_radius = " + detail::number(s.ring_radius) + ")");
  if (!(detail::positive(s.sweep_rad) && s.sweep_rad <= 2.0 * kPi<double> + 1e-12))
    return detail::field_error(why, "Torus", "sweep_rad", s.sweep_rad, "in (0, 2 pi]");
  return true;
}
inline bool validate(const SphericalCap& s, std::string* why) {
  if (!detail::positive(s.radius)) return detail::field_error(why, "SphericalCap", "radius", s.radius, "> 0");
  if (!(std::isfinite(s.cut_z) && s.cut_z > -s.radius && s.cut_z <= s.radius))
    return detail::field_error(why, "SphericalCap", "cut_z", s.cut_z,
                               "in (-radius, radius] with radius = " + detail::number(s.radius));
  return true;
}
/// False (reason in `why`, naming the shape and field) for a degenerate shape.
inline bool validate(const Shape& shape, std::string* why = nullptr) {
  return std::visit([&](const auto& s) { return validate(s, why); }, shape);
}

inline LocalBounds local_bounds(const Rectangle& s) { return {{-s.half_x, -s.half_y, 0.0}, {s.half_x, s.half_y, 0.0}}; }
inline LocalBounds local_bounds(const Box& s) { return {-s.half_extents, s.half_extents}; }
inline LocalBounds local_bounds(const Sphere& s) { return {Vec3d::Constant(-s.radius), Vec3d::Constant(s.radius)}; }
inline LocalBounds local_bounds(const Cylinder& s) {
  return {{-s.radius, -s.radius, -s.half_length}, {s.radius, s.radius, s.half_length}};
}
inline LocalBounds local_bounds(const Disk& s) { return {{-s.radius, -s.radius, 0.0}, {s.radius, s.radius, 0.0}}; }
inline LocalBounds local_bounds(const Torus& s) {
  const double e = s.ring_radius + s.tube_radius;
  return {{-e, -e, -s.tube_radius}, {e, e, s.tube_radius}};
}
inline LocalBounds local_bounds(const SphericalCap& s) {
  const double z = std::min(s.cut_z, s.radius);
  // Below the equator the rim circle is the widest part.
  const double xy = z >= 0.0 ? s.radius : std::sqrt(std::max(0.0, s.radius * s.radius - z * z));
  return {{-xy, -xy, -s.radius}, {xy, xy, z}};
}
inline LocalBounds local_bounds(const Shape& shape) {
  return std::visit([](const auto& s) { return local_bounds(s); }, shape);
}

inline const char* shape_name(const Shape& shape) {
  static const char* kNames[] = {"rectangle", "box", "sphere", "cylinder", "disk", "torus", "spherical_cap"};
  return kNames[shape.index()];
}

}  // namespace cpatch::sim
