#pragma once
/// \file
/// Step 8 as a refinement stage: re-express each patch in the grasp frame,
/// z toward the sensor and y toward the object centre, so that the patch
/// frame can be the hand frame (z out of the back of the hand, y from the
/// wrist toward the fingertips).
///
/// Only the symmetries of the patch are used, so the patch stays exactly the
/// same surface and keeps |kx| <= |ky| (x the gentler principal direction,
/// y the tighter one):
/// 1. a half turn about local x when z points away from the viewpoint
///    (Patch::facing): y and z reverse, every curvature changes sign;
/// 2. a half turn about local z when y points away from the centre (x and y
///    reverse; curvatures unchanged);
/// 3. when the patch is rotationally symmetric (kx == ky and a circle bound:
///    planes, circular paraboloids, spheres), a turn about z that points y
///    exactly at the centre (align_symmetric).
/// A general patch therefore ends with y along its tighter principal
/// direction, within 90 degrees of the centre, not exactly at it: the fingers
/// close across the direction the surface bends most, which is what lets
/// them wrap a valve ring. Step 10 (OrientationStage) then drops the patches
/// whose y is too far from the centre, e.g. on a spoke, whose tight
/// direction runs around the ring. A quarter turn would point y closer to
/// the centre there but would put the fingers along the spoke; it is never
/// applied.
///
/// The direction to the centre is projected onto the patch's tangent plane;
/// a patch where that projection vanishes (its normal points at the centre,
/// or it sits on the centre) is dropped with kNoCentreDirection.
///
/// The grasp frame (Candidate::T_sensor_grasp, copied to T_sensor_hand)
/// follows RefineContext::approach:
/// - kFromViewpoint (the paper): the re-expressed patch pose itself;
/// - kAlongObjectAxis: origin at the patch centre (where the palm goes),
///   z along the object's axis, y the direction to the centre made
///   perpendicular to z. For a valve this is the face-on hand a turn needs;
///   the patch's own normal on a tube depends on where around the tube its
///   points happened to fall (tens of degrees), the detected axis does not.
///
/// Where the palm goes (GraspOrigin, the frame's origin):
/// - kPatchCentre: the patch centre, as in the paper;
/// - kTubeFront: the front of the tube under the patch (tube_under_patch():
///   its centre line plus its radius along the approach direction), the
///   line a palm coming along the approach touches first. A patch centre
///   lies wherever around the tube the patch's points fell: seen from 60
///   degrees off a valve's axis that is the tube's side, most of a tube
///   radius off the line the hand should sit on. A patch with no tube under
///   it (no tube radius known and a flat patch) keeps its centre.
/// - kRingFront: the same line taken from the object model instead of the
///   patch: the front of the object's ring (centre, axis, radius and tube
///   radius, e.g. Method I's torus fit) at the patch's angle around the
///   axis. The patch then decides where around the ring and whether (Steps
///   9-13), the model where exactly. A ring fitted to the whole valve (500
///   to 7000 points) places that line more precisely than one patch does
///   (30 to 300 points), the more so far from the sensor: at 2.5 m a tube of
///   2 cm radius is under the depth noise of a single patch. Without a ring
///   model (radius, axis and tube radius) it falls back to kTubeFront.

#include <cmath>
#include <optional>
#include <string>

#include "cpatch/refine/candidate.hpp"
#include "cpatch/refine/refine_context.hpp"
#include "cpatch/refine/tube_under_patch.hpp"

namespace cpatch {

enum class GraspOrigin : int { kPatchCentre = 0, kTubeFront = 1, kRingFront = 2 };
inline constexpr const char* kGraspOriginNames[] = {"patch_centre", "tube_front", "ring_front"};

struct GraspFrameStageOptions {
  /// How the direction to the centre is measured (object_model.hpp).
  CentreDirection centre_direction = CentreDirection::kInPlane;
  /// Turn rotationally symmetric patches so that y points exactly at the centre.
  bool align_symmetric = true;
  /// Where the grasp frame's origin (the palm) goes.
  GraspOrigin origin = GraspOrigin::kPatchCentre;

