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
#include "cpatch/fit/point_set.hpp"
#include "cpatch/fit/surface_model.hpp"

namespace cpatch {

template <typename S, int P>
struct NormalEquations {
  Eigen::Matrix<S, P, P> jtj = Eigen::Matrix<S, P, P>::Zero();
  Eigen::Matrix<S, P, 1> jtr = Eigen::Matrix<S, P, 1>::Zero();
  S cost = S(0);  ///< sum of rho(r_i^2)
};

/// Per-point scratch arrays of a fit, grown once and reused.
template <typename S>
struct ResidualScratch {
  ArrayX<S> xl, yl, zl;  ///< local coordinates of the points
};

/// Cost, J^T J and J^T r of the algebraic residual at `state` (P = 6 for the
/// normal-line centre, 8 for a free centre; `n0` is the fixed normal line's
/// direction). Returns false if the cost is not finite.
///
/// One fused pass over blocks of points held in SIMD registers (fixed-size
/// Eigen arrays): the per-point arithmetic and the accumulation of the
/// normal equations never touch memory, and the sums have a fixed order, so
/// results are identical from run to run. With `jacobian_out` the weighted
/// rows are also stored (tests use it).
namespace detail {

/// The fused kernel; kHasKz is false for the paraboloids (kz = 0), which
/// removes a sixth of the arithmetic.
template <typename S, int P, bool kHasKz>
bool evaluate_algebraic_kernel(const PointSet<S>& set, const SurfaceModel<S>& model, const ModelState<S>& state,
                               const Vec3<S>& n0, RobustLoss loss, S loss_scale, NormalEquations<S, P>& ne,
                               Eigen::Matrix<S, Eigen::Dynamic, 8>* jacobian_out) {
  constexpr int L = simd_lanes<S>();
  static_assert(PointSet<S>::kLanes % L == 0, "padding must cover whole blocks");
  using V = Eigen::Array<S, L, 1>;
  const Mat3<S>& R = state.rotation;
  const S kx = state.k.x(), ky = state.k.y(), kz = kHasKz ? state.k.z() : S(0);
  const Vec3<S> m = R.transpose() * n0;
  const auto& A = model.curvature_map;
  constexpr int kPairs = P * (P + 1) / 2;
  V acc_jtj[kPairs], acc_jtr[P], acc_cost = V::Zero();
  for (auto& a : acc_jtj) a.setZero();
  for (auto& a : acc_jtr) a.setZero();
  const int padded = set.padded_size();
  if (jacobian_out && jacobian_out->rows() < padded) jacobian_out->resize(padded, 8);

  for (int b = 0; b < padded; b += L) {
    const V dx = V::Map(set.x.data() + b) - state.apex.x();
    const V dy = V::Map(set.y.data() + b) - state.apex.y();
    const V dz = V::Map(set.z.data() + b) - state.apex.z();
    const V xl = R(0, 0) * dx + R(1, 0) * dy + R(2, 0) * dz;
    const V yl = R(0, 1) * dx + R(1, 1) * dy + R(2, 1) * dz;
    const V zl = R(0, 2) * dx + R(1, 2) * dy + R(2, 2) * dz;
    const V glx = S(2) * kx * xl, gly = S(2) * ky * yl;
    const V glz = kHasKz ? V(S(2) * kz * zl - S(2)) : V::Constant(S(-2));
    const V gx = R(0, 0) * glx + R(0, 1) * gly + R(0, 2) * glz;
    const V gy = R(1, 0) * glx + R(1, 1) * gly + R(1, 2) * glz;
    const V gz = R(2, 0) * glx + R(2, 1) * gly + R(2, 2) * glz;
    const V sxx = V::Map(set.sxx.data() + b), sxy = V::Map(set.sxy.data() + b), sxz = V::Map(set.sxz.data() + b);
    const V syy = V::Map(set.syy.data() + b), syz = V::Map(set.syz.data() + b), szz = V::Map(set.szz.data() + b);
    const V ux = sxx * gx + sxy * gy + sxz * gz;  // u = Sigma g, sensor frame
    const V uy = sxy * gx + syy * gy + syz * gz;
    const V uz = sxz * gx + syz * gy + szz * gz;
    const V ulx = R(0, 0) * ux + R(1, 0) * uy + R(2, 0) * uz;  // u_l = R^T u
    const V uly = R(0, 1) * ux + R(1, 1) * uy + R(2, 1) * uz;
    const V ulz = R(0, 2) * ux + R(1, 2) * uy + R(2, 2) * uz;
    V inv = (gx * ux + gy * uy + gz * uz).rsqrt() * V::Map(set.valid.data() + b);  // 0 on padding
    const V f = kHasKz ? V(kx * xl * xl + ky * yl * yl + kz * zl * zl - S(2) * zl)
                       : V(kx * xl * xl + ky * yl * yl - S(2) * zl);
    V r = f * inv;
    const V h = S(0.5) * r * inv;  // f / (2 sigma^2)
    if (loss != RobustLoss::kNone) {
      const V r2 = r.square(), c2 = V::Constant(loss_scale * loss_scale);
      V rho, w;
      if (loss == RobustLoss::kHuber) {
        const V a = r2.sqrt();
        rho = (r2 <= c2).select(r2, S(2) * loss_scale * a - c2);
        w = (r2 <= c2).select(V::Ones(), (loss_scale / a.max(std::numeric_limits<S>::min())).sqrt());
      } else {
        rho = c2 * (S(1) + r2 / c2).log();
        w = (S(1) + r2 / c2).rsqrt();
      }
      acc_cost += rho * V::Map(set.valid.data() + b);
      r *= w;
      inv *= w;  // scales every Jacobian column below
    } else {
      acc_cost += r.square();
    }
    // Jacobian columns (see the derivation at the top of this file), with
    // (K u_l)_i = k_i u_i and the kz terms only for spheres and cylinders.
    const V kux = kx * ulx, kuy = ky * uly;
    const V h4 = S(4) * h;
    const V bx = xl * (xl - h4 * ulx), by = yl * (yl - h4 * uly);
    V J[P];
    V rot_x = (gly * zl - glz * yl) - h * (S(2) * (gly * ulz - glz * uly) + S(4) * (kuy * zl));
    V rot_y = (glz * xl - glx * zl) - h * (S(2) * (glz * ulx - glx * ulz) - S(4) * (kux * zl));
    const V rot_z = (glx * yl - gly * xl) - h * (S(2) * (glx * uly - gly * ulx) + S(4) * (kux * yl - kuy * xl));
    if constexpr (kHasKz) {
      const V kuz = kz * ulz;
      const V bz = zl * (zl - h4 * ulz);
      J[0] = (A(0, 0) * bx + A(1, 0) * by + A(2, 0) * bz) * inv;
      J[1] = (A(0, 1) * bx + A(1, 1) * by + A(2, 1) * bz) * inv;
      rot_x += h4 * kuz * yl;
      rot_y -= h4 * kuz * xl;
      if constexpr (P == 6) {
        J[5] = (h4 * (kux * m.x() + kuy * m.y() + kuz * m.z()) - (glx * m.x() + gly * m.y() + glz * m.z())) * inv;
      } else {
        J[5] = (h4 * kux - glx) * inv;
        J[6] = (h4 * kuy - gly) * inv;
        J[7] = (h4 * kuz - glz) * inv;
      }
    } else {
      J[0] = (A(0, 0) * bx + A(1, 0) * by) * inv;
      J[1] = (A(0, 1) * bx + A(1, 1) * by) * inv;
      if constexpr (P == 6) {
        J[5] = (h4 * (kux * m.x() + kuy * m.y()) - (glx * m.x() + gly * m.y() + glz * m.z())) * inv;
      } else {
        J[5] = (h4 * kux - glx) * inv;
        J[6] = (h4 * kuy - gly) * inv;
        J[7] = -glz * inv;
      }
    }
    J[2] = rot_x * inv;
    J[3] = rot_y * inv;
    J[4] = rot_z * inv;
    int k = 0;
    for (int i = 0; i < P; ++i) {
      acc_jtr[i] += J[i] * r;
      for (int j = i; j < P; ++j) acc_jtj[k++] += J[i] * J[j];
    }
    if (jacobian_out) {
      for (int i = 0; i < P; ++i) jacobian_out->col(i).template segment<L>(b) = J[i].matrix();
    }
  }
  ne.cost = acc_cost.sum();
  int k = 0;
  for (int i = 0; i < P; ++i) {
    ne.jtr[i] = acc_jtr[i].sum();
    for (int j = i; j < P; ++j) ne.jtj(i, j) = ne.jtj(j, i) = acc_jtj[k++].sum();
  }
  return std::isfinite(ne.cost) && ne.jtj.allFinite() && ne.jtr.allFinite();
}

}  // namespace detail

template <typename S, int P>
bool evaluate_algebraic(const PointSet<S>& set, const SurfaceModel<S>& model, const ModelState<S>& state,
                        const Vec3<S>& n0, RobustLoss loss, S loss_scale, NormalEquations<S, P>& ne,
                        Eigen::Matrix<S, Eigen::Dynamic, 8>* jacobian_out = nullptr) {
  static_assert(P == 6 || P == 8, "6 parameters (apex on the normal line) or 8 (free apex)");
  if (is_paraboloid(model.type)) {
    return detail::evaluate_algebraic_kernel<S, P, false>(set, model, state, n0, loss, loss_scale, ne, jacobian_out);
  }
  return detail::evaluate_algebraic_kernel<S, P, true>(set, model, state, n0, loss, loss_scale, ne, jacobian_out);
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
