#pragma once
/// \file
/// The fused kernel of the algebraic residual: one pass over blocks of
/// points that evaluates the weighted residuals and accumulates the
/// Gauss-Newton normal equations J^T J, J^T r with the exact analytic
/// Jacobian (including the derivative of each point's weight).
///
/// Written once against a lane policy (lane_ops.hpp): on Eigen arrays it is
/// the baseline kernel and serves every variant; on vector types it is
/// compiled into the run-time dispatched AVX2 and AVX-512 functions of
/// wide_algebraic_kernel.hpp, which serve the common case only.
///
/// Derivation (parameters as in surface_model.hpp; q_l, f, g_l = 2(K q_l - e_z)
/// and u_l = R^T Sigma R g_l in the patch frame; sigma^2 = g_l . u_l):
///
///     df/da_j      = sum_i A_ij q_i^2            d(sigma^2)/da_j = 4 sum_i A_ij u_i q_i
///     df/dd        = g_l x q_l                   d(sigma^2)/dd   = 2 g_l x u_l + 4 (K u_l) x q_l
///     df/dt        = -g_l . m, m = R^T n0        d(sigma^2)/dt   = -4 (K u_l) . m
///     df/dtau_j    = -g_j                        d(sigma^2)/dtau_j = -4 k_j u_j
///     dr           = (df - f / (2 sigma^2) d(sigma^2)) / sigma
///
/// The kernel works with half the local gradient, e = g_l / 2 = K q_l - e_z,
/// and v = R^T Sigma R e = u_l / 2, so that s = e . v = sigma^2 / 4 and, with
/// w = 1 / sqrt(s) and G = r w (= f / (2 s)), every column reduces to
///
///     dr/da_j   = sum_i A_ij q_i (q_i / 2 - G v_i) w
///     dr/dd     = (e x q_l - G (e x v + (K v) x q_l)) w
///     dr/dt     = (G (K v) . m - e . m) w,      dr/dtau_j = (G k_j v_j - e_j) w
///
/// (the formulas above with the factors of 2 cancelled; for the paraboloids
/// e_z = -1 and the z part of the rotation column factors into
/// (kx - ky) (x y - G (x v_y + y v_x))).
///
/// A robust loss rho enters as iteratively reweighted least squares: rows and
/// residuals are scaled by sqrt(rho'(r^2)) and the cost is sum rho(r^2), so
/// the stationary points are those of the robust cost.

#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "cpatch/fit/fit_options.hpp"
#include "cpatch/fit/lane_ops.hpp"
#include "cpatch/fit/normal_equations.hpp"
#include "cpatch/fit/point_set.hpp"
#include "cpatch/fit/surface_model.hpp"

