#pragma once
/// \file
/// Eight points in the lanes of AVX2 registers and their offsets from a
/// circle: the start Method I's eight-lane steps share (ring_lanes.hpp,
/// ray_circle_lanes.hpp). The same operations, in the same order, as
/// load_point_lanes and circle_offsets (point_lanes.hpp) do on four lanes,
/// with correctly rounded square roots. Only for target("avx2") callers.
/// Not API.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "cpatch/core/span.hpp"
#include "cpatch/core/types.hpp"
#include "cpatch/fit/simd_level.hpp"

namespace cpatch {
namespace detail {

/// Whether Method I's eight-lane steps run here: the fit's AVX2 level
/// (AVX2 with FMA; the steps use AVX2 alone) detected and not capped by
/// set_simd_level.
inline bool avx2_point_lanes() {
#if CPATCH_WIDE_KERNELS
  return simd_level() >= SimdLevel::kAvx2;
#else
  return false;
#endif
}

}  // namespace detail
}  // namespace cpatch

#if CPATCH_WIDE_KERNELS
#include <immintrin.h>

namespace cpatch {
namespace detail {

/// Eight points' coordinates and their offsets from a circle (centre m,
/// unit normal n): h along the normal, q in its plane, rho = |q|.
struct Avx2CircleOffsets {
  __m256 x, y, z;
  __m256 dx, dy, dz;
  __m256 h, qx, qy, qz, rho;
};

/// Points first .. first + 7 of `points` (through `index` when given:
/// points[index[k]]; a short last step repeats its last point) and their
/// offsets from the circle (m, n). Precondition: first < count. Intrinsics
/// throughout: a lambda would not inherit the target.
__attribute__((target("avx2"))) inline void avx2_circle_offsets(Span<const Vec3f> points, const std::uint32_t* index,
                                                                std::size_t count, std::size_t first, const Vec3f& m,
                                                                const Vec3f& n, Avx2CircleOffsets* o) {
  const std::size_t last = count - 1;
  auto at = [&](int j) -> const Vec3f& {
    std::size_t i = first + std::size_t(j);
    i = i < last ? i : last;
    return points[index ? index[i] : i];
  };
  const Vec3f &p0 = at(0), &p1 = at(1), &p2 = at(2), &p3 = at(3), &p4 = at(4), &p5 = at(5), &p6 = at(6), &p7 = at(7);
  // Built in registers: lanes written through memory and read back as one
  // vector stall on store forwarding.
  o->x = _mm256_setr_ps(p0.x(), p1.x(), p2.x(), p3.x(), p4.x(), p5.x(), p6.x(), p7.x());
  o->y = _mm256_setr_ps(p0.y(), p1.y(), p2.y(), p3.y(), p4.y(), p5.y(), p6.y(), p7.y());
  o->z = _mm256_setr_ps(p0.z(), p1.z(), p2.z(), p3.z(), p4.z(), p5.z(), p6.z(), p7.z());
  const __m256 nx = _mm256_set1_ps(n.x()), ny = _mm256_set1_ps(n.y()), nz = _mm256_set1_ps(n.z());
  o->dx = _mm256_sub_ps(o->x, _mm256_set1_ps(m.x()));
  o->dy = _mm256_sub_ps(o->y, _mm256_set1_ps(m.y()));
  o->dz = _mm256_sub_ps(o->z, _mm256_set1_ps(m.z()));
  o->h = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(nx, o->dx), _mm256_mul_ps(ny, o->dy)), _mm256_mul_ps(nz, o->dz));
  o->qx = _mm256_sub_ps(o->dx, _mm256_mul_ps(o->h, nx));
  o->qy = _mm256_sub_ps(o->dy, _mm256_mul_ps(o->h, ny));
  o->qz = _mm256_sub_ps(o->dz, _mm256_mul_ps(o->h, nz));
  o->rho = _mm256_sqrt_ps(
      _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(o->qx, o->qx), _mm256_mul_ps(o->qy, o->qy)), _mm256_mul_ps(o->qz, o->qz)));
}

/// lane_tiny<PointLane>() in every lane.
__attribute__((target("avx2"))) inline __m256 avx2_tiny() {
  return _mm256_set1_ps(std::sqrt(std::numeric_limits<float>::min()));
}

}  // namespace detail
}  // namespace cpatch

#endif  // CPATCH_WIDE_KERNELS
