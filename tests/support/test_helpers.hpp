#pragma once
// Small helpers several test files share (one definition, so that a unity
// build, which compiles a target's test files as one translation unit, sees
// each name once).

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "cpatch/core/patch.hpp"
#include "cpatch/core/types.hpp"

namespace cpatch::testing {

/// Every surface type, for tests that cover them all.
inline constexpr SurfaceType kAllSurfaceTypes[] = {
    SurfaceType::kPlane,          SurfaceType::kEllipticParaboloid, SurfaceType::kHyperbolicParaboloid,
    SurfaceType::kCylindricParaboloid, SurfaceType::kCircularParaboloid, SurfaceType::kSphere,
    SurfaceType::kCircularCylinder};

/// The upper median (the middle element; of an even count, the upper one of the two).
inline double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

/// The angle between two vectors [rad], accurate near 0 and pi.
inline double angle_between(const Vec3d& a, const Vec3d& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

/// The angle between two lines (vectors up to sign) [deg], in [0, 90].
inline double axis_angle_deg(const Vec3d& a, const Vec3d& b) {
  return std::acos(std::min(1.0, std::abs(a.dot(b)) / (a.norm() * b.norm()))) * 180.0 / kPi<double>;
}

/// "surface + bound", for test failure messages.
template <typename S>
std::string describe(const Patch<S>& p) {
  return std::string(to_string(p.surface().type())) + " + " + to_string(p.bound().type());
}

}  // namespace cpatch::testing

// Exact agreement of two paths that evaluate the same expressions (lanes
// against one point, one call site against another), where the compiler
// cannot fuse a * b + c into one rounding. Where it can (__FP_FAST_FMA: a
// -march=native build on an FMA machine, CPATCH_NATIVE) it fuses at each
// call site by its own choice, so there the two agree to rounding only: a
// relative 1e-12 of the larger of |b| and `scale`.
#if defined(__FP_FAST_FMA)
#define CPATCH_ASSERT_SAME_ROUNDING(a, b, scale) \
  ASSERT_NEAR(a, b, 1e-12 * std::max(std::abs(double(b)), double(scale)))
#define CPATCH_ASSERT_SAME_ROUNDING_MATRIX(a, b) ASSERT_TRUE((a).isApprox(b, 1e-12)) << (a) << "\nagainst\n" << (b)
#else
#define CPATCH_ASSERT_SAME_ROUNDING(a, b, scale) ASSERT_EQ(a, b)
#define CPATCH_ASSERT_SAME_ROUNDING_MATRIX(a, b) ASSERT_EQ(a, b)
#endif
