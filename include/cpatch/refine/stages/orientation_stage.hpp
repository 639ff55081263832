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

#include <cmath>
#include <cstdio>
#include <string>

#include "cpatch/refine/candidate.hpp"
#include "cpatch/refine/refine_context.hpp"

namespace cpatch {

struct OrientationStageOptions {
  double max_z_angle_deg = 25.0;  ///< phi_z, in [0, 180]
  double max_y_angle_deg = 25.0;  ///< phi_y, in [0, 180]
  CentreDirection centre_direction = CentreDirection::kInPlane;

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
    return true;
  }
  template <typename V>
  void visit_fields(V& v) {
    v("max_z_angle_deg", max_z_angle_deg);
    v("max_y_angle_deg", max_y_angle_deg);
    v("centre_direction", centre_direction, kCentreDirectionNames);
  }
};

struct OrientationStage {
  OrientationStageOptions options;

  const char* name() const { return "orientation"; }
  bool validate(std::string* why) const { return options.validate(why); }

  template <typename S>
  void apply(CandidateSet<S>& set, const RefineContext<S>& context) const {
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
};

}  // namespace cpatch
