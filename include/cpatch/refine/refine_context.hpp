#pragma once
/// \file
/// What every refinement stage may read besides the candidates: the object
/// model, the sensor (its viewpoint and, optionally, its noise), the
/// direction the hand approaches from, and (for the robot stages) the arm.
/// Read-only during a run; the stages' own settings live in their Options.

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "cpatch/core/patch.hpp"
#include "cpatch/refine/object_model.hpp"
#include "cpatch/robot/chain.hpp"
#include "cpatch/sensor/range_error_model.hpp"

namespace cpatch {

/// Where the hand comes from, i.e. what the grasp frame's z axis (the back
/// of the hand) points at (Steps 8 and 10).
enum class Approach : int {
  /// Toward the sensor, as in the paper: the robot looks at the object
  /// roughly along the direction its hand will come from.
  kFromViewpoint = 0,
  /// Along the object's axis (ObjectModel::axis, signed toward the sensor):
  /// the hand meets a valve wheel face-on, as it must to turn it, however
  /// obliquely the sensor sees it. The patch still decides where the palm
  /// goes and whether the surface there can be grasped (Steps 9-11); Step 10
  /// then asks the patch's normal, not the hand's z, to be within phi_z of
  /// the axis, so that the palm lands on the front of the ring.
  kAlongObjectAxis = 1,
};
inline constexpr const char* kApproachNames[] = {"viewpoint", "object_axis"};
inline const char* to_string(Approach a) { return a == Approach::kAlongObjectAxis ? "object_axis" : "viewpoint"; }

template <typename S>
struct RefineContext {
  ObjectModel<S> object;
  /// The sensor's optical centre in the sensor frame (the origin), toward
  /// which grasp frames point their z axis (Steps 8 and 10).
  Vec3<S> viewpoint = Vec3<S>::Zero();
  /// What the grasp frame's z axis points at; kAlongObjectAxis needs ObjectModel::axis.
  Approach approach = Approach::kFromViewpoint;
  /// The range-error model of the points, for stages whose thresholds grow
  /// with the sensor's noise (ValidationStage, OrientationStage's ring
  /// test); none: fixed thresholds.
  std::optional<SensorModel> sensor;
  /// The arm whose tool frame is the hand, with T_sensor_base set; needed by
  /// ReachabilityStage and MinTorqueStage. Not owned; must outlive the run.
  const KinematicChain* robot = nullptr;
  /// First IK seed (empty: the middle of the joint ranges); later
  /// candidates are warm-started from their neighbour's solution.
  JointVector initial_q;

  bool validate(std::string* why = nullptr) const {
    if (!object.validate(why)) return false;
    if (!viewpoint.allFinite()) {
      if (why) *why = "RefineContext.viewpoint must be finite";
      return false;
    }
    const int a = static_cast<int>(approach);
    if (a < 0 || a > 1) {
      if (why) *why = "RefineContext.approach = " + std::to_string(a) + ", expected viewpoint or object_axis";
      return false;
    }
    if (approach == Approach::kAlongObjectAxis && !object.axis) {
      if (why) *why = "RefineContext.approach = object_axis needs ObjectModel.axis, the object has none";
      return false;
    }
    std::string inner;
    if (sensor && !cpatch::validate(*sensor, &inner)) {
      if (why) *why = "RefineContext.sensor: " + inner;
      return false;
    }
    if (robot && initial_q.size() != 0 && (initial_q.size() != robot->dof() || !initial_q.allFinite())) {
      if (why)
        *why = "RefineContext.initial_q has " + std::to_string(initial_q.size()) + " entries, expected " +
               std::to_string(robot->dof()) + " finite values (or none)";
      return false;
    }
    return true;
  }
};

/// For the stages that need the arm (their check_context): false, with the
/// reason in `why`, when the context has none.
template <typename S>
bool require_robot(const RefineContext<S>& context, std::string* why) {
  if (context.robot != nullptr) return true;
  if (why) *why = "needs RefineContext.robot";
  return false;
}

/// The unit direction the hand comes from at `p` under context.approach
/// (toward the viewpoint, or the object's axis); zero when p is at the
/// viewpoint. Call on a validated context.
template <typename S>
Vec3<S> approach_direction(const RefineContext<S>& context, const Vec3<S>& p) {
  if (context.approach == Approach::kAlongObjectAxis && context.object.axis) return context.object.axis->normalized();
  const Vec3<S> d = context.viewpoint - p;
  const S n = d.norm();
  if (!(n > S(0))) return Vec3<S>::Zero();
  return d / n;
}

/// The standard deviation [m] of the sensor's range noise along the patch
/// normal at the patch centre, sqrt(n^T C n); 0 without a sensor model.
template <typename S>
double noise_along_normal(const RefineContext<S>& context, const Patch<S>& p) {
  if (!context.sensor) return 0.0;
  const Vec3d n = p.normal().template cast<double>();
  const double variance = n.dot(covariance<double>(*context.sensor, p.center().template cast<double>()) * n);
  return std::sqrt(std::max(variance, 0.0));
}

}  // namespace cpatch
