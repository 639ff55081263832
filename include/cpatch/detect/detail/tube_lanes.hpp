#pragma once
/// \file
/// The per-point arithmetic of lateral_tube_radius (model_refinement.hpp),
/// a step of points at a time: four in Eigen lanes, or, where the CPU has
/// AVX2, eight in one target("avx2") step that performs the same
/// operations in the same order, without fused multiply-adds, so every
/// lane gets the four-lane value bit for bit (as ring_lanes.hpp does for
/// the ring tests). Not API.

#include <cstddef>

#include "cpatch/core/span.hpp"
#include "cpatch/core/types.hpp"
#include "cpatch/detect/detail/avx2_point_lanes.hpp"
#include "cpatch/detect/detail/point_lanes.hpp"

namespace cpatch {
namespace detail {

/// Points per step of the wide loop.
constexpr int kWideTubeLanes = 8;

/// One step's per-point values, lane j for point first + j: q (the offset
/// in the ring's plane) and rho = |q|; e, the offset from the nearest point
/// of the centre circle along the direction across both the viewing ray and
/// the ring; across2, the squared norm of that direction before it is made
/// a unit vector, and range2, the point's squared range (their ratio says
/// how far the tube runs from the ray).
struct TubeLaneValues {
  float qx[kWideTubeLanes], qy[kWideTubeLanes], qz[kWideTubeLanes], rho[kWideTubeLanes];
  float e[kWideTubeLanes], across2[kWideTubeLanes], range2[kWideTubeLanes];
};

/// Points first .. first + 3 of `points` (a short last step repeats its
/// last point) against the circle (centre c, unit normal n, radius) into
/// `out`. Precondition: first < count.
EIGEN_ALWAYS_INLINE void tube_lanes_four(Span<const Vec3f> points, std::size_t count, std::size_t first, const Vec3f& c,
                                         const Vec3f& n, float radius, TubeLaneValues* out) {
  using Lane = PointLane;
  PointLanes p;
  load_point_lanes(points, nullptr, count, first, &p);
  CircleOffsets o;
  circle_offsets(p, c, n, &o);
  const Lane &px = p.x, &py = p.y, &pz = p.z, &qx = o.qx, &qy = o.qy, &qz = o.qz, &rho = o.rho;
  const Lane inv_rho = 1.0f / rho;
  const Lane to_nearest = radius * inv_rho;
  const Lane nx = c.x() + to_nearest * qx, ny = c.y() + to_nearest * qy, nz = c.z() + to_nearest * qz;
  const Lane ux = qx * inv_rho, uy = qy * inv_rho, uz = qz * inv_rho;
  const Lane tx = n.y() * uz - n.z() * uy, ty = n.z() * ux - n.x() * uz, tz = n.x() * uy - n.y() * ux;
  // across = p x tangent / |p|, unit after dividing by its norm: one
  // square root where normalising p and then `across` took two.
  const Lane ax = py * tz - pz * ty, ay = pz * tx - px * tz, az = px * ty - py * tx;
  const Lane across2 = (ax * ax + ay * ay) + az * az;
  Lane::Map(out->range2) = (px * px + py * py) + pz * pz;
  Lane::Map(out->e) = (((px - nx) * ax + (py - ny) * ay) + (pz - nz) * az) / lane_sqrt(across2);
  Lane::Map(out->across2) = across2;
  Lane::Map(out->qx) = qx;
  Lane::Map(out->qy) = qy;
  Lane::Map(out->qz) = qz;
  Lane::Map(out->rho) = rho;
}

#if CPATCH_WIDE_KERNELS

/// As tube_lanes_four for points first .. first + 7. Eigen's `s * lane`
/// multiplies as `lane * s` and `s + lane` adds as `lane + s` do: the
/// operand order of a product or a sum does not change its bits.
__attribute__((target("avx2"))) inline void tube_lanes_avx2(Span<const Vec3f> points, std::size_t count,
                                                            std::size_t first, const Vec3f& c, const Vec3f& n,
                                                            float radius, TubeLaneValues* out) {
  Avx2CircleOffsets o;
  avx2_circle_offsets(points, nullptr, count, first, c, n, &o);
  const __m256 &px = o.x, &py = o.y, &pz = o.z, &qx = o.qx, &qy = o.qy, &qz = o.qz, &rho = o.rho;
  const __m256 cnx = _mm256_set1_ps(n.x()), cny = _mm256_set1_ps(n.y()), cnz = _mm256_set1_ps(n.z());
  const __m256 inv_rho = _mm256_div_ps(_mm256_set1_ps(1.0f), rho);
  const __m256 to_nearest = _mm256_mul_ps(_mm256_set1_ps(radius), inv_rho);
  const __m256 nx = _mm256_add_ps(_mm256_set1_ps(c.x()), _mm256_mul_ps(to_nearest, qx));
  const __m256 ny = _mm256_add_ps(_mm256_set1_ps(c.y()), _mm256_mul_ps(to_nearest, qy));
  const __m256 nz = _mm256_add_ps(_mm256_set1_ps(c.z()), _mm256_mul_ps(to_nearest, qz));
  const __m256 ux = _mm256_mul_ps(qx, inv_rho), uy = _mm256_mul_ps(qy, inv_rho), uz = _mm256_mul_ps(qz, inv_rho);
  const __m256 tx = _mm256_sub_ps(_mm256_mul_ps(cny, uz), _mm256_mul_ps(cnz, uy));
  const __m256 ty = _mm256_sub_ps(_mm256_mul_ps(cnz, ux), _mm256_mul_ps(cnx, uz));
  const __m256 tz = _mm256_sub_ps(_mm256_mul_ps(cnx, uy), _mm256_mul_ps(cny, ux));
  const __m256 ax = _mm256_sub_ps(_mm256_mul_ps(py, tz), _mm256_mul_ps(pz, ty));
  const __m256 ay = _mm256_sub_ps(_mm256_mul_ps(pz, tx), _mm256_mul_ps(px, tz));
  const __m256 az = _mm256_sub_ps(_mm256_mul_ps(px, ty), _mm256_mul_ps(py, tx));
  const __m256 across2 = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(ax, ax), _mm256_mul_ps(ay, ay)), _mm256_mul_ps(az, az));
  const __m256 range2 = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(px, px), _mm256_mul_ps(py, py)), _mm256_mul_ps(pz, pz));
  const __m256 along = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(_mm256_sub_ps(px, nx), ax),
                                                   _mm256_mul_ps(_mm256_sub_ps(py, ny), ay)),
                                     _mm256_mul_ps(_mm256_sub_ps(pz, nz), az));
  _mm256_storeu_ps(out->range2, range2);
  _mm256_storeu_ps(out->e, _mm256_div_ps(along, _mm256_sqrt_ps(across2)));
  _mm256_storeu_ps(out->across2, across2);
  _mm256_storeu_ps(out->qx, qx);
  _mm256_storeu_ps(out->qy, qy);
  _mm256_storeu_ps(out->qz, qz);
  _mm256_storeu_ps(out->rho, rho);
}

#endif  // CPATCH_WIDE_KERNELS

}  // namespace detail
}  // namespace cpatch
