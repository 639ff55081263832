#pragma once
/// \file
/// The algebraic kernel's common case (a paraboloid on the normal line, 6
/// parameters, no robust loss: every default fit) compiled for AVX2 (with
/// FMA) and AVX-512 beside the build's baseline, for run-time dispatch
/// (simd_level.hpp): algebraic_kernel.hpp's body on GCC/Clang vector types
/// (lane_ops.hpp), which become 256- or 512-bit code in whichever target
/// function they are flattened into.

#include <cmath>

#include "cpatch/fit/algebraic_kernel.hpp"
#include "cpatch/fit/lane_ops.hpp"
#include "cpatch/fit/normal_equations.hpp"
#include "cpatch/fit/point_set.hpp"
#include "cpatch/fit/simd_level.hpp"
#include "cpatch/fit/surface_model.hpp"

#if CPATCH_WIDE_KERNELS

namespace cpatch {
namespace detail {

// The common case (6 parameters, a paraboloid, no robust loss) of
// algebraic_kernel on the lanes of one vector register, flattened into a
// function of the instruction set those lanes need.
template <typename S, bool kCostOnly>
__attribute__((target("avx512f"), flatten)) bool wide_algebraic_avx512(const PointSet<S>& set,
                                                                     const SurfaceModel<S>& model,
                                                                     const ModelState<S>& state, const Vec3<S>& n0,
                                                                     NormalEquations<S, 6>& ne) {
  return algebraic_kernel<WideLaneOps<S, 64 / static_cast<int>(sizeof(S))>, S, 6, false, kCostOnly>(
      set, model, state, n0, RobustLoss::kNone, S(0), ne, nullptr);
}

template <typename S, bool kCostOnly>
__attribute__((target("avx2,fma"), flatten)) bool wide_algebraic_avx2(const PointSet<S>& set, const SurfaceModel<S>& model,
                                                                const ModelState<S>& state, const Vec3<S>& n0,
                                                                NormalEquations<S, 6>& ne) {
  return algebraic_kernel<WideLaneOps<S, 32 / static_cast<int>(sizeof(S))>, S, 6, false, kCostOnly>(
      set, model, state, n0, RobustLoss::kNone, S(0), ne, nullptr);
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
