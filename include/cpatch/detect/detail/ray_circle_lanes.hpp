#pragma once
/// \file
/// RANSAC's circle score (RayCircleModel::squared_distance, cluster_models.hpp)
/// on eight points at once, for CPUs with AVX2 (chosen at run time: see
/// ring_lanes.hpp, whose rules it follows). Lane for lane it performs the
/// four-lane score's operations in the same order, with the same operand
/// order of every max, correctly rounded square roots and no fused
/// multiply-add, so every point gets the same score bit for bit and
/// RANSAC picks the same circles on every x86-64 machine. Not API.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "cpatch/core/span.hpp"
#include "cpatch/core/types.hpp"
#include "cpatch/detect/detail/avx2_point_lanes.hpp"
#include "cpatch/fit/simd_level.hpp"

namespace cpatch {
namespace detail {

/// What the score reads, in float as the lanes compute.
struct RayCircleLaneConstants {
  Vec3f centre = Vec3f::Zero(), normal = Vec3f::UnitZ();
  float radius = 0;
  float inv_lateral2 = 1, inv_axial2 = 1;  ///< 1 / tolerance^2 across / along the ray
};

#if CPATCH_WIDE_KERNELS

/// The squared scores of points first .. first + 7 (through `index` when
/// given: points[index[k]]; a short last step repeats its last point) into
/// `out`. Precondition: first < count.
__attribute__((target("avx2"))) inline void ray_circle_scores_avx2(Span<const Vec3f> points, const std::uint32_t* index,
                                                                   std::size_t count, std::size_t first,
                                                                   const RayCircleLaneConstants& k, float* out) {
  Avx2CircleOffsets o;
  avx2_circle_offsets(points, index, count, first, k.centre, k.normal, &o);
  const __m256 &x = o.x, &y = o.y, &z = o.z, &dx = o.dx, &dy = o.dy, &dz = o.dz, &qx = o.qx, &qy = o.qy, &qz = o.qz;
  // lane_max(a, b) is Eigen's a.max(b), _mm_max_ps(b, a).
  const __m256 tiny = avx2_tiny();
  const __m256 rho = o.rho;
  const __m256 to_circle = _mm256_div_ps(_mm256_set1_ps(k.radius), _mm256_max_ps(tiny, rho));
  const __m256 ex = _mm256_sub_ps(dx, _mm256_mul_ps(to_circle, qx));
  const __m256 ey = _mm256_sub_ps(dy, _mm256_mul_ps(to_circle, qy));
  const __m256 ez = _mm256_sub_ps(dz, _mm256_mul_ps(to_circle, qz));
  const __m256 range2 = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(x, x), _mm256_mul_ps(y, y)), _mm256_mul_ps(z, z));
  const __m256 e_x = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(ex, x), _mm256_mul_ps(ey, y)), _mm256_mul_ps(ez, z));
  const __m256 along2 = _mm256_div_ps(_mm256_mul_ps(e_x, e_x), _mm256_max_ps(tiny, range2));
  const __m256 e2 = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(ex, ex), _mm256_mul_ps(ey, ey)), _mm256_mul_ps(ez, ez));
  const __m256 across2 = _mm256_max_ps(_mm256_setzero_ps(), _mm256_sub_ps(e2, along2));
  _mm256_storeu_ps(out, _mm256_add_ps(_mm256_mul_ps(across2, _mm256_set1_ps(k.inv_lateral2)),
                                      _mm256_mul_ps(along2, _mm256_set1_ps(k.inv_axial2))));
}

#endif  // CPATCH_WIDE_KERNELS

}  // namespace detail
}  // namespace cpatch
