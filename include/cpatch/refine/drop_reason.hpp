#pragma once
/// \file
/// Why a refinement stage dropped a candidate: one code per test of the
/// paper's Steps 9-13, plus kCustom for stages users write. A candidate
/// also records which stage dropped it and the number that failed the test
/// (Candidate::dropped_by, Candidate::drop_value).

#include <cstdint>

namespace cpatch {

enum class DropReason : std::uint8_t {
  kNone = 0,           ///< kept
  kFitFailed,          ///< the patch fit did not succeed (value: the FitStatus as a number)
  kNotValidated,       ///< no validation numbers (no finite point to judge by)
  kResidualTooLarge,   ///< Step 9: RMS residual above the limit (value: residual [m])
  kCoverageTooLow,     ///< Step 9: boundary coverage below the limit (value: coverage)
  kNoCentreDirection,  ///< Step 8/10: the patch sits on the object's centre or axis: no "toward the centre"
  kNormalAngle,        ///< Step 10: patch normal too far from the approach direction, or out of the ring's cross-section along the axis (value: angle [deg])
  kCentreAngle,        ///< Step 10: y axis too far from the direction to the centre, or out of the cross-section along the axis (value: angle [deg])
  kOffRing,            ///< Step 10 along the axis: the tube under the patch is off the object's ring (value: offset [tube radii])
  kCurvatureTooHigh,   ///< Step 11: |kx| at least the hand's curvature (value: |kx| [1/m])
  kNotConvex,          ///< Step 11 option: not convex toward the hand across the fingers (value: ky [1/m])
  kGraspUnreachable,   ///< Step 12: no IK solution at the patch (value: position error [m])
  kTurnUnreachable,    ///< Step 12: no IK solution along the turn (value: turn angle reached [deg])
  kNoJointSolution,    ///< Step 13: no joint configuration to evaluate (reachability did not run)
  kNearSingular,       ///< Step 13 guard: inverse condition below the limit (value: inverse condition)
  kNotSelected,        ///< Step 13: another candidate has the larger score (value: this score)
  kCustom,             ///< dropped by a user-defined stage (see its name in the stage report)
};
constexpr int kDropReasonCount = 17;

inline const char* to_string(DropReason r) {
  switch (r) {
    case DropReason::kNone: return "kept";
    case DropReason::kFitFailed: return "fit_failed";
    case DropReason::kNotValidated: return "not_validated";
    case DropReason::kResidualTooLarge: return "residual_too_large";
    case DropReason::kCoverageTooLow: return "coverage_too_low";
    case DropReason::kNoCentreDirection: return "no_centre_direction";
    case DropReason::kNormalAngle: return "normal_angle";
    case DropReason::kCentreAngle: return "centre_angle";
    case DropReason::kOffRing: return "off_ring";
    case DropReason::kCurvatureTooHigh: return "curvature_too_high";
    case DropReason::kNotConvex: return "not_convex";
    case DropReason::kGraspUnreachable: return "grasp_unreachable";
    case DropReason::kTurnUnreachable: return "turn_unreachable";
    case DropReason::kNoJointSolution: return "no_joint_solution";
    case DropReason::kNearSingular: return "near_singular";
    case DropReason::kNotSelected: return "not_selected";
    case DropReason::kCustom: return "custom";
  }
  return "unknown";
}

}  // namespace cpatch
