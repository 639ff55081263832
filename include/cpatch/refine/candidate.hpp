#pragma once
/// \file
/// The values that flow through the refinement pipeline: one Candidate per
/// localized patch, the CandidateSet the stages work on, and the report
/// each stage leaves behind.
///
/// A stage never removes a candidate: it marks it dropped (CandidateSet::drop)
/// with a reason, the stage's index and the number that failed the test, so
/// that every seed can be accounted for after the run. Stages look only at
/// kept candidates.

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "cpatch/core/patch.hpp"
#include "cpatch/fit/fit_result.hpp"
#include "cpatch/refine/drop_reason.hpp"
#include "cpatch/refine/object_model.hpp"
#include "cpatch/robot/joint.hpp"
#include "cpatch/robot/manipulability.hpp"
#include "cpatch/validate/patch_validation.hpp"

namespace cpatch {

/// What the refinement keeps of a FitResult (the covariance stays with the
/// localization result).
template <typename S>
struct FitSummary {
  FitStatus status = FitStatus::kInvalidOptions;
  int iterations = 0;
  int points_used = 0;
  S reduced_chi_square = S(0);

  bool ok() const { return status == FitStatus::kConverged || status == FitStatus::kMaxIterations; }
  static FitSummary of(const FitResult<S>& r) { return {r.status, r.iterations, r.points_used, r.reduced_chi_square()}; }
};

/// `dropped_by` of a candidate that was never dropped, and of one dropped
/// before any stage ran (a failed fit, by make_candidates).
constexpr int kNotDropped = -2;
constexpr int kDroppedBeforePipeline = -1;

template <typename S>
struct Candidate {
  int seed = -1;  ///< index of the seed (the localization output and the seed list share it)
  /// The patch in the sensor frame: as fitted, then in the grasp frame once
  /// GraspFrameStage has run (z toward the sensor, y toward the centre).
  Patch<S> patch;
  FitSummary<S> fit;
  PatchValidation<S> validation;  ///< verdict of Step 9's numbers; verdict kNoPoints when none were computed

  DropReason reason = DropReason::kNone;  ///< kNone while kept
  int dropped_by = kNotDropped;           ///< index of the dropping stage in its pipeline
  double drop_value = std::numeric_limits<double>::quiet_NaN();  ///< the number that failed the test
  /// Higher is better. The final grasp is the kept candidate with the
  /// largest score (the lowest seed on ties); MinTorqueStage writes the
  /// force-ellipsoid volume here, user stages may write anything.
  double score = 0.0;

  /// The grasp frame (Step 8): z the direction the hand comes from, y toward
  /// the object centre, origin where the palm goes. The patch pose until
  /// GraspFrameStage sets it (under Approach::kFromViewpoint it stays the
  /// patch pose, re-expressed by the patch's symmetries).
  RigidTransform<S> T_sensor_grasp;
  /// The hand pose the robot stages use: the grasp frame, times the
  /// hand-at-grasp offset once ReachabilityStage has run.
  RigidTransform<S> T_sensor_hand;
  bool has_joint_solution = false;  ///< q_grasp / q_turned are set (ReachabilityStage)
  JointVector q_grasp;              ///< IK solution at the grasp pose
  JointVector q_turned;             ///< IK solution after the turn
  Manipulability manipulability;    ///< at q_grasp (MinTorqueStage)

  bool kept() const { return reason == DropReason::kNone; }
};

/// What one stage did: how many kept candidates it saw, how many it kept,
/// and how many it dropped for each reason.
struct StageReport {
  std::string name;
  int considered = 0;
  int kept = 0;
  std::array<int, kDropReasonCount> dropped{};  ///< indexed by DropReason

  int dropped_total() const { return considered - kept; }
  int dropped_for(DropReason r) const { return dropped[static_cast<int>(r)]; }
};

template <typename S>
struct CandidateSet {
  std::vector<Candidate<S>> candidates;  ///< in seed order
  std::vector<StageReport> reports;      ///< one per stage of the last run, in order
  /// Step 14's output: the object model updated from the chosen patch
  /// (ObjectUpdateStage); empty until a stage sets it.
  std::optional<ObjectModel<S>> updated_object;
  /// Index of the running stage (and of its entry in `reports`): what
  /// drop() records. Pipelines set it; a stage applied on its own records
  /// kDroppedBeforePipeline.
  int stage_index = kDroppedBeforePipeline;

  /// Marks a kept candidate dropped by the running stage and counts it in
  /// that stage's report. Precondition: c.kept().
  void drop(Candidate<S>& c, DropReason reason, double value = std::numeric_limits<double>::quiet_NaN()) {
    c.reason = reason;
    c.dropped_by = stage_index;
    c.drop_value = value;
    if (stage_index >= 0 && stage_index < static_cast<int>(reports.size())) {
      ++reports[static_cast<std::size_t>(stage_index)].dropped[static_cast<int>(reason)];
    }
  }
  int kept_count() const {
    int n = 0;
    for (const Candidate<S>& c : candidates) n += c.kept() ? 1 : 0;
    return n;
  }
  /// Calls f(Candidate&) for every kept candidate, in seed order.
  template <typename F>
  void for_each_kept(F&& f) {
    for (Candidate<S>& c : candidates) {
      if (c.kept()) f(c);
    }
  }
  /// The kept candidate with the largest score (the lowest seed on ties), or null.
  const Candidate<S>* best() const {
    const Candidate<S>* b = nullptr;
    for (const Candidate<S>& c : candidates) {
      if (c.kept() && (b == nullptr || c.score > b->score)) b = &c;
    }
    return b;
  }
};

}  // namespace cpatch
