#pragma once
/// \file
/// Step 9 as a refinement stage: drop the patches whose fit residual is too
/// large or whose points do not cover most of the bound.
///
/// It re-thresholds the numbers the localization computed
/// (Candidate::validation.residual and .coverage) rather than reusing the
/// verdict: Step 9 judges residual and coverage only, while the verdict also
/// applies validate/'s curvature sanity limit (|k| <= 1.5 / r), which on a
/// valve ring with r close to the tube radius would reject the very patches
/// Step 11 is about. Curvature is CurvatureStage's business.
///
/// A fixed residual limit fits one range only: a Kinect's depth noise is
/// about 4 mm at 1 m and grows with the square of the depth (1.6 cm at 2 m,
/// 3.6 cm at 3 m), so 1 cm rejects every honest patch beyond about 1.6 m.
/// With RefineContext::sensor set, the limit at a patch is the larger of
/// max_residual and max_residual_sigmas times the sensor's standard
/// deviation along the patch normal at the patch centre (sqrt(n^T C n), C the
/// point covariance there): the RMS distance of noisy points to the true
/// surface is about that standard deviation.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "cpatch/refine/candidate.hpp"
#include "cpatch/refine/refine_context.hpp"

namespace cpatch {

struct ValidationStageOptions {
  /// Largest RMS Euclidean distance of the points to the surface [m]
  /// (ValidationOptions' default: 0.2 x a 5 cm neighbourhood radius).
  double max_residual = 0.01;
  /// Smallest covered fraction of the bound, in [0, 1] (reference 0.75).
  double min_coverage = 0.75;
  /// With RefineContext::sensor: the limit is at least this many noise
  /// standard deviations along the normal, in [0, 100] (0: max_residual only).
  double max_residual_sigmas = 2.5;

  bool validate(std::string* why = nullptr) const {
    auto fail = [&](const char* field, double v, const char* expected) {
      if (why) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "ValidationStageOptions.%s = %g, expected %s", field, v, expected);
        *why = buf;
      }
      return false;
    };
    if (!(std::isfinite(max_residual) && max_residual > 0)) return fail("max_residual", max_residual, "> 0");
    if (!(min_coverage >= 0 && min_coverage <= 1)) return fail("min_coverage", min_coverage, "in [0, 1]");
    if (!(max_residual_sigmas >= 0 && max_residual_sigmas <= 100))
      return fail("max_residual_sigmas", max_residual_sigmas, "in [0, 100]");
    return true;
  }
  template <typename V>
  void visit_fields(V& v) {
    v("max_residual", max_residual);
    v("min_coverage", min_coverage);
    v("max_residual_sigmas", max_residual_sigmas);
  }
};

struct ValidationStage {
  ValidationStageOptions options;

  const char* name() const { return "validation"; }
  bool validate(std::string* why) const { return options.validate(why); }

  /// The residual limit for patch `p` [m].
  template <typename S>
  double residual_limit(const Patch<S>& p, const RefineContext<S>& context) const {
    return std::max(options.max_residual, options.max_residual_sigmas * noise_along_normal(context, p));
  }

  template <typename S>
  void apply(CandidateSet<S>& set, const RefineContext<S>& context) const {
    set.for_each_kept([&](Candidate<S>& c) {
      const PatchValidation<S>& v = c.validation;
      if (!c.fit.ok()) {
        set.drop(c, DropReason::kFitFailed, static_cast<double>(c.fit.status));
      } else if (v.points == 0 || v.verdict == PatchVerdict::kNoPoints || v.verdict == PatchVerdict::kInvalidOptions) {
        set.drop(c, DropReason::kNotValidated);
      } else if (!(double(v.residual) <= residual_limit(c.patch, context))) {
        set.drop(c, DropReason::kResidualTooLarge, double(v.residual));
      } else if (!(double(v.coverage) >= options.min_coverage)) {
        set.drop(c, DropReason::kCoverageTooLow, double(v.coverage));
      }
    });
  }
};

}  // namespace cpatch
