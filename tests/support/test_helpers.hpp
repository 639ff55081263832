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
