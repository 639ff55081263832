#pragma once
/// \file
/// Vectorised evaluation of the weighted residuals of a whole point set and
/// of the Gauss-Newton normal equations J^T J, J^T r, with the exact
/// analytic Jacobian (including the derivative of each point's weight).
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
/// A robust loss rho enters as iteratively reweighted least squares: rows and
/// residuals are scaled by sqrt(rho'(r^2)) and the cost is sum rho(r^2), so
/// the stationary points are those of the robust cost.

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "cpatch/fit/fit_options.hpp"
#include "cpatch/fit/normal_equations.hpp"
#include "cpatch/fit/point_set.hpp"
#include "cpatch/fit/simd_level.hpp"
#include "cpatch/fit/surface_model.hpp"
#include "cpatch/fit/wide_algebraic_kernel.hpp"

namespace cpatch {

/// Per-point scratch arrays of a fit, grown once and reused.
template <typename S>
struct ResidualScratch {
  ArrayX<S> xl, yl, zl;  ///< local coordinates of the points
};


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

}  // namespace detail

/// Cost, J^T J and J^T r of the algebraic residual at `state` (P = 6 for the
/// normal-line centre, 8 for a free centre; `n0` is the fixed normal line's
/// direction). Returns false if the cost is not finite.
///
/// One fused pass over blocks of points held in SIMD registers (fixed-size
/// Eigen arrays): the per-point arithmetic and the accumulation of the
/// normal equations never touch memory, and the sums have a fixed order, so
/// results are identical from run to run. With `jacobian_out` the weighted
/// rows are also stored (tests use it).
///
/// The kernel works with half the local gradient, e = g_l / 2 = K q_l - e_z,
/// and v = R^T Sigma R e = u_l / 2, so that s = e . v = sigma^2 / 4 and, with
/// w = 1 / sqrt(s) and G = r w (= f / (2 s)), every column reduces to
///
///     dr/da_j   = sum_i A_ij q_i (q_i / 2 - G v_i) w
///     dr/dd     = (e x q_l - G (e x v + (K v) x q_l)) w
///     dr/dt     = (G (K v) . m - e . m) w,      dr/dtau_j = (G k_j v_j - e_j) w
///
/// (the formulas at the top of this file with the factors of 2 cancelled;
/// for the paraboloids e_z = -1 and the z part of the rotation column
/// factors into (kx - ky) (x y - G (x v_y + y v_x))).
namespace detail {

/// The fused kernel; kHasKz is false for the paraboloids (kz = 0), which
/// removes a sixth of the arithmetic. With kCostOnly it returns after the
/// cost (the Levenberg-Marquardt loop verifies its last step that way).
template <typename S, int P, bool kHasKz, bool kCostOnly>
CPATCH_FLATTEN bool evaluate_algebraic_kernel(const PointSet<S>& set, const SurfaceModel<S>& model,
                                              const ModelState<S>& state, const Vec3<S>& n0, RobustLoss loss,
                                              S loss_scale, NormalEquations<S, P>& ne,
                                              Eigen::Matrix<S, Eigen::Dynamic, 8>* jacobian_out) {
  constexpr int L = simd_lanes<S>();
  static_assert(PointSet<S>::kLanes % L == 0, "padding must cover whole blocks");
  using V = Eigen::Array<S, L, 1>;
  const Mat3<S>& R = state.rotation;
  const S kx = state.k.x(), ky = state.k.y(), kz = kHasKz ? state.k.z() : S(0);
  const Vec3<S> m = R.transpose() * n0;
  const S kxmx = kx * m.x(), kymy = ky * m.y(), kzmz = kz * m.z(), kdiff = kx - ky;
  const auto& A = model.curvature_map;
  constexpr int kPairs = P * (P + 1) / 2;
  V acc_jtj[kPairs], acc_jtr[P], acc_cost = V::Zero();
  if constexpr (!kCostOnly) {
    for (auto& a : acc_jtj) a.setZero();
    for (auto& a : acc_jtr) a.setZero();
  }
  const int padded = set.padded_size();
  if (!kCostOnly && jacobian_out && jacobian_out->rows() < padded) jacobian_out->resize(padded, 8);

  for (int b = 0; b < padded; b += L) {
    const V dx = V::Map(set.x.data() + b) - state.apex.x();
    const V dy = V::Map(set.y.data() + b) - state.apex.y();
    const V dz = V::Map(set.z.data() + b) - state.apex.z();
    const V xl = R(0, 0) * dx + R(1, 0) * dy + R(2, 0) * dz;
    const V yl = R(0, 1) * dx + R(1, 1) * dy + R(2, 1) * dz;
    const V zl = R(0, 2) * dx + R(1, 2) * dy + R(2, 2) * dz;
    const V ex = kx * xl, ey = ky * yl;
    // a = R e (sensor frame), then v = R^T Sigma a.
    V ax, ay, az, ez;
    if constexpr (kHasKz) {
      ez = kz * zl - S(1);
      ax = R(0, 0) * ex + R(0, 1) * ey + R(0, 2) * ez;
      ay = R(1, 0) * ex + R(1, 1) * ey + R(1, 2) * ez;
      az = R(2, 0) * ex + R(2, 1) * ey + R(2, 2) * ez;
    } else {
      ax = R(0, 0) * ex + R(0, 1) * ey - R(0, 2);
      ay = R(1, 0) * ex + R(1, 1) * ey - R(1, 2);
      az = R(2, 0) * ex + R(2, 1) * ey - R(2, 2);
    }
    const V sxx = V::Map(set.sxx.data() + b), sxy = V::Map(set.sxy.data() + b), sxz = V::Map(set.sxz.data() + b);
    const V syy = V::Map(set.syy.data() + b), syz = V::Map(set.syz.data() + b), szz = V::Map(set.szz.data() + b);
    const V bx = sxx * ax + sxy * ay + sxz * az;
    const V by = sxy * ax + syy * ay + syz * az;
    const V bz = sxz * ax + syz * ay + szz * az;
    const V vx = R(0, 0) * bx + R(1, 0) * by + R(2, 0) * bz;
    const V vy = R(0, 1) * bx + R(1, 1) * by + R(2, 1) * bz;
    const V vz = R(0, 2) * bx + R(1, 2) * by + R(2, 2) * bz;
    V s, f2;  // sigma^2 / 4 and f / 2
    if constexpr (kHasKz) {
      s = ex * vx + ey * vy + ez * vz;
      f2 = S(0.5) * (ex * xl + ey * yl + kz * zl * zl) - zl;
    } else {
      s = ex * vx + ey * vy - vz;
      f2 = S(0.5) * (ex * xl + ey * yl) - zl;
    }
    const V w = s.rsqrt() * V::Map(set.valid.data() + b);  // 0 on padding
    V r = f2 * w;
    if constexpr (kCostOnly) {
      if (loss == RobustLoss::kNone) {
        acc_cost += r.square();
      } else {
        acc_cost += robust_rho(V(r.square()), loss, loss_scale) * V::Map(set.valid.data() + b);
      }
      continue;
    } else {
      const V G = r * w;  // f / (2 s): the weight's derivative term
      V wj = w;           // scale of the Jacobian row
      if (loss != RobustLoss::kNone) {
        const V r2 = r.square();
        acc_cost += robust_rho(r2, loss, loss_scale) * V::Map(set.valid.data() + b);
        const V wt = robust_sqrt_weight(r2, loss, loss_scale);
        r *= wt;
        wj *= wt;  // scales every Jacobian column below
      } else {
        acc_cost += r.square();
      }
      const V Gvx = G * vx, Gvy = G * vy;
      const V qx = xl * (S(0.5) * xl - Gvx), qy = yl * (S(0.5) * yl - Gvy);
      const V rot_z = (xl * yl - G * (xl * vy + yl * vx)) * (kdiff * wj);
      V J[P];
      if constexpr (kHasKz) {
        const V Gvz = G * vz, qz = zl * (S(0.5) * zl - Gvz);
        J[0] = (A(0, 0) * qx + A(1, 0) * qy + A(2, 0) * qz) * wj;
        J[1] = (A(0, 1) * qx + A(1, 1) * qy + A(2, 1) * qz) * wj;
        J[2] = ((ey * zl - ez * yl) - G * (ey * vz - ez * vy + ky * vy * zl - kz * vz * yl)) * wj;
        J[3] = ((ez * xl - ex * zl) - G * (ez * vx - ex * vz + kz * vz * xl - kx * vx * zl)) * wj;
        if constexpr (P == 6) {
          J[5] = (G * (kxmx * vx + kymy * vy + kzmz * vz) - (ex * m.x() + ey * m.y() + ez * m.z())) * wj;
        } else {
          J[5] = (kx * Gvx - ex) * wj;
          J[6] = (ky * Gvy - ey) * wj;
          J[7] = (kz * Gvz - ez) * wj;
        }
      } else {
        J[0] = (A(0, 0) * qx + A(1, 0) * qy) * wj;
        J[1] = (A(0, 1) * qx + A(1, 1) * qy) * wj;
        J[2] = ((ey * zl + yl) - G * (ey * vz + vy + ky * vy * zl)) * wj;
        J[3] = (G * (vx + ex * vz + kx * vx * zl) - (xl + ex * zl)) * wj;
        if constexpr (P == 6) {
          J[5] = (G * (kxmx * vx + kymy * vy) - (ex * m.x() + ey * m.y() - m.z())) * wj;
        } else {
          J[5] = (kx * Gvx - ex) * wj;
          J[6] = (ky * Gvy - ey) * wj;
          J[7] = wj;
        }
      }
      J[4] = rot_z;
      int k = 0;
      for (int i = 0; i < P; ++i) {
        acc_jtr[i] += J[i] * r;
        for (int j = i; j < P; ++j) acc_jtj[k++] += J[i] * J[j];
      }
      if (jacobian_out) {
        for (int i = 0; i < P; ++i) jacobian_out->col(i).template segment<L>(b) = J[i].matrix();
      }
    }
  }
  ne.cost = acc_cost.sum();
  if constexpr (kCostOnly) {
    return std::isfinite(ne.cost);
  } else {
    int k = 0;
    for (int i = 0; i < P; ++i) {
      ne.jtr[i] = acc_jtr[i].sum();
      for (int j = i; j < P; ++j) ne.jtj(i, j) = ne.jtj(j, i) = acc_jtj[k++].sum();
    }
    return std::isfinite(ne.cost) && ne.jtj.allFinite() && ne.jtr.allFinite();
  }
}

}  // namespace detail

