#pragma once
/// \file
/// Step 13 as a refinement stage: among the reachable candidates, select the
/// one whose force manipulability ellipsoid (Eq. 3, ||tau||^2 = f^T J J^T f
/// <= 1) has the largest volume: small joint torques then produce large hand
/// forces. Every other candidate is dropped with kNotSelected (value: its
/// score). Needs ReachabilityStage before it (the Jacobian is taken at
/// Candidate::q_grasp; a kept candidate without one is dropped with
/// kNoJointSolution).
///
/// The guard. The ellipsoid volume V = V_k / (sigma_1 ... sigma_k) grows
/// without bound as the Jacobian loses rank (robot/manipulability.hpp): an
/// arm stretched to the edge of its workspace "holds" any force along
/// itself but can barely move the hand, and IK error there turns into large
/// joint motions. Taken literally, Step 13 prefers exactly those poses.
/// So before scoring, a candidate whose inverse condition sigma_min /
/// sigma_max (of the same Jacobian rows) is below min_inverse_condition is
/// dropped with kNearSingular (value: the inverse condition), at the grasp
/// configuration and, with guard_turned, at the end of the turn too. Among
/// the survivors the anisotropy is bounded, so the volume compares overall
/// force capability rather than closeness to a singularity.
///
/// Scores (TorqueScore):
/// - kForceEllipsoidVolume (the paper): V of the chosen Jacobian rows
///   (translational by default: forces at the palm, one unit; see
///   manipulability.hpp for why not the 6-D wrench);
/// - kTangentialForce: the ellipsoid's radius along the rim tangent at the
///   grasp, 1 / ||J_v^T t||: the force per unit torque in the direction the
///   hand pushes to turn the valve, the task's own measure. Needs the axis.
/// Candidate::score and Candidate::manipulability receive the numbers.

#include <cmath>
#include <cstdio>
#include <string>

#include "cpatch/refine/candidate.hpp"
#include "cpatch/refine/refine_context.hpp"
#include "cpatch/robot/jacobian.hpp"
#include "cpatch/robot/manipulability.hpp"

namespace cpatch {

enum class TorqueScore : int { kForceEllipsoidVolume = 0, kTangentialForce = 1 };
inline constexpr const char* kTorqueScoreNames[] = {"force_ellipsoid_volume", "tangential_force"};
inline constexpr const char* kJacobianPartNames[] = {"translational", "rotational", "full"};

struct MinTorqueStageOptions {
  TorqueScore score = TorqueScore::kForceEllipsoidVolume;
  JacobianPart part = JacobianPart::kTranslational;  ///< rows for the volume and the guard
  /// Drop candidates whose sigma_min / sigma_max is below this, in [0, 1]
  /// (0 disables the guard). The COMAN-like arm at valve-turning poses shows
  /// 0.3-0.6; 0.1 (condition number 10) only removes poses near a singularity.
  double min_inverse_condition = 0.1;
  bool guard_turned = true;  ///< also apply the guard at q_turned

  bool validate(std::string* why = nullptr) const {
    auto fail = [&](const char* field, double v, const char* expected) {
      if (why) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "MinTorqueStageOptions.%s = %g, expected %s", field, v, expected);
        *why = buf;
      }
      return false;
    };
    if (static_cast<int>(score) < 0 || static_cast<int>(score) > 1)
      return fail("score", static_cast<int>(score), "force_ellipsoid_volume or tangential_force");
    if (static_cast<int>(part) < 0 || static_cast<int>(part) > 2)
      return fail("part", static_cast<int>(part), "translational, rotational or full");
    if (!(min_inverse_condition >= 0 && min_inverse_condition <= 1))
      return fail("min_inverse_condition", min_inverse_condition, "in [0, 1]");
    return true;
  }
  template <typename V>
  void visit_fields(V& v) {
    v("score", score, kTorqueScoreNames);
    v("part", part, kJacobianPartNames);
    v("min_inverse_condition", min_inverse_condition);
    v("guard_turned", guard_turned);
  }
};

struct MinTorqueStage {
  MinTorqueStageOptions options;

  const char* name() const { return "min_torque"; }
  bool validate(std::string* why) const { return options.validate(why); }

  template <typename S>
  bool check_context(const RefineContext<S>& context, std::string* why) const {
    if (!require_robot(context, why)) return false;
    if (options.score == TorqueScore::kTangentialForce && !context.object.axis) {
      if (why) *why = "score = tangential_force needs ObjectModel.axis";
      return false;
    }
    return true;
  }

  template <typename S>
  void apply(CandidateSet<S>& set, const RefineContext<S>& context) const {
    set.for_each_kept([&](Candidate<S>& c) { score(set, context, c); });
    const Candidate<S>* best = set.best();
    set.for_each_kept([&](Candidate<S>& c) {
      if (&c != best) set.drop(c, DropReason::kNotSelected, c.score);
    });
  }

 private:
  template <typename S>
  void score(CandidateSet<S>& set, const RefineContext<S>& context, Candidate<S>& c) const {
    if (!c.has_joint_solution) {
      set.drop(c, DropReason::kNoJointSolution);
      return;
    }
    const KinematicChain& robot = *context.robot;
    const Jacobian J = geometric_jacobian(robot, c.q_grasp);
    c.manipulability = manipulability(J, options.part);
    double condition = c.manipulability.inverse_condition;
    if (options.guard_turned) {
      condition = std::min(condition, manipulability(geometric_jacobian(robot, c.q_turned), options.part).inverse_condition);
    }
    if (options.min_inverse_condition > 0.0 && !(condition >= options.min_inverse_condition)) {
      set.drop(c, DropReason::kNearSingular, condition);
      return;
    }
    if (options.score == TorqueScore::kForceEllipsoidVolume) {
      c.score = c.manipulability.force_ellipsoid_volume;
      return;
    }
    const Vec3d axis = context.object.axis->template cast<double>();
    const Vec3d radial = c.T_sensor_hand.translation.template cast<double>() - context.object.centre.template cast<double>();
    const Vec3d tangent = axis.cross(radial);
    c.score = tangent.norm() > 0.0 ? force_transmission_ratio(J, tangent.normalized()) : 0.0;
  }
};

}  // namespace cpatch
