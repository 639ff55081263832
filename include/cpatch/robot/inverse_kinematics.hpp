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
/// it, and the step along any direction stays below ~0.7 rad however small
/// its singular value. The second term acts near singularities only: when
/// the smallest singular value sigma of J_w (with its left singular vector
/// v, from two warm-started inverse iterations on the 6 x 6 J_w J_w^T) is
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
/// many seeds. Targets farther from the
/// first joint than the chain's reach bound are rejected before iterating.
///
/// Allocation: joint vectors and Jacobians have a fixed capacity and the
/// whole solve runs on the stack; nothing is allocated except the result's
/// message on failure. The functions are stateless and thread-safe.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "cpatch/core/so3.hpp"
#include "cpatch/robot/ik_options.hpp"
#include "cpatch/robot/jacobian.hpp"

namespace cpatch {

namespace detail {

using Vec6d = Eigen::Matrix<double, 6, 1>;
using Mat6d = Eigen::Matrix<double, 6, 6>;

/// splitmix64: a deterministic, platform-independent stream for restart seeds.
inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Attempt 0 starts from the caller's seed, attempt 1 from the middle of the
/// ranges, later attempts uniformly inside the limits ([-pi, pi] for
/// unbounded joints).
inline JointVector restart_configuration(const KinematicChain& chain, const JointVector& seed, int attempt,
                                         std::uint64_t restart_seed) {
  if (attempt == 0) return chain.clamped(seed);
  if (attempt == 1) return chain.mid_configuration();
  JointVector q(chain.dof());
  for (int i = 0; i < chain.dof(); ++i) {
    const std::uint64_t h = splitmix64(restart_seed ^ splitmix64(std::uint64_t(attempt) * 977u + std::uint64_t(i)));
    const double u = double(h >> 11) * 0x1.0p-53;  // uniform in [0, 1)
    double lo = chain.lower_limits()[i], hi = chain.upper_limits()[i];
    if (!std::isfinite(lo)) lo = std::min(hi, kPi<double>) - 2.0 * kPi<double>;
    if (!std::isfinite(hi)) hi = lo + 2.0 * kPi<double>;
    q[i] = lo + u * (hi - lo);
  }
  return chain.clamped(q);
}

/// e = [p* - p; w log(R* R^T)] and the unweighted error norms.
inline Vec6d pose_error(const RigidTransformd& T, const RigidTransformd& target, double w, double* position_error,
                        double* orientation_error) {
  const Vec3d ep = target.translation - T.translation;
  const Vec3d eo = so3_log(Mat3d(target.rotation * T.rotation.transpose()));
  *position_error = ep.norm();
  *orientation_error = eo.norm();
  Vec6d e;
  e << ep, w * eo;
  return e;
}

/// lambda_s^2 of the file comment. The smallest eigenpair (sigma^2, v) of
/// A = J_w J_w^T comes from two inverse iterations with `shifted`, the
/// factorization of A + c I that the step uses anyway; `v` carries the
/// vector from one iteration to the next.
inline double singular_damping(const Mat6d& A, const Eigen::LLT<Mat6d>& shifted, const Vec6d& e,
                               const IkOptions& o, Vec6d* v) {
  const double eps2 = o.singular_value_threshold * o.singular_value_threshold;
  if (eps2 <= 0.0 || o.max_singular_damping <= 0.0) return 0.0;
  for (int k = 0; k < 2; ++k) *v = shifted.solve(*v).normalized();
  const double sigma2 = std::max(v->dot(A * *v), 0.0);  // Rayleigh quotient: ~ sigma_min^2
  if (sigma2 >= eps2) return 0.0;
  // The least damping that keeps the step along v within max_step:
  // sigma |v.e| / (sigma^2 + ls^2) <= max_step.
  const double ls2 = std::sqrt(sigma2) * std::abs(v->dot(e)) / o.max_step - sigma2;
  return std::clamp(ls2, 0.0, o.max_singular_damping * o.max_singular_damping);
}

/// Null-space target z (pull toward the middle, strong only near limits).
inline void limit_avoidance(const KinematicChain& chain, const JointVector& q, double k, JointVector* z) {
  z->setZero(q.size());
  for (int i = 0; i < q.size(); ++i) {
    const double lo = chain.lower_limits()[i], hi = chain.upper_limits()[i];
    const double r = 0.5 * (hi - lo);
    if (!std::isfinite(r) || r <= 0.0) continue;
    const double d = q[i] - 0.5 * (hi + lo), dr = d / r;
    (*z)[i] = -k * d * dr * dr;
  }
}

/// Locks the joints that sit at a limit and whose step points outward, and
/// zeroes their null-space target. True if any was new.
inline bool lock_outward_joints(const KinematicChain& chain, const JointVector& q, const JointVector& dq,
                                bool* locked, JointVector* z) {
  bool newly_locked = false;
  for (int i = 0; i < chain.dof(); ++i) {
    const bool out = (q[i] <= chain.lower_limits()[i] && dq[i] < 0.0) || (q[i] >= chain.upper_limits()[i] && dq[i] > 0.0);
    if (locked[i] || !out) continue;
    locked[i] = newly_locked = true;
    (*z)[i] = 0.0;
  }
  return newly_locked;
}

/// A = Jw Jw^T as a sum of 6 x 6 outer products: for at most 16 columns this
/// beats Eigen's general matrix product, which it picks for a dynamic inner size.
inline Mat6d gram(const Jacobian& Jw) {
  Mat6d A = Mat6d::Zero();
  for (int i = 0; i < Jw.cols(); ++i) A.noalias() += Jw.col(i) * Jw.col(i).transpose();
  return A;
}

/// One damped step, task and null space in one solve,
///   dq = z + Jw^T (A + D)^-1 (e - Jw z)   (= task step + damped projection of z),
/// with active-set locking of joints pushed past a limit, capped at
/// max_step. Returns true when some joint was locked.
inline bool damped_step(const KinematicChain& chain, const Jacobian& J, const Vec6d& e, double cost,
                        const JointVector& q, const IkOptions& o, Vec6d* v, JointVector* dq) {
  Mat6d A = gram(J);
  const Mat6d C = (o.min_damping * o.min_damping + o.error_damping_gain * cost) * Mat6d::Identity();
  Eigen::LLT<Mat6d> llt(A + C);
  const double ls2 = singular_damping(A, llt, e, o, v);
  const Mat6d D = ls2 > 0.0 ? Mat6d(C + ls2 * (*v * v->transpose())) : C;
  if (ls2 > 0.0) llt.compute(A + D);
  JointVector z;
  limit_avoidance(chain, q, o.limit_avoidance_gain, &z);
  Jacobian Jl;  // J with the locked columns zeroed, copied on the first lock only
  const Jacobian* Jw = &J;
  bool locked[kMaxChainJoints] = {};
  bool any_locked = false;
  for (int pass = 0;; ++pass) {
    *dq = z + Jw->transpose() * llt.solve(e - *Jw * z);
    if (pass == 2 || !lock_outward_joints(chain, q, *dq, locked, &z)) break;
    any_locked = true;
    Jl = J;
    for (int i = 0; i < chain.dof(); ++i) {
      if (locked[i]) Jl.col(i).setZero();
    }
    Jw = &Jl;
    llt.compute(gram(Jl) + D);
  }
  for (int i = 0; i < chain.dof(); ++i) {
    if (locked[i]) (*dq)[i] = 0.0;
  }
  const double m = dq->cwiseAbs().maxCoeff();
  if (m > o.max_step) *dq *= o.max_step / m;
  return any_locked;
}

struct IkAttempt {
  IkStatus status = IkStatus::kMaxIterations;
  JointVector q;  ///< the lowest-cost configuration of the attempt
  double cost = std::numeric_limits<double>::infinity();  ///< |e|^2 / 2 at q (weighted)
  double position_error = std::numeric_limits<double>::infinity();
  double orientation_error = std::numeric_limits<double>::infinity();
  int iterations = 0;
};

/// One attempt from q (within limits).
inline IkAttempt run_attempt(const KinematicChain& chain, const RigidTransformd& target, JointVector q,
                             const IkOptions& o) {
  IkAttempt best;
  Vec6d v = Vec6d::Constant(1.0 / std::sqrt(6.0));
  RigidTransformd T;
  Jacobian J;
  JointVector dq;
  double progress_cost = std::numeric_limits<double>::infinity();
  int no_progress = 0;
  bool locked = false;
  for (int it = 0;; ++it) {
    tool_pose_and_jacobian(chain, q, &T, &J);
    double ep = 0.0, eo = 0.0;
    const Vec6d e = pose_error(T, target, o.orientation_weight, &ep, &eo);
    const double cost = 0.5 * e.squaredNorm();
    if (cost < best.cost) best = {IkStatus::kMaxIterations, q, cost, ep, eo, it};
    best.iterations = it;
    if (ep <= o.position_tolerance && eo <= o.orientation_tolerance) {
      return {IkStatus::kConverged, q, cost, ep, eo, it};
    }
    if (it == o.max_iterations) return best;  // kMaxIterations
    const bool stalled = cost >= progress_cost * (1.0 - 1e-3) && ++no_progress >= o.stall_iterations;
    if (cost < progress_cost * (1.0 - 1e-3)) {
      progress_cost = cost;
      no_progress = 0;
    }
    if (!stalled) {
      J.bottomRows<3>() *= o.orientation_weight;
      locked = damped_step(chain, J, e, cost, q, o, &v, &dq);
    }
    if (stalled || dq.cwiseAbs().maxCoeff() < 1e-12) {
      best.status = locked ? IkStatus::kJointLimit : IkStatus::kNotReachable;
      return best;
    }
    q = chain.clamped(q + dq);
  }
}

/// True when an attempt stalled (against the limits or not) at the residual
/// of another within 1 %.
inline bool same_minimum(const IkAttempt& a, const IkAttempt& b) {
  const auto stalled = [](const IkAttempt& x) {
    return x.status == IkStatus::kNotReachable || x.status == IkStatus::kJointLimit;
  };
  return stalled(a) && stalled(b) && std::abs(a.cost - b.cost) <= 0.01 * std::max(a.cost, b.cost);
}

/// Attempts from the seed and then the restart configurations; the first
/// converged attempt wins, else the one with the lowest cost.
inline IkResult solve_with_restarts(const KinematicChain& chain, const RigidTransformd& target,
                                    const JointVector& seed, const IkOptions& o) {
  const JointVector mid = chain.mid_configuration();
  const bool seed_is_mid = (chain.clamped(seed) - mid).cwiseAbs().maxCoeff() == 0.0;
  IkResult r;
  IkAttempt best;
  int repeats = 1;  // attempts that stalled at the best attempt's residual
  for (int a = 0; a < o.max_attempts; ++a) {
    const int k = (seed_is_mid && a >= 1) ? a + 1 : a;  // do not repeat the middle
    IkAttempt at = run_attempt(chain, target, restart_configuration(chain, seed, k, o.restart_seed), o);
    r.iterations += at.iterations;
    r.attempts = a + 1;
    const bool converged = at.status == IkStatus::kConverged;
    if (a > 0 && same_minimum(at, best)) {
      ++repeats;
    } else if (converged || at.cost < best.cost) {
      repeats = 1;
    }
    if (converged || at.cost < best.cost) best = at;
    if (converged || (o.repeated_minimum_attempts > 0 && repeats >= o.repeated_minimum_attempts)) break;
  }
  r.status = best.status;
  r.q = best.q;
  r.position_error = best.position_error;
  r.orientation_error = best.orientation_error;
  if (!r.ok()) {
    char buf[200];
    std::snprintf(buf, sizeof(buf),
                  "%s: no attempt converged (%d attempts, %d iterations); best position error %.3g m, "
                  "orientation error %.3g rad",
                  to_string(r.status), r.attempts, r.iterations, r.position_error, r.orientation_error);
    r.message = buf;
  }
  return r;
}

inline bool proper_pose(const RigidTransformd& T) {
  const double orth = (T.rotation.transpose() * T.rotation - Mat3d::Identity()).cwiseAbs().maxCoeff();
  return T.rotation.allFinite() && T.translation.allFinite() && orth <= 1e-6 && T.rotation.determinant() > 0.0;
}

inline IkResult ik_failure(IkStatus status, std::string message) {
  IkResult r;
  r.status = status;
  r.message = std::move(message);
  return r;
}

}  // namespace detail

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
