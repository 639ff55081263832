#pragma once
/// \file
/// Damped-least-squares inverse kinematics of the tool frame for a full
/// 6-DoF target pose, within joint limits: the reachability test of the
/// paper's Step 12 (a grasp is kept when the hand pose at the patch and the
/// pose after turning phi about the valve axis are both solved here).
///
/// Per iteration, with e = [p* - p; w log(R* R^T)] (w = orientation_weight
/// [m/rad] puts rotation errors into metres) and J_w the sensor-frame
/// Jacobian with its angular rows scaled by w:
///   dq = J_w^T (J_w J_w^T + lambda^2 I)^-1 e                       (task step)
///      + (I - J_w^+ J_w) z,   z_i = -k d_i (d_i / r_i)^2           (limit avoidance)
/// where d_i = q_i - m_i, m_i and r_i are the middle and half-range of joint
/// i, k = limit_avoidance_gain, and J_w^+ is the same damped pseudo-inverse.
/// The damping adapts to the error and to singularity: lambda^2 I in the
/// formula above is in fact the matrix
///   (min_damping^2 + error_damping_gain |e|^2 / 2) I + lambda_s^2 v v^T.
/// The |e|^2 term is Sugihara's Levenberg-Marquardt rule (IEEE T-RO 2011):
/// long steps far from the target are damped, Gauss-Newton takes over near
/// it, and (with the default gain 1) the step along any direction stays
/// below 1/sqrt(2) rad however small its singular value. The second term acts near singularities only: when
/// the smallest singular value sigma of J_w (with its left singular vector
/// v, from two inverse iterations on the 6 x 6 J_w J_w^T, warm-started from
/// the previous iteration's v and reusing the factorization of the step) is
/// below eps = singular_value_threshold, lambda_s^2 is the least damping that
/// keeps the step along v within max_step, sigma |v.e| / (sigma^2 + lambda_s^2)
/// <= max_step, capped at max_singular_damping^2. It vanishes as the error
/// along v does, so unlike constant singular damping it never stops the
/// solver short of a near-singular solution, and it leaves the
/// well-conditioned directions alone.
///
/// Joint limits: a joint at a limit whose step points outward is locked (its
/// column removed) and the step recomputed (active set, at most 3 passes);
/// then |dq|_inf is capped at max_step and q projected onto the limits, so
/// every returned q is within limits.
///
/// An attempt ends converged, stalled (no 0.1 % decrease of |e|^2 for
/// stall_iterations iterations, or a vanishing step) or at max_iterations.
/// Failed attempts restart from deterministic seeds: the middle of the
/// ranges, then pseudo-random in-limit configurations fixed by restart_seed
/// and the attempt number. Restarting stops early when
/// repeated_minimum_attempts attempts have stalled at the same residual
/// (within 1 %): different seeds agreeing on a non-zero minimum is what an
/// out-of-workspace target does, while a local minimum rarely catches that
/// many seeds. Targets farther from the first joint than the chain's reach
/// bound are rejected before iterating.
///
/// Usage, Steps 12-13 for one candidate grasp (T_turn: phi about the valve axis):
/// \code
///   const KinematicChain arm = make_coman_like_upper_body(T_sensor_base);
///   const IkResult grasp = solve_ik(arm, T_sensor_hand, previous_candidate_q);
///   const IkResult turned = grasp.ok() ? solve_ik(arm, T_turn * T_sensor_hand, grasp.q) : grasp;
///   if (turned.ok()) {
///     const double volume = manipulability(geometric_jacobian(arm, grasp.q)).force_ellipsoid_volume;
///   }
/// \endcode
///
/// Allocation: joint vectors and Jacobians have a fixed capacity and the
/// whole solve runs on the stack; nothing is allocated except the result's
/// message on failure. The functions are stateless and thread-safe.

#include <cstdio>
#include <string>

#include "cpatch/robot/detail/ik_steps.hpp"
#include "cpatch/robot/ik_options.hpp"
#include "cpatch/robot/jacobian.hpp"

namespace cpatch {

/// Solves T_sensor_tool(q) = T_sensor_target starting from `seed` (projected
/// onto the limits), restarting as IkOptions says. Warm-starting from the
/// solution of a nearby target (the neighbouring patch on the same valve) is
/// the fast path.
inline IkResult solve_ik(const KinematicChain& chain, const RigidTransformd& T_sensor_target, const JointVector& seed,
                         const IkOptions& options = {}) {
  std::string why;
  if (!options.validate(&why)) return detail::ik_failure(IkStatus::kInvalidOptions, why);
  if (!detail::proper_pose(T_sensor_target)) {
    return detail::ik_failure(IkStatus::kInvalidInput, "target pose must be finite with a proper rotation");
  }
  if (seed.size() != chain.dof() || !seed.allFinite()) {
    return detail::ik_failure(IkStatus::kInvalidInput, "seed must have " + std::to_string(chain.dof()) +
                                                           " finite entries, got " + std::to_string(seed.size()));
  }
  const Vec3d centre = chain.T_sensor_base() * chain.reach_centre_base();
  const double distance = (T_sensor_target.translation - centre).norm();
  if (distance > chain.reach_bound() + options.position_tolerance) {
    IkResult r;
    r.status = IkStatus::kNotReachable;
    r.q = chain.clamped(seed);
    detail::pose_error(tool_pose(chain, r.q), T_sensor_target, 1.0, &r.position_error, &r.orientation_error);
    char buf[160];
    std::snprintf(buf, sizeof(buf), "target is %.4g m from the first joint, beyond the reach bound %.4g m",
                  distance, chain.reach_bound());
    r.message = buf;
    return r;
  }
  return detail::solve_with_restarts(chain, T_sensor_target, seed, options);
}

/// The same from the middle of the joint ranges (a cold start).
inline IkResult solve_ik(const KinematicChain& chain, const RigidTransformd& T_sensor_target,
                         const IkOptions& options = {}) {
  return solve_ik(chain, T_sensor_target, chain.mid_configuration(), options);
}

}  // namespace cpatch
