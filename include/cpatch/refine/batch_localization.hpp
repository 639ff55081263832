#pragma once
/// \file
/// Stage III in one call (the paper's Steps 7 and 9): fit and validate a
/// patch for every seed neighbourhood of an object, across threads.
///
/// Input: the points (sensor frame; e.g. an organized cloud's grid, NaN
/// where there is no return), their covariances (one per point, or a
/// SensorModel, or none for unit weights) and the neighbourhoods as index
/// lists into the points (NeighbourhoodList). Finding seeds and
/// neighbourhoods is not done here, so any source works.
///
/// Output: one LocalizedPatch per neighbourhood, in neighbourhood order.
/// Each result depends only on its own neighbourhood's points and the
/// options, so the output is bit-identical for any thread count.
///
/// Threads: the caller plus threads - 1 std::threads take neighbourhoods
/// from a shared atomic counter (work stealing, one at a time: patches
/// differ in cost by their point counts and iterations). Each thread has
/// its own FitWorkspace and gather buffers, grown for the largest
/// neighbourhood before the threads start and kept by the BatchLocalizer
/// between calls: a call after one with neighbourhoods as large allocates
/// only the threads themselves and the messages of failed fits (and the
/// output vector on growth).
///
/// \code
///   BatchLocalizer<double, float> localizer;            // keep it: its buffers stay warm
///   BatchLocalizationOptions o;
///   o.threads = 2;
///   BatchLocalizationResult<double> r;
///   localizer.localize(cloud.points, DisparityRangeError::kinect(), list, o, &r);
///   CandidateSet<double> set = make_candidates(r);      // then a refinement pipeline
/// \endcode
///
/// Thread safety: a BatchLocalizer is not shareable between concurrent
/// calls; use one per calling thread.

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "cpatch/fit/patch_fitter.hpp"
#include "cpatch/refine/candidate.hpp"
#include "cpatch/refine/neighbourhood_list.hpp"
#include "cpatch/validate/patch_validation.hpp"

namespace cpatch {

struct BatchLocalizationOptions {
  /// Threads, the caller included, in [0, 256]; 0 takes
  /// std::thread::hardware_concurrency(). Never more than the neighbourhoods.
  int threads = 1;
  FitOptions fit;                ///< Step 7
  ValidationOptions validation;  ///< Step 9 (set neighbourhood_radius to the r-ball radius)

  bool validate(std::string* why = nullptr) const {
    if (threads < 0 || threads > 256) {
      if (why) *why = "BatchLocalizationOptions.threads = " + std::to_string(threads) + ", expected in [0, 256]";
      return false;
    }
    return fit.validate(why) && validation.validate(why);
  }
  /// The thread count `threads` stands for.
  int resolved_threads() const {
    return threads > 0 ? threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  }
};

enum class LocalizationStatus {
  kOk,
  kInvalidOptions,  ///< BatchLocalizationOptions or the sensor model failed validation
  kInvalidInput,    ///< an index out of range, or covariances not one per point
  kWorkerFailure,   ///< a worker threw (e.g. std::bad_alloc); message has what()
};

inline const char* to_string(LocalizationStatus s) {
  switch (s) {
    case LocalizationStatus::kOk: return "ok";
    case LocalizationStatus::kInvalidOptions: return "invalid_options";
    case LocalizationStatus::kInvalidInput: return "invalid_input";
    case LocalizationStatus::kWorkerFailure: return "worker_failure";
  }
  return "unknown";
}

template <typename S>
struct LocalizedPatch {
  FitResult<S> fit;
  /// Step 9's numbers and verdict when the fit succeeded; verdict kNoPoints
  /// (nothing judged) when it did not.
  PatchValidation<S> validation;
  int neighbourhood_size = 0;  ///< indices in the neighbourhood (finite or not)

  bool accepted() const { return fit.ok() && validation.accepted(); }
};

template <typename S>
struct BatchLocalizationResult {
  LocalizationStatus status = LocalizationStatus::kOk;
  std::string message;                      ///< empty when ok
  std::vector<LocalizedPatch<S>> patches;   ///< one per neighbourhood, in order (empty on failure)
  int fitted = 0;        ///< patches whose fit succeeded
  int accepted = 0;      ///< of those, patches whose validation verdict is kAccepted
  int threads_used = 0;  ///< threads that took part, the caller included

