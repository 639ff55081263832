#pragma once
/// \file
/// Step 12 as a refinement stage: keep the patches where the hand can be
/// placed and from where it can turn the object by turn_deg about its axis,
/// both within the joint limits (robot/inverse_kinematics.hpp).
///
/// For each kept candidate:
/// - the hand pose is T_sensor_hand = T_sensor_grasp * T_grasp_hand (the
///   grasp frame of GraspFrameStage; T_grasp_hand places the hand frame
///   relative to it, identity when the tool frame is the palm centre with z
///   out of the back of the hand, as in the COMAN-like model);
/// - IK for that pose, warm-started from the previous candidate's solution;
///   failure drops with kGraspUnreachable (value: the position error [m]);
/// - the turned pose T_turn(a) * T_sensor_hand, with T_turn(a) the rotation
///   by a about the object axis through its centre, for
///   a = turn_deg * k / (intermediate_poses + 1), k = 1 .. intermediate_poses + 1,
///   each warm-started from the one before; failure drops with
///   kTurnUnreachable (value: the last angle reached [deg]).
/// Survivors carry q_grasp, q_turned and T_sensor_hand.
///
/// Candidates are visited in order of their angle about the object axis
/// (seed order when the object has none), so each warm start comes from the
/// neighbouring patch on the ring whatever order the seeds came in; the
/// result is deterministic. solve_ik restarts from its own deterministic
/// seeds when the warm start fails.
///
/// Cost: one IK solve per candidate plus one per turn step; an unreachable
/// pose costs the most (every restart runs), so put the cheap stages first.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "cpatch/refine/candidate.hpp"
#include "cpatch/refine/refine_context.hpp"
#include "cpatch/robot/inverse_kinematics.hpp"

namespace cpatch {

struct ReachabilityStageOptions {
  /// The task's turn about the object axis (toward the sensor), right-handed
  /// [deg]: negative turns clockwise as the sensor sees it. The paper turns
  /// valves clockwise in steps of 20 degrees. 0 checks the grasp pose only.
  double turn_deg = -20.0;
  /// Poses checked strictly between the grasp and the end of the turn, in [0, 32].
  int intermediate_poses = 0;
  /// The hand frame in the grasp frame (Candidate::T_sensor_grasp).
  RigidTransformd T_grasp_hand;
  IkOptions ik;

  bool validate(std::string* why = nullptr) const {
    auto fail = [&](const char* field, double v, const char* expected) {
      if (why) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "ReachabilityStageOptions.%s = %g, expected %s", field, v, expected);
        *why = buf;
      }
      return false;
    };
    if (!(std::isfinite(turn_deg) && std::abs(turn_deg) <= 360.0)) return fail("turn_deg", turn_deg, "in [-360, 360]");
    if (intermediate_poses < 0 || intermediate_poses > 32)
      return fail("intermediate_poses", intermediate_poses, "in [0, 32]");
    if (!detail::proper_pose(T_grasp_hand))
      return fail("T_grasp_hand", T_grasp_hand.translation.norm(), "a finite rigid transform (|R^T R - I| <= 1e-6)");
    std::string inner;
    if (!ik.validate(&inner)) {
      if (why) *why = "ReachabilityStageOptions.ik: " + inner;
      return false;
    }
    return true;
  }
  template <typename V>
  void visit_fields(V& v) {
    v("turn_deg", turn_deg);
    v("intermediate_poses", intermediate_poses);
    v("ik.position_tolerance", ik.position_tolerance);
    v("ik.orientation_tolerance", ik.orientation_tolerance);
    v("ik.max_iterations", ik.max_iterations);
    v("ik.max_attempts", ik.max_attempts);
  }
};

