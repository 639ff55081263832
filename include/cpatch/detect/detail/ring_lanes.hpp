#pragma once
/// \file
/// The per-point arithmetic of ring_statistics (ring_validation.hpp), a
/// step of points at a time: four in Eigen's float lanes (every target),
/// or eight where the CPU has AVX2 (chosen at run time, as the fit's
/// kernels are: fit/simd_level.hpp). The eight-lane step performs, lane
/// for lane, the four-lane step's operations in the same order, with the
/// same operand order of every max, correctly rounded square roots
/// (lane_sqrt) and no fused multiply-add (its target is "avx2" alone), so
/// each point gets the same values bit for bit and the ring tests decide
/// the same on every x86-64 machine. Not API.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "cpatch/core/span.hpp"
#include "cpatch/core/types.hpp"
#include "cpatch/detect/detail/avx2_point_lanes.hpp"
#include "cpatch/detect/detail/point_lanes.hpp"
#include "cpatch/detect/model_refinement.hpp"
#include "cpatch/fit/simd_level.hpp"

namespace cpatch {
namespace detail {

/// Points per step of the wide loop.
constexpr int kWideRingLanes = 8;

/// What the per-point arithmetic reads: the ring, the tolerances and the
/// bounds of the region, all in float as the lanes compute.
struct RingLaneConstants {
  Vec3f centre = Vec3f::Zero(), normal = Vec3f::UnitZ();
  float radius = 0, tube = 0;
  float sigmas = 0, floor = 0;  ///< a point's tolerance: sigmas * its sensor sigma + floor
  RefinementOptions sensor;     ///< its noise model gives the sensor sigma
  float below_h = 0, above_h = 0, above_rho = 0;  ///< the region: below_h <= h <= above_h, rho <= above_rho
};

/// One step's per-point values, lane j for point first + j: h along the
/// normal, q in the plane, rho = |q|, the torus residual e and the point's
/// tolerance.
struct RingLaneValues {
  float h[kWideRingLanes], qx[kWideRingLanes], qy[kWideRingLanes], qz[kWideRingLanes];
  float rho[kWideRingLanes], e[kWideRingLanes], tol[kWideRingLanes];
};

/// Points first .. first + 3 of `points` (a short last step repeats its
/// last point) through the ring arithmetic into `out`; false, and `out`
/// unwritten, when every lane lies outside the region. Precondition:
/// first < count.
EIGEN_ALWAYS_INLINE bool ring_lanes_four(Span<const Vec3f> points, std::size_t count, std::size_t first,
                                         const RingLaneConstants& k, RingLaneValues* out) {
  using Lane = PointLane;
  PointLanes p;
  load_point_lanes(points, nullptr, count, first, &p);
  CircleOffsets o;
  circle_offsets(p, k.centre, k.normal, &o);
  const Lane &h = o.h, &qx = o.qx, &qy = o.qy, &qz = o.qz, &rho = o.rho;
  if (every_lane_outside(h, k.below_h, k.above_h, rho, k.above_rho)) return false;
  const Lane er = rho - k.radius;
  const Lane dist = lane_sqrt(h * h + er * er);  // no overflow at these scales
  const Lane e = dist - k.tube;
  // The residual's gradient: from the nearest point of the centre circle
  // to p. (Without branches: at rho = 0, q = 0; a point exactly on the
  // centre circle gets g = 0.)
  const Lane radial = er / rho.max(lane_tiny<Lane>());
  const Lane safe_dist = dist.max(lane_tiny<Lane>());
  const Lane gx = (h * k.normal.x() + radial * qx) / safe_dist;
  const Lane gy = (h * k.normal.y() + radial * qy) / safe_dist;
  const Lane gz = (h * k.normal.z() + radial * qz) / safe_dist;
  const Lane tol = k.sigmas * lane_sqrt(k.sensor.variance(p.x, p.y, p.z, gx, gy, gz)) + k.floor;
  Lane::Map(out->h) = h;
  Lane::Map(out->qx) = qx;
  Lane::Map(out->qy) = qy;
  Lane::Map(out->qz) = qz;
  Lane::Map(out->rho) = rho;
  Lane::Map(out->e) = e;
  Lane::Map(out->tol) = tol;
  return true;
}

#if CPATCH_WIDE_KERNELS

/// Points first .. first + 7 of `points` (a short last step repeats its
/// last point, as load_point_lanes does) through the ring arithmetic into
/// `out`; false, and `out` unwritten, when every lane lies outside the
/// region. Precondition: first < count.
__attribute__((target("avx2"))) inline bool ring_lanes_avx2(Span<const Vec3f> points, std::size_t count,
                                                            std::size_t first, const RingLaneConstants& k,
                                                            RingLaneValues* out) {
  Avx2CircleOffsets o;
  avx2_circle_offsets(points, nullptr, count, first, k.centre, k.normal, &o);
  const __m256 &x = o.x, &y = o.y, &z = o.z, &h = o.h, &qx = o.qx, &qy = o.qy, &qz = o.qz, &rho = o.rho;
  const __m256 nx = _mm256_set1_ps(k.normal.x()), ny = _mm256_set1_ps(k.normal.y()), nz = _mm256_set1_ps(k.normal.z());
  // Eigen's a.max(b) is _mm_max_ps(b, a), the lane's own value when either is NaN.
  const __m256 tiny = avx2_tiny();
  // every_lane_outside
  const __m256 outside =
      _mm256_or_ps(_mm256_or_ps(_mm256_cmp_ps(h, _mm256_set1_ps(k.below_h), _CMP_LT_OQ),
                                _mm256_cmp_ps(_mm256_set1_ps(k.above_h), h, _CMP_LT_OQ)),
                   _mm256_cmp_ps(_mm256_set1_ps(k.above_rho), rho, _CMP_LT_OQ));
  if (_mm256_movemask_ps(outside) == 0xff) return false;
  // ring_statistics' residual, gradient and tolerance
  const __m256 er = _mm256_sub_ps(rho, _mm256_set1_ps(k.radius));
  const __m256 dist = _mm256_sqrt_ps(_mm256_add_ps(_mm256_mul_ps(h, h), _mm256_mul_ps(er, er)));
  const __m256 e = _mm256_sub_ps(dist, _mm256_set1_ps(k.tube));
  const __m256 radial = _mm256_div_ps(er, _mm256_max_ps(tiny, rho));
  const __m256 safe_dist = _mm256_max_ps(tiny, dist);
  const __m256 gx = _mm256_div_ps(_mm256_add_ps(_mm256_mul_ps(h, nx), _mm256_mul_ps(radial, qx)), safe_dist);
  const __m256 gy = _mm256_div_ps(_mm256_add_ps(_mm256_mul_ps(h, ny), _mm256_mul_ps(radial, qy)), safe_dist);
  const __m256 gz = _mm256_div_ps(_mm256_add_ps(_mm256_mul_ps(h, nz), _mm256_mul_ps(radial, qz)), safe_dist);
  // RefinementOptions::variance<float lanes>
  const __m256 zc = _mm256_max_ps(_mm256_set1_ps(1e-3f), z);
  const __m256 range2 = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(x, x), _mm256_mul_ps(y, y)), _mm256_mul_ps(z, z));
  const __m256 sa = _mm256_mul_ps(_mm256_mul_ps(_mm256_set1_ps(float(k.sensor.axial_sigma_per_m2)), zc), zc);
  const __m256 sl = _mm256_mul_ps(_mm256_set1_ps(float(k.sensor.lateral_sigma_per_m)), zc);
  const __m256 gp = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(gx, x), _mm256_mul_ps(gy, y)), _mm256_mul_ps(gz, z));
  const __m256 c2 = _mm256_div_ps(_mm256_mul_ps(gp, gp), _mm256_max_ps(tiny, range2));
  const __m256 variance =
      _mm256_add_ps(_mm256_mul_ps(sl, sl), _mm256_mul_ps(_mm256_sub_ps(_mm256_mul_ps(sa, sa), _mm256_mul_ps(sl, sl)), c2));
  const __m256 tol = _mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(k.sigmas), _mm256_sqrt_ps(variance)), _mm256_set1_ps(k.floor));
  _mm256_storeu_ps(out->h, h);
  _mm256_storeu_ps(out->qx, qx);
  _mm256_storeu_ps(out->qy, qy);
  _mm256_storeu_ps(out->qz, qz);
  _mm256_storeu_ps(out->rho, rho);
  _mm256_storeu_ps(out->e, e);
  _mm256_storeu_ps(out->tol, tol);
  return true;
}

#endif  // CPATCH_WIDE_KERNELS

}  // namespace detail
}  // namespace cpatch
