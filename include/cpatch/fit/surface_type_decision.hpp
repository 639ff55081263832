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
#include "cpatch/core/types.hpp"

namespace cpatch {

/// Chooses the type for canonical curvatures (|kx| <= |ky|) of a patch of
/// radius `radius` [m].
///
/// With `sigma` (the standard deviations of kx and ky) a patch is also a
/// plane when both curvatures are within `significance` sigmas of zero: on a
/// noisy flat wall a 4 cm patch measures |k| of a few 1/m that mean nothing.
/// The test is not applied to the cylindric and circular reductions: on a
/// truly elliptic patch whose smaller curvature is only a few sigmas from
/// zero (or from the larger one) it would zero a real curvature in a good
/// share of fits, which costs more accuracy than the simpler model gains.
template <typename S>
SurfaceType decide_surface_type(S kx, S ky, S radius, S tolerance, const Vec2<S>& sigma = Vec2<S>::Zero(),
                                S significance = S(0)) {
  auto small = [&](S k) { return std::abs(k) * radius < tolerance; };
  const bool noise_only = std::abs(kx) <= significance * sigma.x() && std::abs(ky) <= significance * sigma.y();
  if ((small(kx) && small(ky)) || noise_only) return SurfaceType::kPlane;
  if (small(kx)) return SurfaceType::kCylindricParaboloid;
  if (small(kx - ky)) return SurfaceType::kCircularParaboloid;
  // Signs compared directly (kx * ky can underflow in float); both are nonzero here.
  return (kx > S(0)) == (ky > S(0)) ? SurfaceType::kEllipticParaboloid : SurfaceType::kHyperbolicParaboloid;
}

/// The standard deviations of kx and ky for decide_surface_type, from their
/// variances in a fit's parameter covariance, scaled by the observed
/// scatter (the reduced chi-square `cost / (n - parameters)`), so that an
/// unknown or wrong covariance scale (no covariances given: unit weights)
/// does not decide the type. Zero, which turns the test off, when the fit
/// computed no covariance (`have_covariance` false) or has no redundant
/// points.
template <typename S>
Vec2<S> curvature_sigmas(bool have_covariance, S var_kx, S var_ky, S cost, int n, int parameters) {
  if (!have_covariance || n <= parameters) return Vec2<S>::Zero();
  const S chi2 = cost / S(n - parameters);
  return (chi2 * Vec2<S>(var_kx, var_ky)).cwiseMax(S(0)).cwiseSqrt();
}

}  // namespace cpatch