namespace detail {
/// Whether an evaluation at `level` runs the wide kernels: one rule for the
/// full and the cost-only evaluation, whose costs must stay bit-identical.
inline bool runs_wide_kernel(SimdLevel level, SurfaceType type, RobustLoss loss) {
  return level != SimdLevel::kBaseline && is_paraboloid(type) && loss == RobustLoss::kNone;
}
}  // namespace detail

/// `level`: the instruction set of the common case (a paraboloid, P = 6,
/// no robust loss, no jacobian_out), which runs the wide kernels of
/// wide_algebraic_kernel.hpp at kAvx2 and kAvx512; everything else runs
/// the baseline kernel.
template <typename S, int P>
bool evaluate_algebraic(const PointSet<S>& set, const SurfaceModel<S>& model, const ModelState<S>& state,
                        const Vec3<S>& n0, RobustLoss loss, S loss_scale, NormalEquations<S, P>& ne,
                        Eigen::Matrix<S, Eigen::Dynamic, 8>* jacobian_out = nullptr, SimdLevel level = simd_level()) {
  static_assert(P == 6 || P == 8, "6 parameters (apex on the normal line) or 8 (free apex)");
#if CPATCH_WIDE_KERNELS
  if constexpr (P == 6) {
    if (!jacobian_out && detail::runs_wide_kernel(level, model.type, loss)) {
      return detail::wide_algebraic<S, false>(level, set, model, state, n0, ne);
    }
  }
#else
  (void)level;
#endif
  if (is_paraboloid(model.type)) {
    return detail::evaluate_algebraic_kernel<S, P, false, false>(set, model, state, n0, loss, loss_scale, ne,
                                                                 jacobian_out);
  }
  return detail::evaluate_algebraic_kernel<S, P, true, false>(set, model, state, n0, loss, loss_scale, ne,
                                                              jacobian_out);
}