namespace cpatch {
namespace detail {

/// rho(r^2) of the robust losses (see RobustLoss), per lane.
template <typename S, int L>
Eigen::Array<S, L, 1> robust_rho(const Eigen::Array<S, L, 1>& r2, RobustLoss loss, S c) {
  using V = Eigen::Array<S, L, 1>;
  const V c2 = V::Constant(c * c);
  if (loss == RobustLoss::kHuber) return (r2 <= c2).select(r2, V(S(2) * c * r2.sqrt() - c2));
  return c2 * (S(1) + r2 / c2).log();
}

/// sqrt(rho'(r^2)): the IRLS scale of a row and its residual.
template <typename S, int L>
Eigen::Array<S, L, 1> robust_sqrt_weight(const Eigen::Array<S, L, 1>& r2, RobustLoss loss, S c) {
  using V = Eigen::Array<S, L, 1>;
  if (loss == RobustLoss::kHuber) {
    return (r2 <= V::Constant(c * c)).select(V::Ones(), V((c / r2.sqrt().max(std::numeric_limits<S>::min())).sqrt()));
  }
  return (S(1) + r2 / V::Constant(c * c)).rsqrt();
}

/// Cost, J^T J and J^T r of the algebraic residual at `state` on the lanes
/// of `Ops` (P = 6 for the normal-line centre, 8 for a free centre; `n0` is
/// the fixed normal line's direction). kHasKz is false for the paraboloids
/// (kz = 0), which removes a sixth of the arithmetic. With kCostOnly it
/// stops after the cost (Levenberg-Marquardt verifies its last step that
/// way); its cost is bit-identical to the full kernel's, as both run the same
/// expressions and sum the lanes in the same order. The robust losses and
/// `jacobian_out` (the weighted rows, for tests) need Ops::kGeneral.
/// Returns false if the cost is not finite.
///
/// The per-point arithmetic and the accumulation never touch memory, and the
/// sums have a fixed order, so results are identical from run to run.
template <typename Ops, typename S, int P, bool kHasKz, bool kCostOnly>
CPATCH_FLATTEN bool algebraic_kernel(const PointSet<S>& set, const SurfaceModel<S>& model, const ModelState<S>& state,
                                     const Vec3<S>& n0, RobustLoss loss, S loss_scale, NormalEquations<S, P>& ne,
                                     Eigen::Matrix<S, Eigen::Dynamic, 8>* jacobian_out) {
  constexpr int L = Ops::kLanes;
  static_assert(PointSet<S>::kLanes % L == 0, "padding must cover whole blocks");
  using V = typename Ops::V;
  constexpr int kPairs = P * (P + 1) / 2;
  const Mat3<S>& R = state.rotation;
  const S r00 = R(0, 0), r01 = R(0, 1), r02 = R(0, 2), r10 = R(1, 0), r11 = R(1, 1), r12 = R(1, 2);
  const S r20 = R(2, 0), r21 = R(2, 1), r22 = R(2, 2);
  const S px = state.apex.x(), py = state.apex.y(), pz = state.apex.z();
  const S kx = state.k.x(), ky = state.k.y(), kz = kHasKz ? state.k.z() : S(0);
  const Vec3<S> m = R.transpose() * n0;
  const S mx = m.x(), my = m.y(), mz = m.z();
  const S kxmx = kx * mx, kymy = ky * my, kzmz = kz * mz, kdiff = kx - ky;
  const auto& A = model.curvature_map;
  const S a00 = A(0, 0), a10 = A(1, 0), a20 = A(2, 0), a01 = A(0, 1), a11 = A(1, 1), a21 = A(2, 1);
  V acc_jtj[kPairs], acc_jtr[P], acc_cost;
  Ops::zero(acc_cost);
  if constexpr (!kCostOnly) {
    for (V& a : acc_jtj) Ops::zero(a);
    for (V& a : acc_jtr) Ops::zero(a);
  }
  const int padded = set.padded_size();
  if constexpr (Ops::kGeneral && !kCostOnly) {
    if (jacobian_out && jacobian_out->rows() < padded) jacobian_out->resize(padded, 8);
  } else {
    (void)jacobian_out;
  }
  bool robust = false;
  if constexpr (Ops::kGeneral) robust = loss != RobustLoss::kNone;
  (void)loss_scale;

  for (int b = 0; b < padded; b += L) {
    const PointBlock<Ops, S> p(set, b);
    const V dx = p.x - px, dy = p.y - py, dz = p.z - pz;
    const V xl = r00 * dx + r10 * dy + r20 * dz;
    const V yl = r01 * dx + r11 * dy + r21 * dz;
    const V zl = r02 * dx + r12 * dy + r22 * dz;
    const V ex = kx * xl, ey = ky * yl;
    // a = R e (sensor frame), then v = R^T Sigma a.
    V ax, ay, az, ez;
    if constexpr (kHasKz) {
      ez = kz * zl - S(1);
      ax = r00 * ex + r01 * ey + r02 * ez;
      ay = r10 * ex + r11 * ey + r12 * ez;
      az = r20 * ex + r21 * ey + r22 * ez;
    } else {
      ax = r00 * ex + r01 * ey - r02;
      ay = r10 * ex + r11 * ey - r12;
      az = r20 * ex + r21 * ey - r22;
    }
    const V bx = p.sxx * ax + p.sxy * ay + p.sxz * az;
    const V by = p.sxy * ax + p.syy * ay + p.syz * az;
    const V bz = p.sxz * ax + p.syz * ay + p.szz * az;
    const V vx = r00 * bx + r10 * by + r20 * bz;
    const V vy = r01 * bx + r11 * by + r21 * bz;
    const V vz = r02 * bx + r12 * by + r22 * bz;
    V s, f2;  // sigma^2 / 4 and f / 2
    if constexpr (kHasKz) {
      s = ex * vx + ey * vy + ez * vz;
      f2 = S(0.5) * (ex * xl + ey * yl + kz * zl * zl) - zl;
    } else {
      s = ex * vx + ey * vy - vz;
      f2 = S(0.5) * (ex * xl + ey * yl) - zl;
    }
    V w;
    Ops::rsqrt(w, s);
    w *= p.valid;  // 0 on padding
    V r = f2 * w;
    const V G = r * w;  // f / (2 s): the weight's derivative term (unused by kCostOnly)
    V wj = w;           // scale of the Jacobian row
    if constexpr (Ops::kGeneral) {
      if (robust) {
        const V r2 = r * r;
        acc_cost += robust_rho(r2, loss, loss_scale) * p.valid;
        if constexpr (kCostOnly) continue;
        const V wt = robust_sqrt_weight(r2, loss, loss_scale);
        r *= wt;
        wj *= wt;  // scales every Jacobian column below
      } else {
        acc_cost += r * r;
      }
    } else {
      acc_cost += r * r;
    }
    if constexpr (!kCostOnly) {
      const V Gvx = G * vx, Gvy = G * vy;
      const V qx = xl * (S(0.5) * xl - Gvx), qy = yl * (S(0.5) * yl - Gvy);
      V J[P];
      if constexpr (kHasKz) {
        const V Gvz = G * vz, qz = zl * (S(0.5) * zl - Gvz);
        J[0] = (a00 * qx + a10 * qy + a20 * qz) * wj;
        J[1] = (a01 * qx + a11 * qy + a21 * qz) * wj;
        J[2] = ((ey * zl - ez * yl) - G * (ey * vz - ez * vy + ky * vy * zl - kz * vz * yl)) * wj;
        J[3] = ((ez * xl - ex * zl) - G * (ez * vx - ex * vz + kz * vz * xl - kx * vx * zl)) * wj;
        if constexpr (P == 6) {
          J[5] = (G * (kxmx * vx + kymy * vy + kzmz * vz) - (ex * mx + ey * my + ez * mz)) * wj;
        } else {
          J[5] = (kx * Gvx - ex) * wj;
          J[6] = (ky * Gvy - ey) * wj;
          J[7] = (kz * Gvz - ez) * wj;
        }
      } else {
        J[0] = (a00 * qx + a10 * qy) * wj;
        J[1] = (a01 * qx + a11 * qy) * wj;
        J[2] = ((ey * zl + yl) - G * (ey * vz + vy + ky * vy * zl)) * wj;
        J[3] = (G * (vx + ex * vz + kx * vx * zl) - (xl + ex * zl)) * wj;
        if constexpr (P == 6) {
          J[5] = (G * (kxmx * vx + kymy * vy) - (ex * mx + ey * my - mz)) * wj;
        } else {
          J[5] = (kx * Gvx - ex) * wj;
          J[6] = (ky * Gvy - ey) * wj;
          J[7] = wj;
        }
      }
      J[4] = (xl * yl - G * (xl * vy + yl * vx)) * (kdiff * wj);
      int k = 0;
      for (int i = 0; i < P; ++i) {
        acc_jtr[i] += J[i] * r;
        for (int j = i; j < P; ++j) acc_jtj[k++] += J[i] * J[j];
      }
      if constexpr (Ops::kGeneral) {
        if (jacobian_out) {
          for (int i = 0; i < P; ++i) jacobian_out->col(i).template segment<L>(b) = J[i].matrix();
        }
      }
    }
  }
  ne.cost = Ops::sum(acc_cost);
  if constexpr (kCostOnly) {
    return std::isfinite(ne.cost);
  } else {
    int k = 0;
    for (int i = 0; i < P; ++i) {
      ne.jtr[i] = Ops::sum(acc_jtr[i]);
      for (int j = i; j < P; ++j) ne.jtj(i, j) = ne.jtj(j, i) = Ops::sum(acc_jtj[k++]);
    }
    return std::isfinite(ne.cost) && ne.jtj.allFinite() && ne.jtr.allFinite();
  }
}

}  // namespace detail
}  // namespace cpatch
