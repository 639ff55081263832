#pragma once
/// \file
/// The scale-aware choice among the paraboloid family (step 4 of the fit).
///
/// The references compare curvatures with an absolute tolerance (0.1 or 1.0
/// 1/m), which calls a 2 cm bump a plane and a 2 m wall curved depending on
/// nothing but units. Here a curvature k is negligible when |k| r is below a
/// dimensionless tolerance, r being the patch radius: |k| r / 2 is the height
/// the curvature raises at the patch edge, in units of r.

#include <cmath>

#include "cpatch/core/surface.hpp"

namespace cpatch {

/// Chooses the type for canonical curvatures (|kx| <= |ky|) of a patch of
/// radius `radius` [m].
template <typename S>
SurfaceType decide_surface_type(S kx, S ky, S radius, S tolerance) {
  const S ax = std::abs(kx) * radius, ay = std::abs(ky) * radius;
  if (ay < tolerance) return SurfaceType::kPlane;  // |kx| <= |ky|: both negligible
  if (ax < tolerance) return SurfaceType::kCylindricParaboloid;
  if (std::abs(kx - ky) * radius < tolerance) return SurfaceType::kCircularParaboloid;
  return kx * ky > S(0) ? SurfaceType::kEllipticParaboloid : SurfaceType::kHyperbolicParaboloid;
}

}  // namespace cpatch
