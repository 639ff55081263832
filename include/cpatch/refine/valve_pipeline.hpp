#pragma once
/// \file
/// The paper's Stage IV for valve turning (Steps 8-14) as one pipeline type,
/// and the same sequence by name for the runtime form.
///
/// \code
///   ValveGraspPipeline pipeline;                      // every stage with its defaults
///   pipeline.stage<CurvatureStage>().options.hand_half_size_m = 0.04;
///   GraspAffordance<double> g = refine_grasp(pipeline, set, context);
/// \endcode
///
/// Order: cheap geometric tests first, IK only for their survivors.

#include <string>
#include <vector>

#include "cpatch/refine/grasp_affordance.hpp"
#include "cpatch/refine/pipeline.hpp"
#include "cpatch/refine/stage_registry.hpp"

namespace cpatch {

using ValveGraspPipeline = Pipeline<ValidationStage, GraspFrameStage, OrientationStage, CurvatureStage,
                                    ReachabilityStage, MinTorqueStage, ObjectUpdateStage>;

/// The stage names of ValveGraspPipeline, in order, without options.
inline std::vector<StageSpec> valve_grasp_stage_specs() {
  return {{"validation", {}},   {"grasp_frame", {}}, {"orientation", {}},   {"curvature", {}},
          {"reachability", {}}, {"min_torque", {}},  {"object_update", {}}};
}

}  // namespace cpatch