  bool validate(std::string* why = nullptr) const {
    if (static_cast<int>(centre_direction) < 0 || static_cast<int>(centre_direction) > 1) {
      if (why) *why = "GraspFrameStageOptions.centre_direction = " + std::to_string(int(centre_direction)) +
                      ", expected in_plane or direct";
      return false;
    }
    if (static_cast<int>(origin) < 0 || static_cast<int>(origin) > 2) {
      if (why) *why = "GraspFrameStageOptions.origin = " + std::to_string(int(origin)) +
                      ", expected patch_centre, tube_front or ring_front";
      return false;
    }
    return true;
  }
  template <typename V>
  void visit_fields(V& v) {
    v("centre_direction", centre_direction, kCentreDirectionNames);
    v("align_symmetric", align_symmetric);
    v("origin", origin, kGraspOriginNames);
  }
};

namespace detail {

/// The same patch in a frame turned half a turn about local z (x, y -> -x, -y).
template <typename S>
Patch<S> half_turn_about_z(const Patch<S>& p) {
  const Mat3<S>& R = p.pose().rotation;
  Mat3<S> R2;
  R2 << -R.col(0), -R.col(1), R.col(2);
  Bound<S> b = p.bound();
  if (b.type() == BoundType::kConvexQuad) {  // vertices v -> -v: the diagonals swap ends
    const auto& q = b.params();
    b = Bound<S>::convex_quad(q[2], q[3], q[0], q[1], q[4]);
  }
  return Patch<S>(p.surface(), b, {R2, p.center()});
}

template <typename S>
bool rotationally_symmetric(const Patch<S>& p) {
  return p.surface().kx() == p.surface().ky() && p.bound().type() == BoundType::kCircle;
}

/// Precondition: rotationally_symmetric(p), y_dir a unit vector in the tangent plane.
template <typename S>
Patch<S> with_y_along(const Patch<S>& p, const Vec3<S>& y_dir) {
  const Vec3<S> z = p.normal();
  Mat3<S> R;
  R << y_dir.cross(z), y_dir, z;
  return Patch<S>(p.surface(), p.bound(), {R, p.center()});
}

}  // namespace detail

struct GraspFrameStage {
  GraspFrameStageOptions options;

  /// The kAlongObjectAxis frame at `origin`; false when the centre lies on
  /// the approach line through it.
  template <typename S>
  bool axis_aligned_frame(const RefineContext<S>& context, Vec3<S> origin, RigidTransform<S>* T) const {
    const Vec3<S> z = approach_direction(context, origin);
    Vec3<S> y = vector_to_centre(context.object, origin, options.centre_direction);
    y -= z.dot(y) * z;
    const S n = y.norm();
    if (!(n > S(1e-6))) return false;
    y /= n;
    T->rotation << y.cross(z), y, z;
    T->translation = origin;
    return true;
  }

  /// Where the palm goes for patch `p` (options.origin).
  template <typename S>
  Vec3<S> origin_for(const Patch<S>& p, const RefineContext<S>& context) const {
    const ObjectModel<S>& object = context.object;
    if (options.origin == GraspOrigin::kRingFront && object.axis && object.radius && object.tube_radius) {
      const Vec3<S> out = -vector_to_centre(object, p.center(), CentreDirection::kInPlane);
      const S n = out.norm();
      if (n > S(1e-9)) {
        const Vec3<S> on_circle = object.centre + *object.radius / n * out;
        return on_circle + *object.tube_radius * approach_direction(context, on_circle);
      }
    }
    if (options.origin != GraspOrigin::kPatchCentre) {
      if (const std::optional<TubeUnderPatch<S>> tube = tube_under_patch(p, object))
        return tube->centre + tube->radius * approach_direction(context, tube->centre);
    }
    return p.center();
  }

  const char* name() const { return "grasp_frame"; }
  bool validate(std::string* why) const { return options.validate(why); }

  template <typename S>
  void apply(CandidateSet<S>& set, const RefineContext<S>& context) const {
    set.for_each_kept([&](Candidate<S>& c) {
      Patch<S> p = c.patch.facing(context.viewpoint);
      const Vec3<S> z = p.normal();
      Vec3<S> d = vector_to_centre(context.object, p.center(), options.centre_direction);
      d -= z.dot(d) * z;  // into the tangent plane
      const S n = d.norm();
      if (!(n > S(1e-6))) {
        set.drop(c, DropReason::kNoCentreDirection, double(n));
        return;
      }
      if (options.align_symmetric && detail::rotationally_symmetric(p)) {
        p = detail::with_y_along(p, Vec3<S>(d / n));
      } else if (p.pose().rotation.col(1).dot(d) < S(0)) {
        p = detail::half_turn_about_z(p);
      }
      RigidTransform<S> grasp = p.pose();
      grasp.translation = origin_for(p, context);
      if (context.approach == Approach::kAlongObjectAxis && !axis_aligned_frame(context, grasp.translation, &grasp)) {
        set.drop(c, DropReason::kNoCentreDirection, 0.0);
        return;
      }
      c.patch = p;
      c.T_sensor_grasp = grasp;
      c.T_sensor_hand = grasp;
    });
  }
};

}  // namespace cpatch
