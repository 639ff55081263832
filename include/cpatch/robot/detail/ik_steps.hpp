#pragma once
/// \file
/// The pieces of solve_ik (inverse_kinematics.hpp documents the algorithm):
/// restart seeds, the pose error, the damping, one damped step with joint
/// locking, one attempt, and the restarts. Not API.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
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

}  // namespace cpatch
