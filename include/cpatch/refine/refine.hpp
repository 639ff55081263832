#pragma once
/// \file
/// The refinement module, all of it: Stage III in a batch (fit and validate
/// a patch per seed neighbourhood, across threads) and Stage IV as a
/// pipeline of stages from fitted patches to one grasp affordance.
///
/// Headers, one idea each:
/// - neighbourhood_list.hpp, batch_localization.hpp: Stage III (Steps 7, 9);
/// - object_model.hpp, refine_context.hpp: what the stages know of the object and robot;
/// - drop_reason.hpp, candidate.hpp: what flows through the stages and their reports;
/// - stage.hpp (the concept), pipeline.hpp (compile time), runtime_pipeline.hpp
///   (type-erased), option_fields.hpp + stage_registry.hpp (stages by name);
/// - stages/: validation (Step 9), grasp frame (8), orientation (10),
///   curvature (11), reachability (12), minimum torque (13), object update (14);
/// - grasp_affordance.hpp: the final output; valve_pipeline.hpp: Steps 8-14 in one type.

#include "cpatch/refine/batch_localization.hpp"
#include "cpatch/refine/candidate.hpp"
#include "cpatch/refine/drop_reason.hpp"
#include "cpatch/refine/grasp_affordance.hpp"
#include "cpatch/refine/neighbourhood_list.hpp"
#include "cpatch/refine/object_model.hpp"
#include "cpatch/refine/option_fields.hpp"
#include "cpatch/refine/pipeline.hpp"
#include "cpatch/refine/refine_context.hpp"
#include "cpatch/refine/runtime_pipeline.hpp"
#include "cpatch/refine/stage.hpp"
#include "cpatch/refine/stage_registry.hpp"
#include "cpatch/refine/valve_pipeline.hpp"
