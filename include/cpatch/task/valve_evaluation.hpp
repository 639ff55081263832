#pragma once
/// \file
/// A valve task result against simulated ground truth: which detection is
/// which true valve, the detection's and the refinement's errors, and the
/// experiment's success criteria for a grasp (standard and strict).
///
/// Success criteria (the ring: centre circle of radius R, tube radius a):
/// - standard: the grasp position within a + 1 cm of the centre circle; the
///   hand y axis within 20 deg of the in-plane direction to the valve centre;
///   the hand z axis within 30 deg of the valve normal;
/// - strict: the grasp point within 1 cm of the ring's surface; its radial
///   (in-plane) distance from the centre within 0.6 a + 5 mm of R; y and z
///   within 15 deg.

#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "cpatch/refine/object_model.hpp"
#include "cpatch/sim/ground_truth.hpp"
#include "cpatch/task/valve_task.hpp"

namespace cpatch {

struct GraspCheck {
  double ring_distance_m = std::numeric_limits<double>::quiet_NaN();     ///< to the centre circle
  double surface_distance_m = std::numeric_limits<double>::quiet_NaN();  ///< |ring distance - a|
  double radial_error_m = std::numeric_limits<double>::quiet_NaN();      ///< in-plane distance - R
  double y_angle_deg = std::numeric_limits<double>::quiet_NaN();
  double z_angle_deg = std::numeric_limits<double>::quiet_NaN();
  bool standard = false;
  bool strict = false;
};

/// The grasp `T_sensor_hand` judged against true valve `v`.
inline GraspCheck check_grasp(const RigidTransformd& T_sensor_hand, const sim::ValveTruth& v) {
  constexpr double kDeg = 180.0 / kPi<double>;
  GraspCheck c;
  const Vec3d p = T_sensor_hand.translation;
  const Vec3d d = p - v.centre_sensor;
  const double h = v.normal_sensor.dot(d);
  const Vec3d in_plane = d - h * v.normal_sensor;
  const double rho = in_plane.norm();
  c.ring_distance_m = std::hypot(rho - v.ring_radius_m, h);
  c.surface_distance_m = std::abs(c.ring_distance_m - v.tube_radius_m);
  c.radial_error_m = rho - v.ring_radius_m;
  const Mat3d& R = T_sensor_hand.rotation;
  c.y_angle_deg = rho > 0 ? kDeg * angle_between<double>(R.col(1), Vec3d(-in_plane)) : 180.0;
  c.z_angle_deg = kDeg * angle_between<double>(R.col(2), v.normal_sensor);
  const double a = v.tube_radius_m;
  c.standard = c.ring_distance_m <= a + 0.01 && c.y_angle_deg <= 20.0 && c.z_angle_deg <= 30.0;
  c.strict = c.surface_distance_m <= 0.01 && std::abs(c.radial_error_m) <= 0.6 * a + 0.005 && c.y_angle_deg <= 15.0 &&
             c.z_angle_deg <= 15.0;
  return c;
}

struct ValveMatch {
  int detection = -1;  ///< index into ValveTaskResult::valves, -1 when the valve was missed
  double centre_error_m = std::numeric_limits<double>::quiet_NaN();
  double normal_error_deg = std::numeric_limits<double>::quiet_NaN();
  double radius_error_m = std::numeric_limits<double>::quiet_NaN();          ///< detected R - true R
  std::optional<double> refined_radius_error_m;                              ///< Step 14's R - true R
  std::optional<GraspCheck> grasp;               ///< when the matched valve has a grasp
};

/// For each true valve, the detection whose centre is nearest, if within
/// the valve's outer radius.
inline std::vector<ValveMatch> match_valves(const ValveTaskResult& result, const std::vector<sim::ValveTruth>& truth) {
  constexpr double kDeg = 180.0 / kPi<double>;
  std::vector<ValveMatch> out(truth.size());
  for (std::size_t t = 0; t < truth.size(); ++t) {
    const sim::ValveTruth& v = truth[t];
    double best = v.outer_radius_m;
    for (std::size_t k = 0; k < result.valves.size(); ++k) {
      const double e = (result.valves[k].detection.ring.centre - v.centre_sensor).norm();
      if (e <= best) {
        best = e;
        out[t].detection = static_cast<int>(k);
      }
    }
    if (out[t].detection < 0) continue;
    const ValveTaskValve& d = result.valves[static_cast<std::size_t>(out[t].detection)];
    out[t].centre_error_m = best;
    out[t].normal_error_deg = kDeg * angle_between<double>(d.detection.ring.normal, v.normal_sensor);
    out[t].radius_error_m = d.detection.ring.radius - v.ring_radius_m;
    if (d.refined_radius) out[t].refined_radius_error_m = *d.refined_radius - v.ring_radius_m;
    if (d.grasp.found()) out[t].grasp = check_grasp(d.grasp.T_sensor_hand, v);
  }
  return out;
}

}  // namespace cpatch
