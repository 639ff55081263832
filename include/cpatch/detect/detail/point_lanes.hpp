#pragma once
/// \file
/// Several points at once in the lanes of an Eigen array, for Method I's
/// per-point loops: the ring tests (ring_validation.hpp), the tube
/// estimate (model_refinement.hpp) and RANSAC's circle scoring
/// (cluster_models.hpp). They compare offsets of millimetres against
/// tolerances of millimetres, so single precision is enough (float's
/// 1.2e-7 at 3 m is 0.4 um), and float lanes do twice the work per
/// instruction of double ones. Every lane does the same operations, so a
/// point gets the same result in any lane or alone. Not API.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include <Eigen/Core>

#include "cpatch/core/span.hpp"
#include "cpatch/core/types.hpp"

namespace cpatch {
namespace detail {

/// Code on a lane type T runs on one double, or on several points at once
/// in the lanes of an Eigen array (PointLanes); S is its scalar.
template <typename T>
struct LaneScalar {
  using type = typename T::Scalar;
};
template <>
struct LaneScalar<double> {
  using type = double;
};

/// max(a, b) of a value or of each lane.
inline double lane_max(double a, double b) { return std::max(a, b); }
template <typename Derived>
typename Derived::PlainObject lane_max(const Eigen::ArrayBase<Derived>& a, typename Derived::Scalar b) {
  return a.max(b);
}

/// A floor for divisors that can vanish: the square root of the smallest
/// normal value of T's scalar (1e-19 for float, 1e-154 for double), so a
/// quotient of any length under 1e19 stays finite. In variance() it is
/// the floor of a squared range, which is 0 or above 1e-90 for float
/// coordinates: double's floor gives the same results as 1e-300 did.
template <typename T>
typename LaneScalar<T>::type lane_tiny() {
  using S = typename LaneScalar<T>::type;
  return std::sqrt(std::numeric_limits<S>::min());
}

/// Points per step of the loops: one SSE register of floats, the width
/// every x86-64 and ARMv8 build has.
constexpr int kPointLanes = 4;
using PointLane = Eigen::Array<float, kPointLanes, 1>;

/// The square root of each lane, correctly rounded: the value std::sqrt
/// gives, on every CPU. Eigen's own float sqrt (with EIGEN_FAST_MATH, its
/// default) is an rsqrtps estimate and one Newton step: 38 % of its results
/// miss the rounded root by a bit, and the estimate's bits differ between
/// CPU vendors, so the ring tests' decisions at their edges would too.
EIGEN_ALWAYS_INLINE PointLane lane_sqrt(const PointLane& x) {
#if defined(EIGEN_VECTORIZE_SSE)
  static_assert(kPointLanes == 4, "one SSE register");
  PointLane out;
  _mm_storeu_ps(out.data(), _mm_sqrt_ps(_mm_loadu_ps(x.data())));
  return out;
#else
  return x.unaryExpr([](float v) { return std::sqrt(v); });
#endif
}
inline double lane_sqrt(double x) { return std::sqrt(x); }

/// The coordinates of kPointLanes points, one point per lane.
struct PointLanes {
  PointLane x, y, z;
};

/// Points first .. first + kPointLanes - 1 of `points` (through `index`
/// when given: points[index[k]]) into the lanes. A short last step repeats
/// its last point, so no lane computes on a point that is not there; the
/// caller reads only the lanes below valid_lanes(). Precondition:
/// first < count <= points.size() (or the index's length). The lanes are built
/// whole, in registers: writing them lane by lane through memory and
/// reading them back as one vector stalls on store forwarding (RANSAC's
/// scoring took twice as long).
EIGEN_ALWAYS_INLINE void load_point_lanes(Span<const Vec3f> points, const std::uint32_t* index, std::size_t count,
                                          std::size_t first, PointLanes* out) {
  static_assert(kPointLanes == 4, "load_point_lanes gathers four points");
  const std::size_t last = count - 1;
  const auto at = [&](std::size_t k) -> const Vec3f& { return points[index ? index[std::min(k, last)] : std::min(k, last)]; };
  const Vec3f &p0 = at(first), &p1 = at(first + 1), &p2 = at(first + 2), &p3 = at(first + 3);
  out->x = PointLane(p0.x(), p1.x(), p2.x(), p3.x());
  out->y = PointLane(p0.y(), p1.y(), p2.y(), p3.y());
  out->z = PointLane(p0.z(), p1.z(), p2.z(), p3.z());
}

/// Lanes of the step from `first` that hold points of the `count`.
inline int valid_lanes(std::size_t count, std::size_t first) {
  return int(std::min<std::size_t>(kPointLanes, count - first));
}

/// Whether every lane fails lo <= x <= hi or y <= y_max, in packets
/// (Eigen 3.4's array comparisons go lane by lane through memory). A NaN
/// lane fails no comparison, so it is never outside.
EIGEN_ALWAYS_INLINE bool every_lane_outside(const PointLane& x, float lo, float hi, const PointLane& y, float y_max) {
  namespace ei = Eigen::internal;
  using Packet = ei::find_best_packet<float, kPointLanes>::type;  // the packet Eigen gives PointLane
  constexpr int kStep = ei::unpacket_traits<Packet>::size;
  static_assert(kPointLanes % kStep == 0, "a PointLane holds whole packets");
  for (int i = 0; i < kPointLanes; i += kStep) {
    const Packet px = ei::ploadu<Packet>(x.data() + i), py = ei::ploadu<Packet>(y.data() + i);
    const Packet outside = ei::por(ei::por(ei::pcmp_lt(px, ei::pset1<Packet>(lo)), ei::pcmp_lt(ei::pset1<Packet>(hi), px)),
                                   ei::pcmp_lt(ei::pset1<Packet>(y_max), py));
    if (ei::predux_any(ei::pandnot(ei::ptrue(outside), outside))) return false;
  }
  return true;
}

/// Each lane's offsets from a circle (centre m, unit normal n): h along
/// the normal, q in its plane, rho = |q| (Vec3d's summation order).
struct CircleOffsets {
  PointLane h, qx, qy, qz, rho;
};
EIGEN_ALWAYS_INLINE void circle_offsets(const PointLanes& p, const Vec3f& m, const Vec3f& n, CircleOffsets* out) {
  const PointLane dx = p.x - m.x(), dy = p.y - m.y(), dz = p.z - m.z();
  out->h = (n.x() * dx + n.y() * dy) + n.z() * dz;
  out->qx = dx - out->h * n.x();
  out->qy = dy - out->h * n.y();
  out->qz = dz - out->h * n.z();
  out->rho = lane_sqrt((out->qx * out->qx + out->qy * out->qy) + out->qz * out->qz);
}

}  // namespace detail
}  // namespace cpatch