namespace detail {

/// A rigid pose in double with its rotation re-orthonormalised (a float
/// patch pose is orthonormal to ~1e-7, IK asks for 1e-6).
template <typename S>
RigidTransformd to_double_pose(const RigidTransform<S>& T) {
  const Eigen::Quaterniond q(T.rotation.template cast<double>());
  return {q.normalized().toRotationMatrix(), T.translation.template cast<double>()};
}

/// Rotation by `angle` [rad] about the line through `centre` along unit `axis`.
inline RigidTransformd turn_about(const Vec3d& centre, const Vec3d& axis, double angle) {
  const Mat3d R = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  return {R, centre - R * centre};
}

/// Kept candidates in order of their angle about the object axis (seed order
/// without an axis, or for equal angles).
template <typename S>
void angular_order(const CandidateSet<S>& set, const ObjectModel<S>& object, std::vector<int>* order) {
  order->clear();
  std::vector<std::pair<double, int>> keyed;
  const Vec3d a = object.axis ? Vec3d(object.axis->template cast<double>()) : Vec3d::UnitZ();
  const Vec3d u = a.unitOrthogonal(), w = a.cross(u);
  for (int i = 0; i < static_cast<int>(set.candidates.size()); ++i) {
    const Candidate<S>& c = set.candidates[static_cast<std::size_t>(i)];
    if (!c.kept()) continue;
    const Vec3d d = (c.patch.center() - object.centre).template cast<double>();
    keyed.emplace_back(object.axis ? std::atan2(d.dot(w), d.dot(u)) : 0.0, i);
  }
  std::stable_sort(keyed.begin(), keyed.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  for (const auto& k : keyed) order->push_back(k.second);
}

}  // namespace detail

struct ReachabilityStage {
  ReachabilityStageOptions options;

  const char* name() const { return "reachability"; }
  bool validate(std::string* why) const { return options.validate(why); }

  template <typename S>
  bool check_context(const RefineContext<S>& context, std::string* why) const {
    if (!require_robot(context, why)) return false;
    if (options.turn_deg != 0.0 && !context.object.axis) {
      if (why) *why = "a turn (turn_deg != 0) needs ObjectModel.axis";
      return false;
    }
    return true;
  }

  template <typename S>
  void apply(CandidateSet<S>& set, const RefineContext<S>& context) const {
    const KinematicChain& robot = *context.robot;
    std::vector<int> order;
    detail::angular_order(set, context.object, &order);
    JointVector q = context.initial_q.size() == robot.dof() ? context.initial_q : robot.mid_configuration();
    for (const int i : order) {
      Candidate<S>& c = set.candidates[static_cast<std::size_t>(i)];
      const RigidTransformd T_hand = detail::to_double_pose(c.T_sensor_grasp) * options.T_grasp_hand;
      c.T_sensor_hand = T_hand.template cast<S>();
      const IkResult grasp = solve_ik(robot, T_hand, q, options.ik);
      if (!grasp.ok()) {
        set.drop(c, DropReason::kGraspUnreachable, grasp.position_error);
        continue;
      }
      JointVector q_turned = grasp.q;
      if (!turn_reachable(robot, context, T_hand, &q_turned, set, c)) continue;
      c.q_grasp = grasp.q;
      c.q_turned = q_turned;
      c.has_joint_solution = true;
      q = grasp.q;
    }
  }

 private:
  /// Follows the turn from *q (the grasp solution); false after dropping c.
  template <typename S>
  bool turn_reachable(const KinematicChain& robot, const RefineContext<S>& context, const RigidTransformd& T_hand,
                      JointVector* q, CandidateSet<S>& set, Candidate<S>& c) const {
    if (options.turn_deg == 0.0) return true;
    const Vec3d centre = context.object.centre.template cast<double>();
    const Vec3d axis = context.object.axis->template cast<double>().normalized();
    const int steps = options.intermediate_poses + 1;
    for (int k = 1; k <= steps; ++k) {
      const double a = options.turn_deg * k / steps * kPi<double> / 180.0;
      const IkResult r = solve_ik(robot, detail::turn_about(centre, axis, a) * T_hand, *q, options.ik);
      if (!r.ok()) {
        set.drop(c, DropReason::kTurnUnreachable, options.turn_deg * (k - 1) / steps);
        return false;
      }
      *q = r.q;
    }
    return true;
  }
};

}  // namespace cpatch
