#pragma once
/// \file
/// The runtime-configured refinement pipeline: a vector of type-erased
/// stages, for tools that build the sequence from names (stage_registry.hpp).
/// It runs the same stage code as Pipeline<...>, through one virtual call per
/// stage and run (never per candidate), so both forms give identical results.
///
/// \code
///   RuntimePipeline<double> p;
///   p.add(OrientationStage{});
///   p.add(MyStage{...});                  // any type meeting the stage concept
///   PipelineRun run = p.run(set, context);
/// \endcode

#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "cpatch/refine/stage.hpp"

namespace cpatch {

/// A stage of any type, for scalar S. Copyable (the stage is cloned).
template <typename S>
class AnyStage {
 public:
  AnyStage() = default;
  template <typename Stage, typename = std::enable_if_t<!std::is_same_v<std::decay_t<Stage>, AnyStage>>>
  AnyStage(Stage stage)  // NOLINT: implicit on purpose, like std::function
      : impl_(std::make_unique<Model<Stage>>(std::move(stage))) {}
  AnyStage(const AnyStage& o) : impl_(o.impl_ ? o.impl_->clone() : nullptr) {}
  AnyStage(AnyStage&&) noexcept = default;
  AnyStage& operator=(const AnyStage& o) {
    if (this != &o) impl_ = o.impl_ ? o.impl_->clone() : nullptr;
    return *this;
  }
  AnyStage& operator=(AnyStage&&) noexcept = default;

  bool empty() const { return impl_ == nullptr; }
  /// Preconditions for the members below: !empty().
  const char* name() const { return impl_->name(); }
  bool validate(std::string* why) const { return impl_->validate(why); }
  bool check_context(const RefineContext<S>& context, std::string* why) const {
    return impl_->check_context(context, why);
  }
  void apply(CandidateSet<S>& set, const RefineContext<S>& context) const { impl_->apply(set, context); }

  /// The stored stage when it has type T, else null.
  template <typename T>
  const T* target() const {
    auto* m = dynamic_cast<const Model<T>*>(impl_.get());
    return m ? &m->stage : nullptr;
  }
  template <typename T>
  T* target() {
    auto* m = dynamic_cast<Model<T>*>(impl_.get());
    return m ? &m->stage : nullptr;
  }

 private:
  struct Concept {
    virtual ~Concept() = default;
    virtual std::unique_ptr<Concept> clone() const = 0;
    virtual const char* name() const = 0;
    virtual bool validate(std::string* why) const = 0;
    virtual bool check_context(const RefineContext<S>& context, std::string* why) const = 0;
    virtual void apply(CandidateSet<S>& set, const RefineContext<S>& context) const = 0;
  };
  template <typename Stage>
  struct Model final : Concept {
    explicit Model(Stage s) : stage(std::move(s)) {}
    std::unique_ptr<Concept> clone() const override { return std::make_unique<Model>(stage); }
    const char* name() const override { return stage.name(); }
    bool validate(std::string* why) const override {
      if constexpr (detail::has_validate<Stage>::value) return stage.validate(why);
      (void)why;
      return true;
    }
    bool check_context(const RefineContext<S>& context, std::string* why) const override {
      if constexpr (detail::has_check_context<Stage, S>::value) return stage.check_context(context, why);
      (void)context, (void)why;
      return true;
    }
    void apply(CandidateSet<S>& set, const RefineContext<S>& context) const override { stage.apply(set, context); }
    Stage stage;
  };
  std::unique_ptr<Concept> impl_;
};

template <typename S>
struct RuntimePipeline {
  std::vector<AnyStage<S>> stages;

  /// Appends a stage (any type meeting the concept); returns *this.
  RuntimePipeline& add(AnyStage<S> stage) {
    stages.push_back(std::move(stage));
    return *this;
  }
  std::size_t size() const { return stages.size(); }

  /// True when every stage is set and its options are valid.
  bool validate(std::string* why = nullptr) const {
    for (std::size_t i = 0; i < stages.size(); ++i) {
      if (stages[i].empty()) {
        if (why) *why = "stage " + std::to_string(i) + " is empty";
        return false;
      }
      if (!detail::stage_options_ok(stages[i], why)) return false;
    }
    return true;
  }

  /// As Pipeline::run.
  PipelineRun run(CandidateSet<S>& set, const RefineContext<S>& context) const {
    std::string why;
    for (std::size_t i = 0; i < stages.size(); ++i) {
      if (stages[i].empty()) return {PipelineStatus::kInvalidOptions, "stage " + std::to_string(i) + " is empty"};
    }
    PipelineRun run = detail::check_pipeline(context, [&](auto&& f) {
      for (const AnyStage<S>& s : stages) f(s);
    });
    if (!run.ok()) return run;
    set.reports.clear();
    set.reports.reserve(stages.size());
    for (std::size_t i = 0; i < stages.size(); ++i) detail::run_stage(stages[i], static_cast<int>(i), set, context);
    return run;
  }
};

}  // namespace cpatch
