#pragma once
/// \file
/// Step 11 as a refinement stage: drop the patches the hand cannot wrap.
///
/// The paper: "discard patches whose minimum principal curvature kx is at
/// least 1/r, which is the curvature of the robotic hand when it is half
/// closed" (r: the hand's half-size, also the patch radius). Our reading:
///
/// - A hand of half-size r, half closed, is a shell of curvature 1/r along
///   its fingers (its y-z plane) and flat across its width (x). It wraps a
///   surface that bends along one direction (the fingers close further for a
///   tighter tube) and is nearly straight along the other, where the palm
///   and the row of fingers lie. A valve ring seen from the front is such a
///   surface: |ky| = 1/(tube radius), large; |kx| ~ 0 along the ring.
/// - With |kx| <= |ky| (the patch convention, kept by GraspFrameStage), kx is
///   the gentler principal curvature. |kx| >= 1/r means the surface bends
///   at least as tightly as the hand in every direction: a knob, the end of
///   a hub or spoke, a small sphere, a tight saddle, smaller than the hand
///   across its width as well, where the palm finds no line of contact. Those
///   are dropped (kCurvatureTooHigh, value |kx|).
/// - Magnitudes, not signs: the paper's half-turn of Step 8 flips every
///   sign, so "at least 1/r" can only be meant of the size of the curvature.
///   The limit is curvature_factor / r (factor 1: the paper's rule).
/// - Optionally (require_convex, off as in the paper) the surface must also
///   fall away from the palm across the fingers, ky < 0 in the grasp frame
///   (z toward the hand): a concave or flat patch gives the fingers nothing
///   to close around (kNotConvex, value ky). Run GraspFrameStage first.

#include <cmath>
#include <cstdio>
#include <string>

#include "cpatch/refine/candidate.hpp"
#include "cpatch/refine/refine_context.hpp"

namespace cpatch {

struct CurvatureStageOptions {
  double hand_half_size_m = 0.05;  ///< r: half the hand's size, the patch radius [m], > 0
  double curvature_factor = 1.0;   ///< the limit on |kx| is curvature_factor / r, > 0
  bool require_convex = false;     ///< also require ky < 0 in the grasp frame

  /// The limit on |kx| [1/m].
  double limit() const { return curvature_factor / hand_half_size_m; }

  bool validate(std::string* why = nullptr) const {
    auto fail = [&](const char* field, double v, const char* expected) {
      if (why) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "CurvatureStageOptions.%s = %g, expected %s", field, v, expected);
        *why = buf;
      }
      return false;
    };
    if (!(std::isfinite(hand_half_size_m) && hand_half_size_m > 0))
      return fail("hand_half_size_m", hand_half_size_m, "> 0");
    if (!(std::isfinite(curvature_factor) && curvature_factor > 0))
      return fail("curvature_factor", curvature_factor, "> 0");
    return true;
  }
  template <typename V>
  void visit_fields(V& v) {
    v("hand_half_size_m", hand_half_size_m);
    v("curvature_factor", curvature_factor);
    v("require_convex", require_convex);
  }
};

struct CurvatureStage {
  CurvatureStageOptions options;

  const char* name() const { return "curvature"; }
  bool validate(std::string* why) const { return options.validate(why); }

  template <typename S>
  void apply(CandidateSet<S>& set, const RefineContext<S>&) const {
    const double limit = options.limit();
    set.for_each_kept([&](Candidate<S>& c) {
      const double kx = std::abs(double(c.patch.surface().kx()));
      const double ky = double(c.patch.surface().ky());
      if (!(kx < limit)) {
        set.drop(c, DropReason::kCurvatureTooHigh, kx);
      } else if (options.require_convex && !(ky < 0.0)) {
        set.drop(c, DropReason::kNotConvex, ky);
      }
    });
  }
};

}  // namespace cpatch
