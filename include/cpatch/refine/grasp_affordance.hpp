#pragma once
/// \file
/// The refinement's final output: one grasp affordance (the hand pose on the
/// chosen patch, with what the robot stages learned about it), or none with
/// the reason.
///
/// \code
///   ValveGraspPipeline pipeline;                 // or any Pipeline / RuntimePipeline
///   GraspAffordance<double> g = refine_grasp(pipeline, set, context);
///   if (g.found()) send(g.T_sensor_hand);        // columns: hand x, y, z in the sensor frame
///   else log(g.message);                         // e.g. "all 18 candidates dropped: ..."
/// \endcode

#include <string>

#include "cpatch/refine/candidate.hpp"
#include "cpatch/refine/refine_context.hpp"
#include "cpatch/refine/stage.hpp"

namespace cpatch {

enum class GraspStatus {
  kFound,
  kNoCandidates,    ///< the candidate set was empty
  kAllDropped,      ///< every candidate was dropped; message counts the reasons per stage
  kInvalidOptions,  ///< a stage's options are invalid (message names the stage and field)
  kInvalidContext,  ///< the context is invalid or lacks what a stage needs
};

inline const char* to_string(GraspStatus s) {
  switch (s) {
    case GraspStatus::kFound: return "found";
    case GraspStatus::kNoCandidates: return "no_candidates";
    case GraspStatus::kAllDropped: return "all_dropped";
    case GraspStatus::kInvalidOptions: return "invalid_options";
    case GraspStatus::kInvalidContext: return "invalid_context";
  }
  return "unknown";
}

template <typename S>
struct GraspAffordance {
  GraspStatus status = GraspStatus::kNoCandidates;
  std::string message;  ///< empty when found

  /// The hand pose in the sensor frame: rotation columns are the hand's x,
  /// y, z axes (z toward the sensor, y toward the object centre), the
  /// translation the hand origin [m].
  RigidTransform<S> T_sensor_hand;
  int candidate = -1;  ///< index into CandidateSet::candidates
  int seed = -1;       ///< the chosen candidate's seed (its index in the localization output)
  Patch<S> patch;      ///< the chosen patch, in the grasp frame
  double score = 0.0;  ///< the chosen candidate's score (MinTorqueStage: the force-ellipsoid volume)
  Manipulability manipulability;  ///< at q_grasp when the robot stages ran
  bool has_joint_solution = false;
  JointVector q_grasp, q_turned;  ///< when has_joint_solution
  /// The object after Step 14 (the context's object when no stage updated it).
  ObjectModel<S> object;

  bool found() const { return status == GraspStatus::kFound; }
};

/// One line on what the stages dropped, e.g.
/// "validation dropped 2 (coverage_too_low 2); orientation dropped 9 (...)".
inline std::string describe_drops(const std::vector<StageReport>& reports) {
  std::string out;
  for (const StageReport& r : reports) {
    if (r.dropped_total() == 0) continue;
    if (!out.empty()) out += "; ";
    out += r.name + " dropped " + std::to_string(r.dropped_total()) + " (";
    bool first = true;
    for (int k = 0; k < kDropReasonCount; ++k) {
      if (r.dropped[k] == 0) continue;
      out += (first ? "" : ", ") + std::string(to_string(static_cast<DropReason>(k))) + " " + std::to_string(r.dropped[k]);
      first = false;
    }
    out += ")";
  }
  return out;
}

/// The grasp from a set a pipeline has run on: the kept candidate with the
/// largest score, the lowest index on ties.
template <typename S>
GraspAffordance<S> select_grasp(const CandidateSet<S>& set, const RefineContext<S>& context) {
  GraspAffordance<S> g;
  g.object = set.updated_object.value_or(context.object);
  if (set.candidates.empty()) {
    g.status = GraspStatus::kNoCandidates;
    g.message = "no candidates";
    return g;
  }
  const Candidate<S>* best = set.best();
  if (best == nullptr) {
    int before = 0;
    for (const Candidate<S>& c : set.candidates) before += c.dropped_by == kDroppedBeforePipeline ? 1 : 0;
    g.status = GraspStatus::kAllDropped;
    g.message = "all " + std::to_string(set.candidates.size()) + " candidates dropped: " +
                (before ? std::to_string(before) + " failed fits before the pipeline" : std::string()) +
                (before && !set.reports.empty() ? "; " : "") + describe_drops(set.reports);
    return g;
  }
  g.status = GraspStatus::kFound;
  g.T_sensor_hand = best->T_sensor_hand;
  g.candidate = static_cast<int>(best - set.candidates.data());
  g.seed = best->seed;
  g.patch = best->patch;
  g.score = best->score;
  g.manipulability = best->manipulability;
  g.has_joint_solution = best->has_joint_solution;
  g.q_grasp = best->q_grasp;
  g.q_turned = best->q_turned;
  return g;
}

/// Runs `pipeline` (a `Pipeline<...>` or a `RuntimePipeline<S>`) on `set`, then
/// select_grasp; a failed check comes back as the status with its message.
template <typename PipelineT, typename S>
GraspAffordance<S> refine_grasp(const PipelineT& pipeline, CandidateSet<S>& set, const RefineContext<S>& context) {
  const PipelineRun run = pipeline.run(set, context);
  if (!run.ok()) {
    GraspAffordance<S> g;
    g.status = run.status == PipelineStatus::kInvalidOptions ? GraspStatus::kInvalidOptions
                                                             : GraspStatus::kInvalidContext;
    g.message = run.message;
    g.object = context.object;
    return g;
  }
  return select_grasp(set, context);
}

}  // namespace cpatch
