#pragma once
/// \file
/// The outcome of one patch fit: a status that says what happened, the
/// numbers that explain it, and the patch with its uncertainty.

#include <string>

#include <Eigen/Core>

#include "cpatch/core/patch.hpp"

namespace cpatch {

enum class FitStatus {
  kConverged,         ///< a tolerance was met
  kMaxIterations,     ///< stopped at FitOptions::max_iterations; the patch is the best found
  kTooFewPoints,      ///< fewer finite points than FitOptions::min_points
  kDegenerate,        ///< no surface is determined: points identical or collinear, or the curvature runs away
                      ///< (FitOptions::max_curvature_ratio)
  kNonFiniteInput,    ///< no point with finite coordinates and covariance
  kInvalidOptions,    ///< FitOptions::validate failed; message says which field
  kNumericalFailure,  ///< the solve broke down (non-finite cost or singular system at the start)
};

inline const char* to_string(FitStatus s) {
  switch (s) {
    case FitStatus::kConverged: return "converged";
    case FitStatus::kMaxIterations: return "max_iterations";
    case FitStatus::kTooFewPoints: return "too_few_points";
    case FitStatus::kDegenerate: return "degenerate";
    case FitStatus::kNonFiniteInput: return "non_finite_input";
    case FitStatus::kInvalidOptions: return "invalid_options";
    case FitStatus::kNumericalFailure: return "numerical_failure";
  }
  return "unknown";
}

/// Layout of FitResult::covariance: (kx, ky, dx, dy, dz, cx, cy, cz) where
/// (dx, dy, dz) is a small rotation of the patch frame about its own axes
/// [rad] (R_true = R exp([d]x)) and (cx, cy, cz) the apex displacement in the
/// patch frame [m]. Parameters the fit held fixed have zero rows and columns.
enum CovarianceIndex { kCovKx = 0, kCovKy, kCovRotX, kCovRotY, kCovRotZ, kCovCx, kCovCy, kCovCz };

template <typename S>
struct FitResult {
  FitStatus status = FitStatus::kInvalidOptions;
  std::string message;  ///< empty on success; otherwise one line with the numbers

  Patch<S> patch;  ///< meaningful when ok()
  /// First-order covariance of the fitted parameters, (J^T W J)^-1 at the
  /// solution (see CovarianceIndex). When the solver verified its last step
  /// by the cost alone, J is that of the state one step before, a step whose
  /// predicted cost decrease was below sqrt(function_tolerance / 10) of the
  /// cost (far below a standard deviation in every parameter). It trusts the sensor model's scale;
  /// multiply by reduced_chi_square() to use the observed scatter instead.
  Eigen::Matrix<S, 8, 8> covariance = Eigen::Matrix<S, 8, 8>::Zero();

  int iterations = 0;     ///< Levenberg-Marquardt iterations (accepted and rejected steps computed)
  S initial_cost = S(0);  ///< sum of squared weighted residuals at the start (after the analytic initialisation)
  S final_cost = S(0);    ///< same at the solution
  int points_used = 0;    ///< points in the fit
  int points_skipped = 0; ///< non-finite points dropped plus points removed by subsampling
  int parameters = 0;     ///< free parameters of the final fit

  bool ok() const { return status == FitStatus::kConverged || status == FitStatus::kMaxIterations; }
  /// final_cost / (points - parameters): about 1 when the sensor model is right.
  S reduced_chi_square() const {
    return points_used > parameters ? final_cost / S(points_used - parameters) : S(0);
  }
};

}  // namespace cpatch
