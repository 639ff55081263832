#pragma once
/// \file
/// Building a RuntimePipeline from stage names and text options, for tools
/// and configuration files:
///
/// \code
///   StageRegistry<double> registry = builtin_stage_registry<double>();
///   registry.add<MyStage>("min_height");          // a user stage with options.visit_fields
///   RuntimePipeline<double> p;
///   std::string why;
///   if (!build_pipeline(registry, {parse_stage_spec("orientation:max_z_angle_deg=30"),
///                                  {"curvature", {{"hand_half_size_m", "0.04"}}}}, &p, &why)) ...
/// \endcode
///
/// Options given by name are assigned to the stage's `options` member (see
/// option_fields.hpp) and then validated; unknown names, bad values and
/// out-of-range options fail with a message naming the stage and field.

#include <functional>
#include <map>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "cpatch/refine/option_fields.hpp"
#include "cpatch/refine/runtime_pipeline.hpp"
#include "cpatch/refine/stages/curvature_stage.hpp"
#include "cpatch/refine/stages/grasp_frame_stage.hpp"
#include "cpatch/refine/stages/min_torque_stage.hpp"
#include "cpatch/refine/stages/object_update_stage.hpp"
#include "cpatch/refine/stages/orientation_stage.hpp"
#include "cpatch/refine/stages/reachability_stage.hpp"
#include "cpatch/refine/stages/validation_stage.hpp"

namespace cpatch {

/// A stage by name with its options as text.
struct StageSpec {
  std::string name;
  StageParameters parameters;
};

/// Parses "name" or "name:key=value,key=value". False (with `why`) on an
/// empty name or a pair without '='.
inline bool parse_stage_spec(const std::string& text, StageSpec* out, std::string* why = nullptr) {
  const std::size_t colon = text.find(':');
  StageSpec spec;
  spec.name = text.substr(0, colon);
  if (spec.name.empty()) {
    if (why) *why = "stage spec '" + text + "' has no stage name";
    return false;
  }
  if (colon != std::string::npos) {
    std::size_t begin = colon + 1;
    while (begin <= text.size()) {
      const std::size_t end = std::min(text.find(',', begin), text.size());
      const std::string pair = text.substr(begin, end - begin);
      const std::size_t eq = pair.find('=');
      if (eq == std::string::npos || eq == 0) {
        if (why) *why = "stage spec '" + text + "': expected key=value, got '" + pair + "'";
        return false;
      }
      spec.parameters.emplace_back(pair.substr(0, eq), pair.substr(eq + 1));
      begin = end + 1;
    }
  }
  *out = std::move(spec);
  return true;
}

namespace detail {
template <typename T, typename = void>
struct has_options_fields : std::false_type {};
template <typename T>
struct has_options_fields<T, std::void_t<decltype(std::declval<T&>().options.visit_fields(
                                 std::declval<FieldAssigner&>()))>> : std::true_type {};
}  // namespace detail

template <typename S>
class StageRegistry {
 public:
  /// Makes a stage from its options as text; false with `why` on bad options.
  using Factory = std::function<bool(const StageParameters&, AnyStage<S>*, std::string*)>;

  /// Registers (or replaces) a factory.
  void add(const std::string& name, Factory factory) { factories_[name] = std::move(factory); }

  /// Registers a default-constructible stage type: parameters go to its
  /// `options` member by field name (a stage without one accepts none),
  /// then the stage's validate() must pass.
  template <typename Stage>
  void add(const std::string& name) {
    add(name, [name](const StageParameters& params, AnyStage<S>* out, std::string* why) {
      Stage stage{};
      if constexpr (detail::has_options_fields<Stage>::value) {
        if (!assign_fields(stage.options, params, why)) return false;
      } else if (!params.empty()) {
        if (why) *why = "takes no options, got '" + params.front().first + "'";
        return false;
      }
      if (!detail::stage_options_ok(stage, why)) return false;
      *out = AnyStage<S>(std::move(stage));
      return true;
    });
  }

  bool contains(const std::string& name) const { return factories_.count(name) != 0; }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& f : factories_) out.push_back(f.first);
    return out;
  }

  /// The stage `spec` names; false with `why` ("stage 'x': ...") otherwise.
  bool make(const StageSpec& spec, AnyStage<S>* out, std::string* why = nullptr) const {
    const auto it = factories_.find(spec.name);
    if (it == factories_.end()) {
      if (why) {
        std::string list;
        for (const auto& f : factories_) list += (list.empty() ? "" : ", ") + f.first;
        *why = "unknown stage '" + spec.name + "' (known: " + list + ")";
      }
      return false;
    }
    std::string inner;
    if (!it->second(spec.parameters, out, &inner)) {
      if (why) *why = "stage '" + spec.name + "': " + inner;
      return false;
    }
    return true;
  }

 private:
  std::map<std::string, Factory> factories_;
};

/// The paper's stages under their names: validation, grasp_frame,
/// orientation, curvature, reachability, min_torque, object_update.
template <typename S>
StageRegistry<S> builtin_stage_registry() {
  StageRegistry<S> r;
  r.template add<ValidationStage>("validation");
  r.template add<GraspFrameStage>("grasp_frame");
  r.template add<OrientationStage>("orientation");
  r.template add<CurvatureStage>("curvature");
  r.template add<ReachabilityStage>("reachability");
  r.template add<MinTorqueStage>("min_torque");
  r.template add<ObjectUpdateStage>("object_update");
  return r;
}

/// Replaces *out with the stages `specs` name, in order. On failure *out is
/// left unchanged and `why` names the stage and the problem.
template <typename S>
bool build_pipeline(const StageRegistry<S>& registry, const std::vector<StageSpec>& specs, RuntimePipeline<S>* out,
                    std::string* why = nullptr) {
  RuntimePipeline<S> p;
  for (const StageSpec& spec : specs) {
    AnyStage<S> stage;
    if (!registry.make(spec, &stage, why)) return false;
    p.add(std::move(stage));
  }
  *out = std::move(p);
  return true;
}

}  // namespace cpatch
