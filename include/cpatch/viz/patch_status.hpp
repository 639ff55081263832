#pragma once
/// \file
/// What became of a patch, in the words a report uses: one status per patch
/// of a frame, the same strings as the `cpatch` tool's JSON ("selected",
/// "accepted", "rejected_fit", "rejected_orientation", "rejected_curvature",
/// "unreachable"), and the mapping from the refinement's DropReason.

#include <cstdint>
#include <string>

#include "cpatch/refine/drop_reason.hpp"

namespace cpatch::viz {

enum class PatchStatus : std::uint8_t {
  kSelected,             ///< the chosen grasp
  kAccepted,             ///< passed every test, not chosen
  kRejectedFit,          ///< the fit failed or validation rejected it (residual, coverage)
  kRejectedOrientation,  ///< Step 10: normal or centre direction out of range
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

/// The status of a candidate the refinement dropped for `reason` (kNone and
/// kNotSelected: accepted; kCustom, whose stage is unknown: rejected_fit).
inline PatchStatus patch_status(DropReason reason) {
  switch (reason) {
    case DropReason::kNone:
    case DropReason::kNotSelected: return PatchStatus::kAccepted;
    case DropReason::kNoCentreDirection:
    case DropReason::kNormalAngle:
    case DropReason::kCentreAngle: return PatchStatus::kRejectedOrientation;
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

}  // namespace cpatch::viz
