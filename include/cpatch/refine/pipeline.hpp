#pragma once
/// \file
/// The compile-time refinement pipeline: a fixed sequence of stages (see
/// stage.hpp for the concept), stored by value and called directly, without
/// virtual calls.
///
/// \code
///   Pipeline<ValidationStage, GraspFrameStage, OrientationStage, CurvatureStage> p;
///   p.stage<OrientationStage>().options.max_z_angle_deg = 30.0;  // configure by assigning fields
///   PipelineRun run = p.run(set, context);                      // set.reports: one per stage
/// \endcode
///
/// Thread safety: run() is const; one CandidateSet per thread.

#include <cstddef>
#include <string>
#include <tuple>
#include <utility>

#include "cpatch/refine/stage.hpp"

namespace cpatch {

template <typename... Stages>
struct Pipeline {
  std::tuple<Stages...> stages;

  static constexpr std::size_t size() { return sizeof...(Stages); }

  /// The stage of type T (the type must appear once).
  template <typename T>
  T& stage() {
    return std::get<T>(stages);
  }
  template <typename T>
  const T& stage() const {
    return std::get<T>(stages);
  }

  /// True when every stage's options are valid (else `why` names the stage and field).
  bool validate(std::string* why = nullptr) const {
    bool ok = true;
    for_each([&](const auto& s) { ok = ok && detail::stage_options_ok(s, why); });
    return ok;
  }

  /// Runs the stages in order on the kept candidates of `set`; clears and
  /// refills set.reports. Nothing runs when a check fails.
  template <typename S>
  PipelineRun run(CandidateSet<S>& set, const RefineContext<S>& context) const {
    PipelineRun run = detail::check_pipeline(context, [&](auto&& f) { for_each(f); });
    if (!run.ok()) return run;
    set.reports.clear();
    set.reports.reserve(size());
    int index = 0;
    for_each([&](const auto& s) { detail::run_stage(s, index++, set, context); });
    return run;
  }

  /// Calls f(stage) for each stage in order.
  template <typename F>
  void for_each(F&& f) const {
    std::apply([&](const auto&... s) { (f(s), ...); }, stages);
  }
};

}  // namespace cpatch
