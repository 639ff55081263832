#pragma once
/// \file
/// The refinement stage concept, and the one loop step both pipeline forms
/// (Pipeline, RuntimePipeline) share.
///
/// A stage is any copyable type with
/// \code
///   struct MyStage {
///     // required: a short snake_case name for reports and the registry
///     const char* name() const;
///     // required: look at the kept candidates, drop some with
///     // set.drop(c, reason, value), optionally rescore or re-pose the rest.
///     // A member template serves every scalar; a plain member for
///     // CandidateSet<double> is enough for a double pipeline.
///     template <typename S>
///     void apply(CandidateSet<S>& set, const RefineContext<S>& context) const;
///
///     // optional: check the options; the message names the field
///     bool validate(std::string* why) const;
///     // optional: check that the context has what the stage needs (a robot...)
///     template <typename S>
///     bool check_context(const RefineContext<S>& context, std::string* why) const;
///   };
/// \endcode
/// apply() must not touch dropped candidates, must not add or remove
/// candidates, and must depend only on its inputs (both pipeline forms then
/// give identical results). A stage that keeps options holds them in a public
/// `options` member with `validate()` and, to be configurable by name from
/// the runtime registry, `visit_fields()` (see option_fields.hpp).

#include <string>
#include <type_traits>
#include <utility>

#include "cpatch/refine/candidate.hpp"
#include "cpatch/refine/refine_context.hpp"

namespace cpatch {

enum class PipelineStatus {
  kOk,
  kInvalidOptions,  ///< a stage's options failed validate(); message names the stage and the field
  kInvalidContext,  ///< the context is invalid or lacks what a stage needs
};

inline const char* to_string(PipelineStatus s) {
  switch (s) {
    case PipelineStatus::kOk: return "ok";
    case PipelineStatus::kInvalidOptions: return "invalid_options";
    case PipelineStatus::kInvalidContext: return "invalid_context";
  }
  return "unknown";
}

/// The outcome of running a pipeline; the per-stage reports are in the
/// CandidateSet.
struct PipelineRun {
  PipelineStatus status = PipelineStatus::kOk;
  std::string message;  ///< empty when ok
  bool ok() const { return status == PipelineStatus::kOk; }
};

namespace detail {

template <typename T, typename = void>
struct has_validate : std::false_type {};
template <typename T>
struct has_validate<T, std::void_t<decltype(std::declval<const T&>().validate(std::declval<std::string*>()))>>
    : std::true_type {};

template <typename T, typename S, typename = void>
struct has_check_context : std::false_type {};
template <typename T, typename S>
struct has_check_context<T, S,
                         std::void_t<decltype(std::declval<const T&>().check_context(
                             std::declval<const RefineContext<S>&>(), std::declval<std::string*>()))>>
    : std::true_type {};

/// Options check of one stage (true when it has none to check).
template <typename Stage>
bool stage_options_ok(const Stage& stage, std::string* why) {
  if constexpr (has_validate<Stage>::value) {
    std::string inner;
    if (!stage.validate(&inner)) {
      if (why) *why = std::string("stage '") + stage.name() + "': " + inner;
      return false;
    }
  }
  return true;
}

/// Context check of one stage (true when it needs nothing).
template <typename S, typename Stage>
bool stage_context_ok(const Stage& stage, const RefineContext<S>& context, std::string* why) {
  if constexpr (has_check_context<Stage, S>::value) {
    std::string inner;
    if (!stage.check_context(context, &inner)) {
      if (why) *why = std::string("stage '") + stage.name() + "': " + inner;
      return false;
    }
  }
  return true;
}

/// Runs stage number `index` (== its entry in set.reports, which the run
/// cleared) and fills its report; drop() counts the reasons.
template <typename S, typename Stage>
void run_stage(const Stage& stage, int index, CandidateSet<S>& set, const RefineContext<S>& context) {
  StageReport& report = set.reports.emplace_back();
  report.name = stage.name();
  report.considered = set.kept_count();
  report.dropped.fill(0);
  set.stage_index = index;
  stage.apply(set, context);
  set.stage_index = kDroppedBeforePipeline;
  set.reports[static_cast<std::size_t>(index)].kept = set.kept_count();
}

/// Checks every run starts with: the context, then each stage's options and
/// context needs, via `for_each(f)` calling f(stage) for each stage in order.
template <typename S, typename ForEach>
PipelineRun check_pipeline(const RefineContext<S>& context, ForEach&& for_each) {
  PipelineRun run;
  std::string why;
  if (!context.validate(&why)) return {PipelineStatus::kInvalidContext, why};
  for_each([&](const auto& stage) {
    if (!run.ok()) return;
    if (!stage_options_ok(stage, &why)) {
      run = {PipelineStatus::kInvalidOptions, why};
    } else if (!stage_context_ok<S>(stage, context, &why)) {
      run = {PipelineStatus::kInvalidContext, why};
    }
  });
  return run;
}

}  // namespace detail

}  // namespace cpatch
