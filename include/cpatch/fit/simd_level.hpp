#pragma once
/// \file
/// Which vector instruction set the fit's hot kernels run on. The library
/// is header-only and built for baseline x86-64 by default (SSE2, as
/// Debian's packages are), yet most machines it runs on have AVX2 or
/// AVX-512: the kernels that dominate a fit are compiled for those too and
/// chosen at run time from what the CPU reports.
///
/// Results are deterministic on one machine. Across instruction sets they
/// differ in the last bits (other lane counts sum in another order, and
/// the wide levels fuse multiply-adds); set_simd_level(SimdLevel::kBaseline)
/// makes every machine compute what baseline x86-64 computes.

#include <atomic>

namespace cpatch {

enum class SimdLevel : int {
  kBaseline = 0,  ///< the build's own flags (SSE2 on baseline x86-64; every non-x86 target)
  kAvx2 = 1,      ///< 256-bit lanes, fused multiply-add (AVX2 + FMA)
  kAvx512 = 2,    ///< 512-bit lanes (AVX-512F)
};

inline const char* to_string(SimdLevel s) {
  switch (s) {
    case SimdLevel::kBaseline: return "baseline";
    case SimdLevel::kAvx2: return "avx2";
    case SimdLevel::kAvx512: return "avx512";
  }
  return "unknown";
}

/// Whether this build has the wide kernels at all (x86-64 with GCC or Clang).
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define CPATCH_WIDE_KERNELS 1
#else
#define CPATCH_WIDE_KERNELS 0
#endif

/// The widest level this CPU and operating system support (detected once).
inline SimdLevel detected_simd_level() {
#if CPATCH_WIDE_KERNELS
  static const SimdLevel level = [] {
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f")) return SimdLevel::kAvx512;
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return SimdLevel::kAvx2;
    return SimdLevel::kBaseline;
  }();
  return level;
#else
  return SimdLevel::kBaseline;
#endif
}

namespace detail {
inline std::atomic<int>& simd_level_cap() {
  static std::atomic<int> cap{static_cast<int>(SimdLevel::kAvx512)};
  return cap;
}
}  // namespace detail

/// Caps the level the kernels use, process-wide (thread-safe; a solve reads
/// the level once, when it starts). For output that is bit-identical
/// across CPUs, and for comparing levels in one binary.
inline void set_simd_level(SimdLevel cap) { detail::simd_level_cap().store(static_cast<int>(cap), std::memory_order_relaxed); }

/// The level the kernels use: the detected one, capped by set_simd_level.
inline SimdLevel simd_level() {
  const int cap = detail::simd_level_cap().load(std::memory_order_relaxed);
  const int detected = static_cast<int>(detected_simd_level());
  return static_cast<SimdLevel>(cap < detected ? cap : detected);
}

}  // namespace cpatch
