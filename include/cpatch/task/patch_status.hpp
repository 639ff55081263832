#pragma once
/// \file
/// What happened to one patch of a task, in the five words a report needs:
/// the refinement's DropReason folded into the test family that dropped it.

#include "cpatch/refine/drop_reason.hpp"

namespace cpatch {

enum class PatchStatus {
  kSelected,             ///< the patch the grasp is on
  kAccepted,             ///< passed every test (another patch was selected, or no selection ran)
  kRejectedFit,          ///< the fit failed, or Step 9 (residual, coverage) dropped it
  kRejectedOrientation,  ///< Steps 8/10: no direction to the centre, z or y axis too far off
  kRejectedCurvature,    ///< Step 11: bends more tightly than the hand (or not convex)
  kUnreachable,          ///< Steps 12/13: no IK at the grasp or along the turn, or near a singularity
};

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

/// The status of a candidate that ended with `reason`; `selected` when it is the grasp's.
inline PatchStatus patch_status(DropReason reason, bool selected) {
  if (selected) return PatchStatus::kSelected;
  switch (reason) {
    case DropReason::kNone:
    case DropReason::kNotSelected: return PatchStatus::kAccepted;
    case DropReason::kFitFailed:
    case DropReason::kNotValidated:
    case DropReason::kResidualTooLarge:
    case DropReason::kCoverageTooLow:
    case DropReason::kCustom: return PatchStatus::kRejectedFit;
    case DropReason::kNoCentreDirection:
    case DropReason::kNormalAngle:
    case DropReason::kCentreAngle: return PatchStatus::kRejectedOrientation;
    case DropReason::kCurvatureTooHigh:
    case DropReason::kNotConvex: return PatchStatus::kRejectedCurvature;
    case DropReason::kGraspUnreachable:
    case DropReason::kTurnUnreachable:
    case DropReason::kNoJointSolution:
    case DropReason::kNearSingular: return PatchStatus::kUnreachable;
  }
  return PatchStatus::kRejectedFit;
}

}  // namespace cpatch
