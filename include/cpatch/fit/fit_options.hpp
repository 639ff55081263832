#pragma once
/// \file
/// Configuration of the patch fit (plane initialisation, weighted
/// Levenberg-Marquardt, type decision, boundary). One aggregate for float and
/// double fits; `validate()` names the bad field, its value and the range.

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "cpatch/core/bound.hpp"
#include "cpatch/core/surface.hpp"
#include "cpatch/core/types.hpp"

namespace cpatch {

/// What each point contributes to the cost (before weighting by its covariance).
enum class ResidualKind {
  /// f = kx x^2 + ky y^2 + kz z^2 - 2 z in the patch frame, divided by its
  /// first-order standard deviation sqrt(grad f^T Sigma grad f): a Sampson
  /// distance in units of sigma. Cheap, with an exact analytic Jacobian.
  kAlgebraic,
  /// The exact signed Euclidean distance to the surface, divided by the
  /// point's standard deviation along the surface normal. More accurate far
  /// from the apex; several times slower (one closest-point solve per point).
  kGeometric,
};

/// Robust loss on the weighted residual r (in sigmas); `robust_scale` is the
/// knee. None is least squares.
enum class RobustLoss { kNone, kHuber, kCauchy };

/// Degrees of freedom of the apex.
enum class CentreMode {
  /// The apex moves only along the normal line through the weighted centroid
  /// (the well-posed 6-parameter form of the references).
  kOnNormalLine,
  /// The apex moves freely in 3D (8 parameters), from the normal-line fit:
  /// the type is decided there, then the apex is released and refined on
  /// the geometric residual whatever `residual` says (the algebraic one's
  /// minimum slides a free apex over the surface). Directions along which
  /// the surface is invariant (in-plane for planes, along a cylinder's axis)
  /// are held fixed. An apex that ends outside the points gives kDegenerate.
  /// The Ceres backend does not offer it.
  kFree,
};

inline const char* to_string(ResidualKind k) { return k == ResidualKind::kAlgebraic ? "algebraic" : "geometric"; }
inline const char* to_string(RobustLoss l) {
  return l == RobustLoss::kNone ? "none" : l == RobustLoss::kHuber ? "huber" : "cauchy";
}

struct FitOptions {
  ResidualKind residual = ResidualKind::kAlgebraic;
  RobustLoss robust_loss = RobustLoss::kNone;
  double robust_scale = 3.0;  ///< knee of the robust loss, in residual sigmas (> 0)
  CentreMode centre = CentreMode::kOnNormalLine;

  /// Force a surface type; nullopt chooses among the paraboloid family
  /// (plane, elliptic, hyperbolic, cylindric, circular) by the scale-aware
  /// rule below. Spheres and circular cylinders are only fitted when forced.
  std::optional<SurfaceType> surface_type;
  /// Force a bound type; nullopt takes the references' pairing: ellipse for
  /// elliptic/hyperbolic and planes, circle for circular paraboloids and
  /// spheres, rectangle for cylindric surfaces. A convex quad needs a plane.
  std::optional<BoundType> bound_type;

  /// Scale-aware type decision: a curvature (or a curvature difference) k
  /// counts as zero when |k| * r < type_tolerance, with r the patch's radius
  /// estimated from the points. |k| r is twice the height the curvature
  /// raises at the patch edge, in units of the patch radius; 0.02 means
  /// 0.4 mm at the edge of a 4 cm patch. Dimensionless, in [0, 1].
  double type_tolerance = 0.02;
  /// A patch is also a plane while both curvatures are within this many of
  /// their standard deviations (from the fit's covariance, scaled by the
  /// observed scatter) of zero, so sensor noise does not make a flat wall
  /// "curved". 0 turns the statistical test off. Needs compute_covariance.
  double type_significance = 2.0;

  /// The fit keeps |k| r <= max_curvature_ratio for both curvatures, with r
  /// the patch radius the points span: a curvature radius below a tenth of
  /// the patch is a needle, not a patch these points describe. The
  /// algebraic cost has such a limit: as |k| grows each point's residual
  /// tends to its distance from the axis over 2, which undercuts the true
  /// minimum once the noise nears a quarter of the patch radius. A fit that
  /// runs into the limit ends kDegenerate. (Validation's curvature limit,
  /// ValidationOptions::max_curvature_factor, is far tighter.) > 0.
  double max_curvature_ratio = 10.0;

