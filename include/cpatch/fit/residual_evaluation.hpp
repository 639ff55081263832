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

/// Per-point scratch arrays, grown once and reused.
template <typename S>
struct ResidualScratch {
  ArrayX<S> xl, yl, zl, r, h, inv, glx, gly, glz, ulx, uly, ulz, t0, t1, t2;
  Eigen::Matrix<S, Eigen::Dynamic, 8> jacobian;

  void reserve(int n) {
    if (xl.size() >= n) return;
    for (ArrayX<S>* a : {&xl, &yl, &zl, &r, &h, &inv, &glx, &gly, &glz, &ulx, &uly, &ulz, &t0, &t1, &t2}) a->resize(n);
    jacobian.resize(n, 8);
  }
};

/// rho(s) and sqrt(rho'(s)) of a robust loss at s = r^2 (c = knee, in sigmas).
template <typename S>
void robust_loss(RobustLoss loss, S c, const ArrayX<S>& r2, ArrayX<S>& rho, ArrayX<S>& sqrt_drho, int n) {
  switch (loss) {
    case RobustLoss::kNone:
      rho.head(n) = r2.head(n);
      sqrt_drho.head(n).setOnes();
      return;
    case RobustLoss::kHuber: {
      const S c2 = c * c;
      for (int i = 0; i < n; ++i) {
        const S s = r2[i];
        if (s <= c2) {
          rho[i] = s;
          sqrt_drho[i] = S(1);
        } else {
          const S a = std::sqrt(s);
          rho[i] = S(2) * c * a - c2;
          sqrt_drho[i] = std::sqrt(c / a);
        }
      }
      return;
    }
    case RobustLoss::kCauchy: {
      const S c2 = c * c;
      rho.head(n) = c2 * (S(1) + r2.head(n) / c2).log();
      sqrt_drho.head(n) = (S(1) + r2.head(n) / c2).rsqrt();
      return;
    }
  }
}

/// Transforms the point set into the frame of `state` and computes f, the
/// weight 1/sigma and the auxiliary arrays the Jacobian needs.
template <typename S>
void evaluate_local(const PointSet<S>& set, const ModelState<S>& state, ResidualScratch<S>& w) {
  const int n = set.size;
  const Mat3<S>& R = state.rotation;
  const S kx = state.k.x(), ky = state.k.y(), kz = state.k.z();
  const auto dx = set.x.head(n) - state.apex.x();
  const auto dy = set.y.head(n) - state.apex.y();
  const auto dz = set.z.head(n) - state.apex.z();
  w.xl.head(n) = R(0, 0) * dx + R(1, 0) * dy + R(2, 0) * dz;
  w.yl.head(n) = R(0, 1) * dx + R(1, 1) * dy + R(2, 1) * dz;
  w.zl.head(n) = R(0, 2) * dx + R(1, 2) * dy + R(2, 2) * dz;
  const auto xl = w.xl.head(n), yl = w.yl.head(n), zl = w.zl.head(n);
  w.glx.head(n) = S(2) * kx * xl;
  w.gly.head(n) = S(2) * ky * yl;
  w.glz.head(n) = S(2) * kz * zl - S(2);
  const auto glx = w.glx.head(n), gly = w.gly.head(n), glz = w.glz.head(n);
  // g in the sensor frame, then u = Sigma g (t0..t2 hold g_s, then u_s).
  w.t0.head(n) = R(0, 0) * glx + R(0, 1) * gly + R(0, 2) * glz;
  w.t1.head(n) = R(1, 0) * glx + R(1, 1) * gly + R(1, 2) * glz;
  w.t2.head(n) = R(2, 0) * glx + R(2, 1) * gly + R(2, 2) * glz;
  const auto gx = w.t0.head(n), gy = w.t1.head(n), gz = w.t2.head(n);
  w.ulx.head(n) = set.sxx.head(n) * gx + set.sxy.head(n) * gy + set.sxz.head(n) * gz;  // u_s for now
  w.uly.head(n) = set.sxy.head(n) * gx + set.syy.head(n) * gy + set.syz.head(n) * gz;
  w.ulz.head(n) = set.sxz.head(n) * gx + set.syz.head(n) * gy + set.szz.head(n) * gz;
  w.inv.head(n) = (gx * w.ulx.head(n) + gy * w.uly.head(n) + gz * w.ulz.head(n)).rsqrt();
  // u_l = R^T u_s (g_s is no longer needed, so t0..t2 are reused).
  w.t0.head(n) = R(0, 0) * w.ulx.head(n) + R(1, 0) * w.uly.head(n) + R(2, 0) * w.ulz.head(n);
  w.t1.head(n) = R(0, 1) * w.ulx.head(n) + R(1, 1) * w.uly.head(n) + R(2, 1) * w.ulz.head(n);
  w.t2.head(n) = R(0, 2) * w.ulx.head(n) + R(1, 2) * w.uly.head(n) + R(2, 2) * w.ulz.head(n);
  w.ulx.swap(w.t0);
  w.uly.swap(w.t1);
  w.ulz.swap(w.t2);
  w.r.head(n) = (kx * xl * xl + ky * yl * yl + kz * zl * zl - S(2) * zl) * w.inv.head(n);
  w.h.head(n) = S(0.5) * w.r.head(n) * w.inv.head(n);  // f / (2 sigma^2)
}

