#pragma once
/// \file
/// Step 10 as a refinement stage: keep the patches whose z axis points at the
/// sensor and whose y axis points at the object centre, each within an
/// angle (25 degrees in the paper): the hand then faces the object along the
/// line of sight and its fingers point to the centre of the valve.
///
/// - z test: the angle between the patch normal (its z axis) and the
///   direction the hand comes from (RefineContext::approach: toward the
///   viewpoint, or along the object's axis) must be at most max_z_angle_deg
///   (phi_z): the palm meets the surface face-on;
/// - y test: the angle between the grasp frame's y axis (the patch's, under
///   the paper's approach) and the vector from the patch centre to the
///   object centre (CentreDirection: in the object's plane by default, or
///   the direct vector) at most max_y_angle_deg (phi_y).
/// Run it after GraspFrameStage, which puts z toward the sensor and y toward
/// the centre as far as the patch's symmetries allow.
///
/// Along the object's axis (Approach::kAlongObjectAxis, with an axis) the
/// grasp frame is built from the axis and the centre, so both tests above
/// would hold by construction, and a patch normal judged against the axis
/// drops most of a ring seen from 60 degrees (its visible side faces the
/// sensor, not the axis). What must hold instead is that the patch runs
/// along the ring, i.e. lies in the plane through the axis and the patch
/// (the ring's cross-section) the way a torus's surface does there:
/// - z test: the patch normal's angle out of that plane, asin |n . t| with
///   t the ring's tangent (axis x direction to the centre), at most phi_z;
/// - y test: the same for the patch's y axis (its tighter principal
///   direction, across the tube), at most phi_y. A patch on a spoke, whose
///   tight direction runs around the ring, fails it. A patch with no
///   tighter direction (kx == ky: a plane, as most patches are beyond 2 m
///   where the depth noise hides a tube's curvature) skips it: its y axis
///   is an accident of its points. The ring test below still judges it.
/// - ring test, when the object has a radius: the tube under the patch
///   (tube_under_patch()) must lie on the object's ring, its centre line
///   within max_ring_offset tube radii of the ring's centre circle, plus
///   max_ring_offset_sigmas standard deviations of the sensor's noise along
///   the patch normal when the context has a sensor model (kOffRing, value
///   and limit in tube radii). Far from the sensor a flat patch on a spoke
///   or the hub passes both angle tests; it fails this one. The noise term
///   is there because a patch's depth follows its seed's: the r-ball around
///   a seed point that came out 2 cm too near keeps mostly the points that
///   came out near too (depth noise is about 2 cm at 2.7 m).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "cpatch/refine/candidate.hpp"
#include "cpatch/refine/refine_context.hpp"
#include "cpatch/refine/tube_under_patch.hpp"

namespace cpatch {

struct OrientationStageOptions {
  double max_z_angle_deg = 25.0;  ///< phi_z, in [0, 180]
  double max_y_angle_deg = 25.0;  ///< phi_y, in [0, 180]
  CentreDirection centre_direction = CentreDirection::kInPlane;
  /// Along the axis: the largest distance of the tube under the patch from
  /// the object's ring [tube radii], in [0, 100].
  double max_ring_offset = 1.0;
  /// ... plus this many standard deviations of the sensor's noise along the
  /// patch normal (RefineContext::sensor), in [0, 100].
  double max_ring_offset_sigmas = 1.0;

  bool validate(std::string* why = nullptr) const {
    auto fail = [&](const char* field, double v, const char* expected) {
      if (why) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "OrientationStageOptions.%s = %g, expected %s", field, v, expected);
        *why = buf;
      }
      return false;
    };
    if (!(max_z_angle_deg >= 0 && max_z_angle_deg <= 180)) return fail("max_z_angle_deg", max_z_angle_deg, "in [0, 180]");
    if (!(max_y_angle_deg >= 0 && max_y_angle_deg <= 180)) return fail("max_y_angle_deg", max_y_angle_deg, "in [0, 180]");
    const int d = static_cast<int>(centre_direction);
    if (d < 0 || d > 1) return fail("centre_direction", d, "in_plane or direct");
    if (!(max_ring_offset >= 0 && max_ring_offset <= 100)) return fail("max_ring_offset", max_ring_offset, "in [0, 100]");
    if (!(max_ring_offset_sigmas >= 0 && max_ring_offset_sigmas <= 100))
      return fail("max_ring_offset_sigmas", max_ring_offset_sigmas, "in [0, 100]");
    return true;
  }
  template <typename V>
  void visit_fields(V& v) {
    v("max_z_angle_deg", max_z_angle_deg);
    v("max_y_angle_deg", max_y_angle_deg);
    v("centre_direction", centre_direction, kCentreDirectionNames);
    v("max_ring_offset", max_ring_offset);
    v("max_ring_offset_sigmas", max_ring_offset_sigmas);
  }
};

