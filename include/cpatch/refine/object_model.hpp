#pragma once
/// \file
/// What the refinement knows about the object being grasped: a small,
/// task-neutral aggregate, so that refinement does not depend on which
/// detector produced it. A valve detector (Method I: a RANSAC circle) fills
/// centre, axis and radius; a template or plane detector may give only a
/// centre and an axis.
///
/// Frames: sensor frame throughout. The axis is signed toward the sensor
/// (n . (viewpoint - centre) > 0), the convention of sim::ValveTruth and of
/// the detectors; the refinement's turn angle is right-handed about it, so a
/// negative angle turns clockwise as the sensor sees the object.

#include <cmath>
#include <optional>
#include <string>

#include "cpatch/core/types.hpp"

namespace cpatch {

template <typename S>
struct ObjectModel {
  Vec3<S> centre = Vec3<S>::Zero();  ///< object centre (valve: the ring's centre) [m]
  std::optional<Vec3<S>> axis;       ///< unit symmetry / turning axis toward the sensor, if known
  std::optional<S> radius;           ///< characteristic radius (valve: the grasp circle) [m], if known
  /// Radius of the cross-section the hand closes on (valve: the ring's
  /// tube; a handle's bar) [m], if known.
  std::optional<S> tube_radius;

  /// A circular object (a valve wheel) from a fitted circle.
  static ObjectModel circle(const Vec3<S>& centre, const Vec3<S>& normal, S radius) {
    return {centre, normal, radius, std::nullopt};
  }
  /// A ring (a valve wheel's torus) from its centre circle and tube radius.
  static ObjectModel ring(const Vec3<S>& centre, const Vec3<S>& normal, S radius, S tube_radius) {
    return {centre, normal, radius, tube_radius};
  }

  /// False (reason in `why`, naming the field) unless the centre is finite,
  /// the axis (when given) has unit length to within 1e-3 and the radius
  /// and tube radius (when given) are finite and > 0.
  bool validate(std::string* why = nullptr) const {
    auto fail = [&](const std::string& m) {
      if (why) *why = "ObjectModel." + m;
      return false;
    };
    if (!centre.allFinite()) return fail("centre must be finite");
    if (axis) {
      const S n = axis->norm();
      if (!(std::abs(n - S(1)) <= S(1e-3))) return fail("axis has length " + std::to_string(n) + ", expected 1");
    }
    if (radius && !(std::isfinite(*radius) && *radius > S(0)))
      return fail("radius = " + std::to_string(*radius) + ", expected finite and > 0");
    if (tube_radius && !(std::isfinite(*tube_radius) && *tube_radius > S(0)))
      return fail("tube_radius = " + std::to_string(*tube_radius) + ", expected finite and > 0");
    return true;
  }

  template <typename T>
  ObjectModel<T> cast() const {
    ObjectModel<T> o;
    o.centre = centre.template cast<T>();
    if (axis) o.axis = Vec3<T>(axis->template cast<T>());
    if (radius) o.radius = static_cast<T>(*radius);
    if (tube_radius) o.tube_radius = static_cast<T>(*tube_radius);
    return o;
  }
};

/// How "the direction from a patch to the object centre" is measured.
enum class CentreDirection : int {
  /// Projected onto the plane through the centre perpendicular to the axis
  /// (when the object has one; otherwise as kDirect). A patch on the front of
  /// a valve ring sits a tube radius in front of the ring plane, which tilts
  /// the direct vector by atan(r / R) (about 9 degrees for a 2 cm tube on a
  /// 12 cm ring); the hand's fingers should point along the ring plane.
  kInPlane = 0,
  /// The vector from the patch centre to the object centre, as the paper's
  /// Step 10 words it.
  kDirect = 1,
};

/// Names of CentreDirection values, in order (for options set by name).
inline constexpr const char* kCentreDirectionNames[] = {"in_plane", "direct"};

inline const char* to_string(CentreDirection d) { return d == CentreDirection::kInPlane ? "in_plane" : "direct"; }

/// The vector from `p` to the object centre under `mode` (not normalised;
/// zero when p is at the centre, or on the axis for kInPlane).
template <typename S>
Vec3<S> vector_to_centre(const ObjectModel<S>& object, const Vec3<S>& p, CentreDirection mode) {
  Vec3<S> d = object.centre - p;
  if (mode == CentreDirection::kInPlane && object.axis) d -= object.axis->dot(d) * *object.axis;
  return d;
}

/// The angle between two vectors [rad], accurate near 0 and pi; 0 when
/// either is zero.
template <typename S>
S angle_between(const Vec3<S>& a, const Vec3<S>& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace cpatch