/// The cost alone (sum of rho(r_i^2)), bit-identical to evaluate_algebraic's
/// at the same `level`; about a quarter of its arithmetic. Returns false if
/// it is not finite.
template <typename S>
bool evaluate_algebraic_cost(const PointSet<S>& set, const SurfaceModel<S>& model, const ModelState<S>& state,
                             RobustLoss loss, S loss_scale, S& cost, SimdLevel level = simd_level()) {
  NormalEquations<S, 6> ne;  // only .cost is written
  const Vec3<S> unused = Vec3<S>::UnitZ();
#if CPATCH_WIDE_KERNELS
  if (detail::runs_wide_kernel(level, model.type, loss)) {
    const bool ok = detail::wide_algebraic<S, true>(level, set, model, state, unused, ne);
    cost = ne.cost;
    return ok;
  }
#else
  (void)level;
#endif
  const bool ok = is_paraboloid(model.type)
                      ? detail::evaluate_algebraic_kernel<S, 6, false, true>(set, model, state, unused, loss,
                                                                            loss_scale, ne, nullptr)
                      : detail::evaluate_algebraic_kernel<S, 6, true, true>(set, model, state, unused, loss,
                                                                           loss_scale, ne, nullptr);
  cost = ne.cost;
  return ok;
}

/// The points' coordinates in the frame of `state` (first `size` entries of
/// x, y, z; used for the patch radius and the boundary).
template <typename S>
void local_coordinates(const PointSet<S>& set, const ModelState<S>& state, ArrayX<S>& x, ArrayX<S>& y, ArrayX<S>& z) {
  const int n = set.size;
  if (x.size() < n) {
    x.resize(n);
    y.resize(n);
    z.resize(n);
  }
  const Mat3<S>& R = state.rotation;
  const auto dx = set.x.head(n) - state.apex.x();
  const auto dy = set.y.head(n) - state.apex.y();
  const auto dz = set.z.head(n) - state.apex.z();
  x.head(n) = R(0, 0) * dx + R(1, 0) * dy + R(2, 0) * dz;
  y.head(n) = R(0, 1) * dx + R(1, 1) * dy + R(2, 1) * dz;
  z.head(n) = R(0, 2) * dx + R(1, 2) * dy + R(2, 2) * dz;
}

}  // namespace cpatch
