#pragma once
/// \file
/// Evaluation of the algebraic residual of a whole point set: cost, J^T J
/// and J^T r (algebraic_kernel.hpp holds the kernel and its derivation),
/// dispatched to the instruction set and kernel variant of the fit.

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "cpatch/fit/algebraic_kernel.hpp"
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
  ArrayX<S> xl, yl;  ///< in-plane coordinates of the points in the patch frame

  void reserve(int n) {
    if (xl.size() >= n) return;
    xl.resize(n);
    yl.resize(n);
  }
};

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
  using Ops = detail::BaselineLaneOps<S>;
  if (is_paraboloid(model.type)) {
    return detail::algebraic_kernel<Ops, S, P, false, false>(set, model, state, n0, loss, loss_scale, ne, jacobian_out);
  }
  return detail::algebraic_kernel<Ops, S, P, true, false>(set, model, state, n0, loss, loss_scale, ne, jacobian_out);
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
  using Ops = detail::BaselineLaneOps<S>;
  const bool ok = is_paraboloid(model.type)
                      ? detail::algebraic_kernel<Ops, S, 6, false, true>(set, model, state, unused, loss, loss_scale,
                                                                         ne, nullptr)
                      : detail::algebraic_kernel<Ops, S, 6, true, true>(set, model, state, unused, loss, loss_scale,
                                                                        ne, nullptr);
  cost = ne.cost;
  return ok;
}

/// The points' in-plane coordinates in the frame of `state`, into the first
/// `set.size` entries of scratch.xl and yl (the patch radius and the
/// boundary read them; nothing needs the height, so it is not computed).
template <typename S>
void local_coordinates(const PointSet<S>& set, const ModelState<S>& state, ResidualScratch<S>& scratch) {
  const int n = set.size;
  scratch.reserve(n);
  ArrayX<S>& x = scratch.xl;
  ArrayX<S>& y = scratch.yl;
  const Mat3<S>& R = state.rotation;
  const auto dx = set.x.head(n) - state.apex.x();
  const auto dy = set.y.head(n) - state.apex.y();
  const auto dz = set.z.head(n) - state.apex.z();
  x.head(n) = R(0, 0) * dx + R(1, 0) * dy + R(2, 0) * dz;
  y.head(n) = R(0, 1) * dx + R(1, 1) * dy + R(2, 1) * dz;
}

}  // namespace cpatch
