#pragma once
/// \file
/// The tube under a patch: where a patch on a ring, rim or handle puts the
/// centre of the cross-section the hand closes on. GraspFrameStage uses it
/// to put the palm on the tube's front, ObjectUpdateStage (kTubeAxis) to
/// measure a ring's radius wherever around the tube the patch's points fell.
///
/// The patch centre p lies on the tube's surface and the normal n (facing
/// the sensor) points out of it, so the tube's centre line passes through
/// p - rho n for a tube of radius rho. rho is, in order:
/// 1. the object's tube_radius, when the detector measured it: one estimate
///    from the whole ring is steadier than one patch's curvature, and far
///    from the sensor (depth noise of 2-3 cm at 3 m) a patch cannot tell a
///    2 cm tube from a plane at all;
/// 2. the patch's own tighter curvature: the centre is p + n / ky (ky < 0
///    for a tube bulging toward n), when the patch bends measurably, i.e.
///    1 / |ky| is under ten times the patch's in-plane distance from the
///    object centre.
/// Otherwise there is no tube to speak of (std::nullopt).

#include <cmath>
#include <optional>

#include "cpatch/core/patch.hpp"
#include "cpatch/refine/object_model.hpp"

namespace cpatch {

template <typename S>
struct TubeUnderPatch {
  Vec3<S> centre;  ///< a point of the tube's centre line [m]
  S radius;        ///< the tube radius used [m]
};

template <typename S>
std::optional<TubeUnderPatch<S>> tube_under_patch(const Patch<S>& patch, const ObjectModel<S>& object) {
  const Vec3<S> p = patch.center(), n = patch.normal();
  if (object.tube_radius) return TubeUnderPatch<S>{Vec3<S>(p - *object.tube_radius * n), *object.tube_radius};
  const S ky = patch.surface().ky();
  const S reach = vector_to_centre(object, p, CentreDirection::kInPlane).norm();
  if (!(std::abs(ky) * S(10) * reach > S(1))) return std::nullopt;
  return TubeUnderPatch<S>{Vec3<S>(p + n / ky), S(1) / std::abs(ky)};
}

}  // namespace cpatch
