#pragma once
/// \file
/// The lane types and operations of the fit's vectorised kernels. A kernel
/// body is written once against an `Ops` policy (`V`, `kLanes`, `load`,
/// `zero`, `sum`, `rsqrt`) and compiled for each instruction set:
/// - EigenLaneOps: Eigen arrays, at the build's own flags (the baseline,
///   and every non-x86 target). `kGeneral`: a body may also use Eigen's
///   array functions on its lanes (the robust losses do);
/// - WideLaneOps: GCC/Clang vector types, for the run-time dispatched
///   levels (simd_level.hpp), which serve only a kernel's common case. Eigen picks its packet width per translation
///   unit from the compiler flags, so a function compiled for AVX-512 would
///   still get SSE2 packets from it; a vector type becomes 256- or 512-bit
///   code in whichever target function its body is flattened into.
///
/// Nothing with a vector type crosses a call by value (the operations take
/// references), so no ABI depends on the target, and the wide bodies are
/// only ever flattened into target functions with their own names (no ODR
/// clash with baseline code).

#include <Eigen/Core>

#include "cpatch/fit/simd_level.hpp"

#if CPATCH_WIDE_KERNELS
#include <immintrin.h>
#endif

namespace cpatch {
namespace detail {

/// Lanes per block of the vectorised kernels: one 512-bit register where the
/// target has them, else 256 bits (two SSE registers on baseline x86-64).
template <typename S>
constexpr int simd_lanes() {
#if defined(__AVX512F__)
  return 64 / static_cast<int>(sizeof(S));
#else
  return 32 / static_cast<int>(sizeof(S));
#endif
}

/// L lanes of S in an Eigen array (Eigen maps it onto the build's packets).
template <typename S, int L>
struct EigenLaneOps {
  using V = Eigen::Array<S, L, 1>;
  static constexpr int kLanes = L;
  static constexpr bool kGeneral = true;
  static void load(V& out, const S* p) { out = V::Map(p); }
  static void zero(V& out) { out.setZero(); }
  static void rsqrt(V& out, const V& x) { out = x.rsqrt(); }
  static S sum(const V& v) { return v.sum(); }
};

/// The baseline kernels' lanes.
template <typename S>
using BaselineLaneOps = EigenLaneOps<S, simd_lanes<S>()>;

#if CPATCH_WIDE_KERNELS

/// L lanes of S in one vector register of L * sizeof(S) bytes.
template <typename S, int L>
struct WideLanes {
  typedef S type __attribute__((vector_size(L * sizeof(S))));
};

using Wide8d = WideLanes<double, 8>::type;
using Wide16f = WideLanes<float, 16>::type;
using Wide4d = WideLanes<double, 4>::type;
using Wide8f = WideLanes<float, 8>::type;

// 1 / sqrt(x) per lane, one overload per register type, each compiled for
// the instruction set its width needs (the casts are register
// reinterpretations between vector types of one size). The AVX-512 ones
// use the masked square root: GCC 12 warns about the unmasked one's
// undefined pass-through operand.
__attribute__((target("avx512f"))) inline void wide_rsqrt(Wide8d& out, const Wide8d& x) {
  out = (Wide8d)_mm512_div_pd(_mm512_set1_pd(1.0), _mm512_mask_sqrt_pd((__m512d)x, __mmask8(0xff), (__m512d)x));
}
__attribute__((target("avx512f"))) inline void wide_rsqrt(Wide16f& out, const Wide16f& x) {
  out = (Wide16f)_mm512_div_ps(_mm512_set1_ps(1.0f), _mm512_mask_sqrt_ps((__m512)x, __mmask16(0xffff), (__m512)x));
}
__attribute__((target("avx2,fma"))) inline void wide_rsqrt(Wide4d& out, const Wide4d& x) {
  out = (Wide4d)_mm256_div_pd(_mm256_set1_pd(1.0), _mm256_sqrt_pd((__m256d)x));
}
__attribute__((target("avx2,fma"))) inline void wide_rsqrt(Wide8f& out, const Wide8f& x) {
  out = (Wide8f)_mm256_div_ps(_mm256_set1_ps(1.0f), _mm256_sqrt_ps((__m256)x));
}

template <typename S, int L>
struct WideLaneOps {
  using V = typename WideLanes<S, L>::type;
  static constexpr int kLanes = L;
  static void load(V& out, const S* p) { __builtin_memcpy(&out, p, sizeof(V)); }  // unaligned
  static constexpr bool kGeneral = false;
  static void zero(V& out) { out = V{}; }
  static void rsqrt(V& out, const V& x) { wide_rsqrt(out, x); }
  /// Lanes summed in order: the same order at every call, so a kernel's
  /// full and cost-only instantiations agree bit for bit.
  static S sum(const V& v) {
    S t = S(0);
    for (int i = 0; i < L; ++i) t += v[i];
    return t;
  }
};

#endif  // CPATCH_WIDE_KERNELS

}  // namespace detail
}  // namespace cpatch
