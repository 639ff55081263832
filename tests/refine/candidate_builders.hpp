#pragma once
// Hand-built refinement candidates for the stage and pipeline tests: patches
// placed on a valve ring in front of the sensor, with chosen frames,
// curvatures and validation numbers.

#include <cmath>

#include <Eigen/Geometry>

#include "cpatch/refine/candidate.hpp"
#include "cpatch/refine/refine_context.hpp"

namespace cpatch::testing {

/// A valve 1 m in front of the sensor, axis toward the sensor, R = 0.12 m.
inline ObjectModel<double> front_valve(double radius = 0.12) {
  return ObjectModel<double>::circle(Vec3d(0.0, 0.0, 1.0), Vec3d(0.0, 0.0, -1.0), radius);
}

/// A rotation with the given z and y axes (y made orthogonal to z).
inline Mat3d frame_zy(const Vec3d& z_axis, const Vec3d& y_hint) {
  const Vec3d z = z_axis.normalized();
  const Vec3d y = (y_hint - y_hint.dot(z) * z).normalized();
  Mat3d R;
  R << y.cross(z), y, z;
  return R;
}

/// A kept candidate with an accepted validation (residual 2 mm, coverage 0.9).
inline Candidate<double> candidate(const Patchd& patch, int seed = 0) {
  Candidate<double> c;
  c.seed = seed;
  c.patch = patch;
  c.T_sensor_grasp = patch.pose();
  c.T_sensor_hand = patch.pose();
  c.fit.status = FitStatus::kConverged;
  c.fit.points_used = 100;
  c.validation.verdict = PatchVerdict::kAccepted;
  c.validation.residual = 0.002;
  c.validation.coverage = 0.9;
  c.validation.points = 100;
  return c;
}

/// A patch on the front of the ring of `object` (axis toward the sensor) at
/// angle `theta` [rad] about the axis, `height` in front of the ring plane,
/// already in the grasp frame: z along the axis, y toward the centre, the
/// ring's cross-section curvature `ky` (convex: negative) and `kx` along it.
inline Patchd ring_patch(const ObjectModel<double>& object, double theta, double kx = 0.0, double ky = -50.0,
                         double height = 0.02) {
  const Vec3d a = *object.axis;
  const Vec3d u = a.unitOrthogonal(), w = a.cross(u);
  const Vec3d radial = std::cos(theta) * u + std::sin(theta) * w;
  const Vec3d p = object.centre + *object.radius * radial + height * a;
  const Surface<double> s = kx == 0.0 && ky == 0.0 ? Surface<double>::plane() : Surface<double>::paraboloid(kx, ky);
  return Patchd(s, Bound<double>::ellipse(0.03, 0.02), {frame_zy(a, -radial), p});
}

/// A patch on a torus ring of `object` (ring radius R = object.radius) with
/// tube radius `tube`, at angle `theta` about the axis and `phi` around the
/// tube (0: its front line, positive: toward the outside of the ring): the
/// tube's normal there as z, its cross-section direction as y (pointing
/// toward the inside), ky = -1 / tube.
inline Patchd tube_patch(const ObjectModel<double>& object, double theta, double phi, double tube = 0.02) {
  const Vec3d a = *object.axis;
  const Vec3d u = a.unitOrthogonal(), w = a.cross(u);
  const Vec3d radial = std::cos(theta) * u + std::sin(theta) * w;
  const Vec3d n = std::sin(phi) * radial + std::cos(phi) * a;
  const Vec3d p = object.centre + *object.radius * radial + tube * n;
  return Patchd(Surface<double>::paraboloid(0.0, -1.0 / tube), Bound<double>::ellipse(0.03, 0.02),
                {frame_zy(n, -radial), p});
}

/// A set of candidates with seeds 0..n-1.
inline CandidateSet<double> set_of(std::initializer_list<Patchd> patches) {
  CandidateSet<double> set;
  int seed = 0;
  for (const Patchd& p : patches) set.candidates.push_back(candidate(p, seed++));
  return set;
}

}  // namespace cpatch::testing
