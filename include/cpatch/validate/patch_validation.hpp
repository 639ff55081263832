#pragma once
/// \file
/// The verdict on one fitted patch (the paper's Step 9): residual, coverage,
/// curvature, with the numbers that explain it.
///
/// The verdict names the first failed test in that order; all the numbers
/// are computed either way so that callers can log or re-threshold them.
/// Allocation-free: describe() builds a message only when asked.

#include <cmath>
#include <cstdio>
#include <string>

#include "cpatch/validate/coverage.hpp"
#include "cpatch/validate/residual.hpp"
#include "cpatch/validate/validation_options.hpp"

namespace cpatch {

enum class PatchVerdict {
  kAccepted,
  kResidualTooLarge,
  kCoverageTooLow,
  kCurvatureTooHigh,
  kNoPoints,         ///< no finite point to judge by
  kInvalidOptions,
};

inline const char* to_string(PatchVerdict v) {
  switch (v) {
    case PatchVerdict::kAccepted: return "accepted";
    case PatchVerdict::kResidualTooLarge: return "residual_too_large";
    case PatchVerdict::kCoverageTooLow: return "coverage_too_low";
    case PatchVerdict::kCurvatureTooHigh: return "curvature_too_high";
    case PatchVerdict::kNoPoints: return "no_points";
    case PatchVerdict::kInvalidOptions: return "invalid_options";
  }
  return "unknown";
}

template <typename S>
struct PatchValidation {
  PatchVerdict verdict = PatchVerdict::kInvalidOptions;
  S residual = S(0);        ///< RMS distance to the surface [m]
  S coverage = S(0);        ///< covered share of the bound, [0, 1]
  S curvature_limit = S(0); ///< max_curvature_factor / neighbourhood radius [1/m]
  S max_curvature = S(0);   ///< largest |principal curvature| [1/m]
  int points = 0;           ///< finite points judged

  bool accepted() const { return verdict == PatchVerdict::kAccepted; }
  /// One line saying why (for logs and tools), e.g.
  /// "coverage_too_low: coverage 0.48 < 0.75".
  std::string describe(const ValidationOptions& o) const {
    auto num = [](double v) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.4g", v);
      return std::string(buf);
    };
    switch (verdict) {
      case PatchVerdict::kResidualTooLarge:
        return std::string(to_string(verdict)) + ": RMS residual " + num(residual) + " m > " + num(o.max_residual) + " m";
      case PatchVerdict::kCoverageTooLow:
        return std::string(to_string(verdict)) + ": coverage " + num(coverage) + " < " + num(o.min_coverage);
      case PatchVerdict::kCurvatureTooHigh:
        return std::string(to_string(verdict)) + ": |k| " + num(max_curvature) + " 1/m > " + num(curvature_limit) + " 1/m";
      case PatchVerdict::kNoPoints: return "no_points: no finite point to validate against";
      case PatchVerdict::kInvalidOptions: {
        std::string why;
        o.validate(&why);
        return "invalid_options: " + why;
      }
      case PatchVerdict::kAccepted: break;
    }
    return "accepted: residual " + num(residual) + " m, coverage " + num(coverage);
  }
};

/// Validates `patch` against the points it was fitted to (sensor frame).
template <typename S, typename P>
PatchValidation<S> validate_patch(const Patch<S>& patch, Span<const Vec3<P>> points, const ValidationOptions& o) {
  PatchValidation<S> v;
  if (!o.validate()) return v;
  const ResidualSummary<S> res = surface_residual(patch, points);
  v.points = res.points;
  if (res.points == 0) {
    v.verdict = PatchVerdict::kNoPoints;
    return v;
  }
  v.residual = res.rms;
  v.coverage = bound_coverage(patch, points, o).coverage;
  const S radius = o.neighbourhood_radius > 0 ? S(o.neighbourhood_radius) : patch.bound().circumradius();
  v.curvature_limit = S(o.max_curvature_factor) / radius;
  v.max_curvature = patch.surface().max_abs_curvature();
  if (!(v.residual <= S(o.max_residual))) {
    v.verdict = PatchVerdict::kResidualTooLarge;
  } else if (!(v.coverage >= S(o.min_coverage))) {
    v.verdict = PatchVerdict::kCoverageTooLow;
  } else if (!(v.max_curvature <= v.curvature_limit)) {
    v.verdict = PatchVerdict::kCurvatureTooHigh;
  } else {
    v.verdict = PatchVerdict::kAccepted;
  }
  return v;
}

}  // namespace cpatch
