#pragma once
/// \file
/// The algebraic kernel's common case (a paraboloid on the normal line, 6
/// parameters, no robust loss: every default fit) compiled for AVX2 (with
/// FMA) and AVX-512 beside the build's baseline, for run-time dispatch
/// (simd_level.hpp). Same arithmetic as evaluate_algebraic_kernel in
/// residual_evaluation.hpp, whose comments derive it.
///
/// Written on GCC/Clang vector types (lane_ops.hpp), so the same source
/// becomes 256- or 512-bit code in whichever target function it is
/// flattened into.

#include <cmath>

#include "cpatch/fit/lane_ops.hpp"
#include "cpatch/fit/normal_equations.hpp"
#include "cpatch/fit/point_set.hpp"
#include "cpatch/fit/simd_level.hpp"
#include "cpatch/fit/surface_model.hpp"

#if CPATCH_WIDE_KERNELS

namespace cpatch {
namespace detail {

/// The kernel body on L lanes. Not a target function itself: it is only
/// ever flattened into one of the wrappers below, which supply the
/// instruction set (and make the wide_rsqrt calls inlinable).
template <typename S, int L, bool kCostOnly>
bool wide_algebraic_body(const PointSet<S>& set, const SurfaceModel<S>& model, const ModelState<S>& state,
                         const Vec3<S>& n0, NormalEquations<S, 6>& ne) {
  static_assert(PointSet<S>::kLanes % L == 0, "padding must cover whole blocks");
  using Ops = WideLaneOps<S, L>;
  using V = typename Ops::V;
  constexpr int P = 6, kPairs = P * (P + 1) / 2;
  const Mat3<S>& R = state.rotation;
  const S r00 = R(0, 0), r01 = R(0, 1), r02 = R(0, 2), r10 = R(1, 0), r11 = R(1, 1), r12 = R(1, 2);
  const S r20 = R(2, 0), r21 = R(2, 1), r22 = R(2, 2);
  const S px = state.apex.x(), py = state.apex.y(), pz = state.apex.z();
  const S kx = state.k.x(), ky = state.k.y(), kdiff = kx - ky;
  const Vec3<S> m = R.transpose() * n0;
  const S mx = m.x(), my = m.y(), mz = m.z(), kxmx = kx * mx, kymy = ky * my;
  const auto& A = model.curvature_map;
  const S a00 = A(0, 0), a10 = A(1, 0), a01 = A(0, 1), a11 = A(1, 1);
  V acc_jtj[kPairs], acc_jtr[P], acc_cost = V{};
  for (V& a : acc_jtj) a = V{};
  for (V& a : acc_jtr) a = V{};
  const int padded = set.padded_size();
  for (int b = 0; b < padded; b += L) {
    const PointBlock<Ops, S> p(set, b);
    const V dx = p.x - px, dy = p.y - py, dz = p.z - pz;
    const V xl = r00 * dx + r10 * dy + r20 * dz;
    const V yl = r01 * dx + r11 * dy + r21 * dz;
    const V zl = r02 * dx + r12 * dy + r22 * dz;
    const V ex = kx * xl, ey = ky * yl;
    const V ax = r00 * ex + r01 * ey - r02;  // a = R e, then v = R^T Sigma a
    const V ay = r10 * ex + r11 * ey - r12;
    const V az = r20 * ex + r21 * ey - r22;
    const V bx = p.sxx * ax + p.sxy * ay + p.sxz * az;
    const V by = p.sxy * ax + p.syy * ay + p.syz * az;
    const V bz = p.sxz * ax + p.syz * ay + p.szz * az;
    const V vx = r00 * bx + r10 * by + r20 * bz;
    const V vy = r01 * bx + r11 * by + r21 * bz;
    const V vz = r02 * bx + r12 * by + r22 * bz;
    const V s = ex * vx + ey * vy - vz;                 // sigma^2 / 4
    const V f2 = S(0.5) * (ex * xl + ey * yl) - zl;     // f / 2
    V w;
    wide_rsqrt(w, s);
    w *= p.valid;  // 0 on padding
    const V r = f2 * w;
    acc_cost += r * r;
    if constexpr (!kCostOnly) {
      const V G = r * w;
      const V Gvx = G * vx, Gvy = G * vy;
      const V qx = xl * (S(0.5) * xl - Gvx), qy = yl * (S(0.5) * yl - Gvy);
      V J[P];
      J[0] = (a00 * qx + a10 * qy) * w;
      J[1] = (a01 * qx + a11 * qy) * w;
      J[2] = ((ey * zl + yl) - G * (ey * vz + vy + ky * vy * zl)) * w;
      J[3] = (G * (vx + ex * vz + kx * vx * zl) - (xl + ex * zl)) * w;
      J[4] = (xl * yl - G * (xl * vy + yl * vx)) * (kdiff * w);
      J[5] = (G * (kxmx * vx + kymy * vy) - (ex * mx + ey * my - mz)) * w;
      int k = 0;
      for (int i = 0; i < P; ++i) {
        acc_jtr[i] += J[i] * r;
        for (int j = i; j < P; ++j) acc_jtj[k++] += J[i] * J[j];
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

template <typename S, bool kCostOnly>
__attribute__((target("avx512f"), flatten)) bool wide_algebraic_avx512(const PointSet<S>& set,
                                                                     const SurfaceModel<S>& model,
                                                                     const ModelState<S>& state, const Vec3<S>& n0,
                                                                     NormalEquations<S, 6>& ne) {
  return wide_algebraic_body<S, 64 / static_cast<int>(sizeof(S)), kCostOnly>(set, model, state, n0, ne);
}

template <typename S, bool kCostOnly>
__attribute__((target("avx2,fma"), flatten)) bool wide_algebraic_avx2(const PointSet<S>& set, const SurfaceModel<S>& model,
                                                                const ModelState<S>& state, const Vec3<S>& n0,
                                                                NormalEquations<S, 6>& ne) {
  return wide_algebraic_body<S, 32 / static_cast<int>(sizeof(S)), kCostOnly>(set, model, state, n0, ne);
}

/// Runs the kernel at `level` (kAvx2 or kAvx512; the caller handles kBaseline).
template <typename S, bool kCostOnly>
bool wide_algebraic(SimdLevel level, const PointSet<S>& set, const SurfaceModel<S>& model, const ModelState<S>& state,
                    const Vec3<S>& n0, NormalEquations<S, 6>& ne) {
  return level == SimdLevel::kAvx512 ? wide_algebraic_avx512<S, kCostOnly>(set, model, state, n0, ne)
                                     : wide_algebraic_avx2<S, kCostOnly>(set, model, state, n0, ne);
}

}  // namespace detail
}  // namespace cpatch
#endif  // CPATCH_WIDE_KERNELS
