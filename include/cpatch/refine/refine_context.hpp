#pragma once
/// \file
/// What every refinement stage may read besides the candidates: the object
/// model, the sensor viewpoint and (for the robot stages) the arm.
/// Read-only during a run; the stages' own settings live in their Options.

#include <string>

#include "cpatch/refine/object_model.hpp"
#include "cpatch/robot/chain.hpp"

namespace cpatch {

template <typename S>
struct RefineContext {
  ObjectModel<S> object;
  /// The sensor's optical centre in the sensor frame (the origin), toward
  /// which grasp frames point their z axis (Steps 8 and 10).
  Vec3<S> viewpoint = Vec3<S>::Zero();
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
    if (robot && initial_q.size() != 0 && (initial_q.size() != robot->dof() || !initial_q.allFinite())) {
      if (why)
        *why = "RefineContext.initial_q has " + std::to_string(initial_q.size()) + " entries, expected " +
               std::to_string(robot->dof()) + " finite values (or none)";
      return false;
    }
    return true;
  }
};

}  // namespace cpatch