/// Cost, J^T J and J^T r of the algebraic residual at `state` (P = 6 for the
/// normal-line centre, 8 for a free centre; `n0` is the fixed normal line's
/// direction). Returns false if the cost is not finite.
template <typename S, int P>
bool evaluate_algebraic(const PointSet<S>& set, const SurfaceModel<S>& model, const ModelState<S>& state,
                        const Vec3<S>& n0, RobustLoss loss, S loss_scale, ResidualScratch<S>& w,
                        NormalEquations<S, P>& ne) {
  static_assert(P == 6 || P == 8, "6 parameters (apex on the normal line) or 8 (free apex)");
  const int n = set.size;
  w.reserve(n);
  evaluate_local(set, state, w);
  const S kx = state.k.x(), ky = state.k.y(), kz = state.k.z();
  const auto xl = w.xl.head(n), yl = w.yl.head(n), zl = w.zl.head(n);
  const auto glx = w.glx.head(n), gly = w.gly.head(n), glz = w.glz.head(n);
  const auto ulx = w.ulx.head(n), uly = w.uly.head(n), ulz = w.ulz.head(n);
  const auto h = w.h.head(n), inv = w.inv.head(n);
  auto J = w.jacobian.topRows(n);

  // Curvature columns: per-axis terms q_i (q_i - 4 h u_i), combined by the map.
  w.t0.head(n) = xl * (xl - S(4) * h * ulx);
  w.t1.head(n) = yl * (yl - S(4) * h * uly);
  w.t2.head(n) = zl * (zl - S(4) * h * ulz);
  for (int j = 0; j < 2; ++j) {
    const auto& A = model.curvature_map;
    J.col(j).array() = (A(0, j) * w.t0.head(n) + A(1, j) * w.t1.head(n) + A(2, j) * w.t2.head(n)) * inv;
  }
  // Rotation columns.
  J.col(2).array() = ((gly * zl - glz * yl) - h * (S(2) * (gly * ulz - glz * uly) + S(4) * (ky * uly * zl - kz * ulz * yl))) * inv;
  J.col(3).array() = ((glz * xl - glx * zl) - h * (S(2) * (glz * ulx - glx * ulz) + S(4) * (kz * ulz * xl - kx * ulx * zl))) * inv;
  J.col(4).array() = ((glx * yl - gly * xl) - h * (S(2) * (glx * uly - gly * ulx) + S(4) * (kx * ulx * yl - ky * uly * xl))) * inv;
  // Centre columns.
  if constexpr (P == 6) {
    const Vec3<S> m = state.rotation.transpose() * n0;
    J.col(5).array() = (-(glx * m.x() + gly * m.y() + glz * m.z()) +
                        S(4) * h * (kx * ulx * m.x() + ky * uly * m.y() + kz * ulz * m.z())) * inv;
  } else {
    J.col(5).array() = (-glx + S(4) * h * kx * ulx) * inv;
    J.col(6).array() = (-gly + S(4) * h * ky * uly) * inv;
    J.col(7).array() = (-glz + S(4) * h * kz * ulz) * inv;
  }

  // Robust reweighting (rows and residuals by sqrt(rho')).
  auto r = w.r.head(n);
  if (loss != RobustLoss::kNone) {
    w.t0.head(n) = r.square();
    robust_loss(loss, loss_scale, w.t0, w.t1, w.t2, n);
    ne.cost = w.t1.head(n).sum();
    r *= w.t2.head(n);
    for (int j = 0; j < P; ++j) J.col(j).array() *= w.t2.head(n);
  } else {
    ne.cost = r.square().sum();
  }
  const auto Jp = J.template leftCols<P>();
  ne.jtj.noalias() = Jp.transpose().lazyProduct(Jp);
  ne.jtr.noalias() = Jp.transpose().lazyProduct(r.matrix());
  return std::isfinite(ne.cost) && ne.jtj.allFinite() && ne.jtr.allFinite();
}

}  // namespace cpatch