struct OrientationStage {
  OrientationStageOptions options;

  const char* name() const { return "orientation"; }
  bool validate(std::string* why) const { return options.validate(why); }

  template <typename S>
  void apply(CandidateSet<S>& set, const RefineContext<S>& context) const {
    if (context.approach == Approach::kAlongObjectAxis && context.object.axis) {
      apply_along_axis(set, context);
      return;
    }
    const double to_deg = 180.0 / kPi<double>;
    set.for_each_kept([&](Candidate<S>& c) {
      const Vec3<S> approach = approach_direction(context, c.patch.center());
      const double z_angle = to_deg * double(angle_between<S>(c.patch.normal(), approach));
      if (!(z_angle <= options.max_z_angle_deg)) {
        set.drop(c, DropReason::kNormalAngle, z_angle);
        return;
      }
      const Vec3<S> d = vector_to_centre(context.object, c.patch.center(), options.centre_direction);
      if (!(d.norm() > S(1e-6))) {
        set.drop(c, DropReason::kNoCentreDirection, double(d.norm()));
        return;
      }
      const double y_angle = to_deg * double(angle_between<S>(c.T_sensor_grasp.rotation.col(1), d));
      if (!(y_angle <= options.max_y_angle_deg)) set.drop(c, DropReason::kCentreAngle, y_angle);
    });
  }

 private:
  template <typename S>
  void apply_along_axis(CandidateSet<S>& set, const RefineContext<S>& context) const {
    const double to_deg = 180.0 / kPi<double>;
    const Vec3<S> axis = context.object.axis->normalized();
    // The angle [deg] of unit vector v out of the plane with unit normal t.
    auto out_of_plane = [&](const Vec3<S>& v, const Vec3<S>& t) {
      return to_deg * std::asin(std::min(1.0, std::abs(double(v.dot(t)))));
    };
    set.for_each_kept([&](Candidate<S>& c) {
      const Vec3<S> d = vector_to_centre(context.object, c.patch.center(), options.centre_direction);
      const Vec3<S> t = axis.cross(d);
      if (!(t.norm() > S(1e-6))) {
        set.drop(c, DropReason::kNoCentreDirection, double(t.norm()));
        return;
      }
      const Vec3<S> tangent = t.normalized();
      const double z_angle = out_of_plane(c.patch.normal(), tangent);
      if (!(z_angle <= options.max_z_angle_deg)) {
        set.drop(c, DropReason::kNormalAngle, z_angle);
        return;
      }
      const bool has_direction = c.patch.surface().kx() != c.patch.surface().ky();
      const double y_angle = has_direction ? out_of_plane(c.patch.pose().rotation.col(1), tangent) : 0.0;
      if (!(y_angle <= options.max_y_angle_deg)) {
        set.drop(c, DropReason::kCentreAngle, y_angle);
        return;
      }
      if (!context.object.radius) return;
      const std::optional<TubeUnderPatch<S>> tube = tube_under_patch(c.patch, context.object);
      if (!tube) return;
      const Vec3<S> from_centre = tube->centre - context.object.centre;
      const S along = axis.dot(from_centre);
      const S across = (from_centre - along * axis).norm() - *context.object.radius;
      const double offset = double(std::hypot(along, across) / tube->radius);
      const double limit =
          options.max_ring_offset + options.max_ring_offset_sigmas * noise_along_normal(context, c.patch) / double(tube->radius);
      if (!(offset <= limit)) set.drop(c, DropReason::kOffRing, offset);
    });
  }
};

}  // namespace cpatch