  bool ok() const { return status == LocalizationStatus::kOk; }
};

/// S: the fit's scalar; P: the points' scalar.
template <typename S, typename P = float>
class BatchLocalizer {
 public:
  /// With per-point covariances (`covariances` parallel to `points`, or
  /// empty for unit weights).
  void localize(Span<const Vec3<P>> points, Span<const Mat3<S>> covariances, const NeighbourhoodList& neighbourhoods,
                const BatchLocalizationOptions& options, BatchLocalizationResult<S>* out) {
    run({points, covariances, nullptr}, neighbourhoods, options, out);
  }
  /// With covariances from a range-sensor error model.
  void localize(Span<const Vec3<P>> points, const SensorModel& sensor, const NeighbourhoodList& neighbourhoods,
                const BatchLocalizationOptions& options, BatchLocalizationResult<S>* out) {
    run({points, {}, &sensor}, neighbourhoods, options, out);
  }

 private:
  struct Input {
    Span<const Vec3<P>> points;
    Span<const Mat3<S>> covariances;
    const SensorModel* sensor;
  };
  struct Worker {
    FitWorkspace<S> fit;
    std::vector<Vec3<P>> points;
    std::vector<Mat3<S>> covariances;

    /// For neighbourhoods of up to `n` indices, before the threads start:
    /// which worker takes which neighbourhood depends on scheduling, and a
    /// worker that grew on its own first fit made whether a warm call
    /// allocates depend on it too.
    void reserve(std::size_t n, bool with_covariances) {
      fit.reserve(static_cast<int>(n));
      points.reserve(n);
      if (with_covariances) covariances.reserve(n);
    }
  };

  static void fail(BatchLocalizationResult<S>* out, LocalizationStatus s, std::string message) {
    out->status = s;
    out->message = std::move(message);
    out->patches.clear();
    out->fitted = out->accepted = out->threads_used = 0;
  }

  static bool check(const Input& in, const NeighbourhoodList& nbs, const BatchLocalizationOptions& o,
                    BatchLocalizationResult<S>* out) {
    std::string why;
    if (!o.validate(&why) || (in.sensor && !validate(*in.sensor, &why))) {
      fail(out, LocalizationStatus::kInvalidOptions, why);
      return false;
    }
    if (!in.covariances.empty() && in.covariances.size() != in.points.size()) {
      fail(out, LocalizationStatus::kInvalidInput,
           "covariances has " + std::to_string(in.covariances.size()) + " entries, expected one per point (" +
               std::to_string(in.points.size()) + ") or none");
      return false;
    }
    for (int i = 0; i < nbs.size(); ++i) {
      for (const std::uint32_t k : nbs[i]) {
        if (k >= in.points.size()) {
          fail(out, LocalizationStatus::kInvalidInput,
               "neighbourhood " + std::to_string(i) + " has index " + std::to_string(k) + ", beyond the " +
                   std::to_string(in.points.size()) + " points");
          return false;
        }
      }
    }
    return true;
  }

  /// Steps 7 and 9 for one neighbourhood.
  static void localize_one(Worker& w, const Input& in, Span<const std::uint32_t> idx,
                           const BatchLocalizationOptions& o, LocalizedPatch<S>& out) {
    const std::size_t n = idx.size();
    w.points.resize(n);
    for (std::size_t k = 0; k < n; ++k) w.points[k] = in.points[idx[k]];
    const Span<const Vec3<P>> pts(w.points.data(), n);
    if (in.sensor) {
      out.fit = fit_patch<S, P>(pts, *in.sensor, o.fit, w.fit);
    } else {
      w.covariances.resize(in.covariances.empty() ? 0 : n);
      for (std::size_t k = 0; k < w.covariances.size(); ++k) w.covariances[k] = in.covariances[idx[k]];
      out.fit = fit_patch<S, P>(pts, Span<const Mat3<S>>(w.covariances.data(), w.covariances.size()), o.fit, w.fit);
    }
    out.neighbourhood_size = static_cast<int>(n);
    if (out.fit.ok()) {
      out.validation = validate_patch<S, P>(out.fit.patch, pts, o.validation);
    } else {
      out.validation = PatchValidation<S>{};
      out.validation.verdict = PatchVerdict::kNoPoints;
    }
  }

