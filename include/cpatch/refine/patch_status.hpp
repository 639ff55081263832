#pragma once
/// \file
/// What became of a patch, in the words a report uses: the refinement's
/// DropReason folded into the test family that dropped it, one status per
/// patch of a frame, the same strings as the `cpatch` tool's JSON
/// ("selected", "accepted", "rejected_fit", "rejected_orientation",
/// "rejected_curvature", "unreachable"). The tasks' results and the
/// pictures (cpatch::viz) share it.

#include <cstdint>
#include <string>

#include "cpatch/refine/drop_reason.hpp"

namespace cpatch {

enum class PatchStatus : std::uint8_t {
  kSelected,             ///< the chosen grasp
  kAccepted,             ///< passed every test, not chosen
  kRejectedFit,          ///< the fit failed or validation rejected it (residual, coverage)
  kRejectedOrientation,  ///< Steps 8/10: no direction to the centre, z or y axis out of range, off the ring
  kRejectedCurvature,    ///< Step 11: too curved (or not convex) for the hand
  kUnreachable,          ///< Step 12/13: no arm configuration reaches it (or only a near-singular one)
};
constexpr int kPatchStatusCount = 6;

inline const char* to_string(PatchStatus s) {
  switch (s) {
    case PatchStatus::kSelected: return "selected";
    case PatchStatus::kAccepted: return "accepted";
    case PatchStatus::kRejectedFit: return "rejected_fit";
    case PatchStatus::kRejectedOrientation: return "rejected_orientation";
    case PatchStatus::kRejectedCurvature: return "rejected_curvature";
    case PatchStatus::kUnreachable: return "unreachable";
  }
  return "unknown";
}

/// The status named by `name` (as to_string() spells it); false when none is.
inline bool parse_patch_status(const std::string& name, PatchStatus* out) {
  for (int k = 0; k < kPatchStatusCount; ++k) {
    const auto s = static_cast<PatchStatus>(k);
    if (name == to_string(s)) {
      if (out) *out = s;
      return true;
    }
  }
  return false;
}

/// The status of a candidate that ended with `reason`; `selected` when it is
/// the grasp's. kNone and kNotSelected: accepted; kCustom, whose stage is
/// unknown: rejected_fit.
inline PatchStatus patch_status(DropReason reason, bool selected = false) {
  if (selected) return PatchStatus::kSelected;
  switch (reason) {
    case DropReason::kNone:
    case DropReason::kNotSelected: return PatchStatus::kAccepted;
    case DropReason::kNoCentreDirection:
    case DropReason::kNormalAngle:
    case DropReason::kCentreAngle:
    case DropReason::kOffRing: return PatchStatus::kRejectedOrientation;
    case DropReason::kCurvatureTooHigh:
    case DropReason::kNotConvex: return PatchStatus::kRejectedCurvature;
    case DropReason::kGraspUnreachable:
    case DropReason::kTurnUnreachable:
    case DropReason::kNoJointSolution:
    case DropReason::kNearSingular: return PatchStatus::kUnreachable;
    case DropReason::kFitFailed:
    case DropReason::kNotValidated:
    case DropReason::kResidualTooLarge:
    case DropReason::kCoverageTooLow:
    case DropReason::kCustom: return PatchStatus::kRejectedFit;
  }
  return PatchStatus::kRejectedFit;
}

}  // namespace cpatch