  /// Fraction of a Gaussian the fitted boundary contains, in (0, 1).
  double bound_containment = 0.95;

  int min_points = 10;   ///< fewer finite points -> kTooFewPoints (>= 6 for the 6-parameter fit)
  int max_points = 256;  ///< more finite points are subsampled with a fixed stride (deterministic)

  /// Points whose spread across their second principal direction is below
  /// this fraction of the spread along the first are collinear (kDegenerate).
  double min_spread_ratio = 1e-3;

  /// The normal of the fitted patch is oriented toward this point (sensor frame).
  Vec3d viewpoint = Vec3d::Zero();

  // Levenberg-Marquardt (Marquardt scaling J^T J + lambda diag(J^T J)).
  int max_iterations = 50;             ///< >= 1
  double initial_lambda = 1e-3;        ///< > 0
  double lambda_factor = 10.0;         ///< > 1
  /// Stop when the relative cost decrease (actual, or predicted for the next
  /// step) is below this. The cost is a chi-square, so 1e-6 of it moves the
  /// parameters by far less than their standard deviation.
  double function_tolerance = 1e-6;
  double parameter_tolerance = 1e-10;  ///< stop when every step is below this, relative to its scale

  bool compute_covariance = true;  ///< fill FitResult::covariance (one 8x8 inverse)

  /// True when every field is in range; otherwise false with `why` naming
  /// the field, its value and what was expected.
  bool validate(std::string* why = nullptr) const {
    auto fail = [&](const char* field, double value, const std::string& expected) {
      // %g, not std::to_string: 1e-9 must not print as 0.000000, nor 3 as 3.000000.
      char text[32];
      std::snprintf(text, sizeof text, "%.9g", value);
      if (why) *why = std::string("FitOptions.") + field + " = " + text + ", expected " + expected;
      return false;
    };
    if (!(std::isfinite(robust_scale) && robust_scale > 0)) return fail("robust_scale", robust_scale, "> 0");
    if (!(type_tolerance >= 0 && type_tolerance <= 1)) return fail("type_tolerance", type_tolerance, "in [0, 1]");
    if (!(type_significance >= 0 && std::isfinite(type_significance)))
      return fail("type_significance", type_significance, ">= 0");
    if (!(std::isfinite(max_curvature_ratio) && max_curvature_ratio > 0))
      return fail("max_curvature_ratio", max_curvature_ratio, "> 0");
    if (!(bound_containment > 0 && bound_containment < 1))
      return fail("bound_containment", bound_containment, "in (0, 1)");
    if (min_points < 6) return fail("min_points", min_points, ">= 6");
    if (max_points < min_points) return fail("max_points", max_points, ">= min_points = " + std::to_string(min_points));
    if (!(min_spread_ratio >= 0 && min_spread_ratio < 1)) return fail("min_spread_ratio", min_spread_ratio, "in [0, 1)");
    if (!viewpoint.allFinite()) {
      if (why) {
        *why = "FitOptions.viewpoint = (" + std::to_string(viewpoint.x()) + ", " + std::to_string(viewpoint.y()) + ", " +
               std::to_string(viewpoint.z()) + "), expected finite coordinates";
      }
      return false;
    }
    if (max_iterations < 1) return fail("max_iterations", max_iterations, ">= 1");
    if (!(std::isfinite(initial_lambda) && initial_lambda > 0)) return fail("initial_lambda", initial_lambda, "> 0");
    if (!(std::isfinite(lambda_factor) && lambda_factor > 1)) return fail("lambda_factor", lambda_factor, "> 1");
    if (!(function_tolerance >= 0 && function_tolerance < 1))
      return fail("function_tolerance", function_tolerance, "in [0, 1)");
    if (!(parameter_tolerance >= 0 && parameter_tolerance < 1))
      return fail("parameter_tolerance", parameter_tolerance, "in [0, 1)");
    if (surface_type && static_cast<int>(*surface_type) >= kSurfaceTypeCount)
      return fail("surface_type", static_cast<int>(*surface_type), "a SurfaceType");
    if (bound_type && static_cast<int>(*bound_type) >= kBoundTypeCount)
      return fail("bound_type", static_cast<int>(*bound_type), "a BoundType");
    if (bound_type == BoundType::kConvexQuad && surface_type != SurfaceType::kPlane) {
      if (why) *why = "FitOptions.bound_type = quad needs surface_type = plane";
      return false;
    }
    return true;
  }
};

}  // namespace cpatch