  void run(const Input& in, const NeighbourhoodList& nbs, const BatchLocalizationOptions& o,
           BatchLocalizationResult<S>* out) {
    if (!check(in, nbs, o, out)) return;
    const int n = nbs.size();
    const int threads = std::max(1, std::min(o.resolved_threads(), n));
    if (static_cast<int>(workers_.size()) < threads) workers_.resize(static_cast<std::size_t>(threads));
    for (int t = 0; t < threads; ++t) workers_[static_cast<std::size_t>(t)].reserve(nbs.largest(), !in.covariances.empty());
    out->patches.resize(static_cast<std::size_t>(n));
    std::atomic<int> next{0};
    std::atomic<bool> failed{false};
    std::mutex failure_mutex;
    std::string failure;
    auto work = [&](int t) noexcept {
      try {
        for (int i = next.fetch_add(1, std::memory_order_relaxed); i < n && !failed.load(std::memory_order_relaxed);
             i = next.fetch_add(1, std::memory_order_relaxed)) {
          localize_one(workers_[static_cast<std::size_t>(t)], in, nbs[i], o, out->patches[static_cast<std::size_t>(i)]);
        }
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failed.exchange(true)) failure = e.what();
      } catch (...) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failed.exchange(true)) failure = "unknown exception";
      }
    };
    std::vector<std::thread> pool;
    try {
      pool.reserve(static_cast<std::size_t>(threads - 1));
      for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
    } catch (const std::exception&) {
      // Fewer threads than asked (std::system_error, std::bad_alloc): the
      // ones running and the caller still cover every neighbourhood.
    }
    work(0);
    for (std::thread& th : pool) th.join();
    if (failed.load()) return fail(out, LocalizationStatus::kWorkerFailure, "a localization worker threw: " + failure);
    finish(out, static_cast<int>(pool.size()) + 1);
  }

  static void finish(BatchLocalizationResult<S>* out, int threads_used) {
    out->status = LocalizationStatus::kOk;
    out->message.clear();
    out->fitted = out->accepted = 0;
    for (const LocalizedPatch<S>& p : out->patches) {
      out->fitted += p.fit.ok() ? 1 : 0;
      out->accepted += p.accepted() ? 1 : 0;
    }
    out->threads_used = threads_used;
  }

  std::vector<Worker> workers_;
};

/// One-shot forms (a fresh localizer: its buffers are allocated per call).
template <typename S, typename P>
BatchLocalizationResult<S> localize_patches(Span<const Vec3<P>> points, const SensorModel& sensor,
                                            const NeighbourhoodList& neighbourhoods,
                                            const BatchLocalizationOptions& options = {}) {
  BatchLocalizer<S, P> localizer;
  BatchLocalizationResult<S> out;
  localizer.localize(points, sensor, neighbourhoods, options, &out);
  return out;
}
template <typename S, typename P>
BatchLocalizationResult<S> localize_patches(Span<const Vec3<P>> points, Span<const Mat3<S>> covariances,
                                            const NeighbourhoodList& neighbourhoods,
                                            const BatchLocalizationOptions& options = {}) {
  BatchLocalizer<S, P> localizer;
  BatchLocalizationResult<S> out;
  localizer.localize(points, covariances, neighbourhoods, options, &out);
  return out;
}

/// The candidates of a localization, one per neighbourhood in order
/// (Candidate::seed = its index). Failed fits are dropped at once with
/// kFitFailed (dropped_by kDroppedBeforePipeline, value: the FitStatus);
/// the rest are kept with the fitted patch as their pose. Reuses the set's
/// storage and clears its reports.
template <typename S>
void make_candidates(const BatchLocalizationResult<S>& localization, CandidateSet<S>* set) {
  set->candidates.resize(localization.patches.size());
  set->reports.clear();
  set->updated_object.reset();
  set->stage_index = kDroppedBeforePipeline;
  for (std::size_t i = 0; i < localization.patches.size(); ++i) {
    const LocalizedPatch<S>& lp = localization.patches[i];
    Candidate<S>& c = set->candidates[i];
    c = Candidate<S>{};
    c.seed = static_cast<int>(i);
    c.fit = FitSummary<S>::of(lp.fit);
    c.validation = lp.validation;
    if (lp.fit.ok()) {
      c.patch = lp.fit.patch;
      c.T_sensor_grasp = c.patch.pose();
      c.T_sensor_hand = c.T_sensor_grasp;
    } else {
      c.reason = DropReason::kFitFailed;
      c.dropped_by = kDroppedBeforePipeline;
      c.drop_value = static_cast<double>(lp.fit.status);
    }
  }
}

template <typename S>
CandidateSet<S> make_candidates(const BatchLocalizationResult<S>& localization) {
  CandidateSet<S> set;
  make_candidates(localization, &set);
  return set;
}

}  // namespace cpatch
