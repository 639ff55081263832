#pragma once
/// \file
/// The valve-turning task end to end on one organized frame (the paper's
/// Stages II-IV): Method I finds the valve rings, seeds are spread over each
/// ring by Eq. 2, a hand-sized patch is fitted and validated at each seed
/// (batch localization), and the refinement pipeline (ValveGraspPipeline,
/// Steps 8-14) turns them into one grasp per valve for the given arm.
///
/// `baseline = true` runs the paper's baseline instead: no patches; hand
/// poses on the detected circle itself, z along the detected normal, y
/// toward the detected centre, palm on the ring's centre circle, then the
/// same reachability and minimum-torque stages pick one. Its accuracy is
/// the detection's.
///
/// \code
///   ValveTaskOptions o;                       // defaults: the paper's settings
///   o.hand_half_size_m = 0.04;
///   ValveTask task(make_coman_like_upper_body(T_sensor_base), o);
///   ValveTaskResult r;
///   task.run(cloud, intrinsics, &r);          // keep `task`: its buffers stay warm
///   for (const ValveTaskValve& v : r.valves) if (v.grasp.found()) use(v.grasp.T_sensor_hand);
/// \endcode
///
/// The stages are the refine module's; the task only chains them, picks the
/// seeds, sets the patch radius and turn angle into the stage options and
/// times every step. Thread safety: one ValveTask per calling thread.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "cpatch/cloud/intrinsics_estimation.hpp"
#include "cpatch/cloud/neighbourhood.hpp"
#include "cpatch/cloud/organized_cloud.hpp"
#include "cpatch/cloud/organized_view.hpp"
#include "cpatch/cloud/seeds.hpp"
#include "cpatch/detect/cluster_models.hpp"
#include "cpatch/refine/batch_localization.hpp"
#include "cpatch/refine/grasp_affordance.hpp"
#include "cpatch/refine/valve_pipeline.hpp"
#include "cpatch/robot/chain.hpp"
#include "cpatch/task/patch_status.hpp"
#include "cpatch/task/stage_timing.hpp"

namespace cpatch {

enum class SeedPlacement : int {
  /// The ring split into n_s equal sectors about the detected axis; in each,
  /// the ring inlier nearest the sector's middle angle (even coverage,
  /// deterministic).
  kSectors = 0,
  /// n_s ring inliers uniformly at random (the paper's wording), from `seed`.
  kUniform = 1,
};

struct ValveTaskOptions {
  double hand_half_size_m = 0.04;  ///< r: patch (r-ball) radius and the hand's half-size [m], in (0, 0.5]
  double turn_deg = -20.0;         ///< the turn the arm must follow (Step 12) [deg], in [-360, 360]
  double seed_oversampling = 1.2;  ///< p_s of Eq. 2, in (0, 10]
  int seeds_per_ring = 0;          ///< > 0 overrides Eq. 2, in [0, 1000]
  SeedPlacement seed_placement = SeedPlacement::kSectors;
  std::uint64_t seed = 1;          ///< for kUniform
  bool baseline = false;           ///< the paper's baseline (see the file comment)
  int max_valves = 8;              ///< valves refined per frame (the most inliers first), in [1, 64]
  ClusterModelOptions detection;   ///< Method I
  BatchLocalizationOptions localization;  ///< Steps 7 and 9 (validation.neighbourhood_radius is set from r)
  SensorModel sensor = DisparityRangeError::kinect();  ///< per-point covariances of the fit
  /// Steps 8-14. curvature.hand_half_size_m and reachability.turn_deg are
  /// overwritten from hand_half_size_m and turn_deg at every run.
  ValveGraspPipeline pipeline;

  bool validate(std::string* why = nullptr) const {
    auto fail = [&](const std::string& m) {
      if (why) *why = "ValveTaskOptions." + m;
      return false;
    };
    if (!(std::isfinite(hand_half_size_m) && hand_half_size_m > 0 && hand_half_size_m <= 0.5))
      return fail("hand_half_size_m = " + std::to_string(hand_half_size_m) + ", expected in (0, 0.5]");
    if (!(std::isfinite(turn_deg) && std::abs(turn_deg) <= 360))
      return fail("turn_deg = " + std::to_string(turn_deg) + ", expected in [-360, 360]");
    if (!(std::isfinite(seed_oversampling) && seed_oversampling > 0 && seed_oversampling <= 10))
      return fail("seed_oversampling = " + std::to_string(seed_oversampling) + ", expected in (0, 10]");
    if (seeds_per_ring < 0 || seeds_per_ring > 1000)
      return fail("seeds_per_ring = " + std::to_string(seeds_per_ring) + ", expected in [0, 1000]");
    const int sp = static_cast<int>(seed_placement);
    if (sp < 0 || sp > 1) return fail("seed_placement = " + std::to_string(sp) + ", expected sectors or uniform");
    if (max_valves < 1 || max_valves > 64)
      return fail("max_valves = " + std::to_string(max_valves) + ", expected in [1, 64]");
    std::string inner;
    if (!detection.validate(&inner)) return fail("detection: " + inner);
    if (!localization.validate(&inner)) return fail("localization: " + inner);
    if (!cpatch::validate(sensor, &inner)) return fail("sensor: " + inner);
    if (!pipeline.validate(&inner)) return fail("pipeline: " + inner);
    return true;
  }
};

enum class ValveTaskStatus {
  kOk,               ///< the frame was processed (valves may be empty: see ValveTaskResult::valves)
  kInvalidOptions,   ///< ValveTaskOptions or the robot failed validation; message names the field
  kNotOrganized,     ///< the cloud is not a grid (height or width 1) or its arrays disagree
  kNoValidPoints,    ///< no finite point
  kNoIntrinsics,     ///< none given, none in the cloud and none could be estimated
  kDetectionFailed,  ///< Method I failed for another reason (message)
  kLocalizationFailed,  ///< the batch localization failed (message)
};

inline const char* to_string(ValveTaskStatus s) {
  switch (s) {
    case ValveTaskStatus::kOk: return "ok";
    case ValveTaskStatus::kInvalidOptions: return "invalid_options";
    case ValveTaskStatus::kNotOrganized: return "not_organized";
    case ValveTaskStatus::kNoValidPoints: return "no_valid_points";
    case ValveTaskStatus::kNoIntrinsics: return "no_intrinsics";
    case ValveTaskStatus::kDetectionFailed: return "detection_failed";
    case ValveTaskStatus::kLocalizationFailed: return "localization_failed";
  }
  return "unknown";
}

/// One patch (or, for the baseline, one hand pose on the detected circle).
struct ValveTaskPatch {
  int seed_index = -1;        ///< grid index of the seed pixel (-1 for baseline poses)
  bool fitted = false;        ///< false: the fit failed, `patch` is a placeholder at the seed point
  Patch<double> patch;        ///< in the grasp frame once GraspFrameStage ran, else as fitted
  double residual = std::numeric_limits<double>::quiet_NaN();  ///< RMS [m]; NaN when not fitted
  double coverage = std::numeric_limits<double>::quiet_NaN();  ///< [0, 1]; NaN when not fitted
  DropReason reason = DropReason::kNone;
  PatchStatus status = PatchStatus::kAccepted;
};

struct ValveTaskValve {
  ValveDetection detection;               ///< Method I's ring (centre circle, normal toward the sensor)
  std::vector<ValveTaskPatch> patches;    ///< in seed order
  std::vector<StageReport> reports;       ///< the refinement stages' reports
  GraspAffordance<double> grasp;          ///< status kFound or the reason there is none
  std::optional<double> refined_radius;   ///< Step 14's radius [m] (patches mode, grasp found)
};

struct ValveTaskResult {
  ValveTaskStatus status = ValveTaskStatus::kOk;
  std::string message;                 ///< empty when ok
  std::vector<ValveTaskValve> valves;  ///< the detected valves, most ring inliers first
  StageTimings timings;                ///< per step [ms] and "total"
  bool ok() const { return status == ValveTaskStatus::kOk; }
};

namespace detail {

/// Grid indices of n seeds on a ring's inliers, one per angular sector of
/// the detected circle (inliers nearest each sector's middle), in angular order.
inline void sector_seeds(const OrganizedView& view, const ValveDetection& v, int n, std::vector<std::uint32_t>* out) {
  out->clear();
  if (n <= 0) return;
  const Vec3d a = v.ring.normal, u = a.unitOrthogonal(), w = a.cross(u);
  const double sector = 2.0 * kPi<double> / n;
  std::vector<double> best(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
  std::vector<std::uint32_t> pick(static_cast<std::size_t>(n), std::numeric_limits<std::uint32_t>::max());
  for (const std::uint32_t i : v.inliers) {
    if (i >= view.size() || !view.is_valid(i)) continue;
    const Vec3d d = view.point(i).cast<double>() - v.ring.centre;
    const double angle = std::atan2(d.dot(w), d.dot(u)) + kPi<double>;  // [0, 2 pi]
    const int k = std::min(n - 1, static_cast<int>(angle / sector));
    const double off = std::abs(angle - (k + 0.5) * sector);
    if (off < best[static_cast<std::size_t>(k)]) {
      best[static_cast<std::size_t>(k)] = off;
      pick[static_cast<std::size_t>(k)] = i;
    }
  }
  for (const std::uint32_t i : pick) {
    if (i != std::numeric_limits<std::uint32_t>::max()) out->push_back(i);
  }
}

/// The baseline's hand pose at angle `t` on the detected circle: palm on the
/// centre circle, z along the detected normal, y toward the detected centre.
inline Patch<double> baseline_pose(const Circle3d& ring, double t, double hand_half_size) {
  const Vec3d z = ring.normal, u = z.unitOrthogonal(), w = z.cross(u);
  const Vec3d radial = std::cos(t) * u + std::sin(t) * w;
  const Vec3d y = -radial;
  Mat3d R;
  R << y.cross(z), y, z;
  return Patch<double>(Surface<double>::plane(), Bound<double>::circle(hand_half_size),
                       {R, ring.centre + ring.radius * radial});
}

}  // namespace detail

class ValveTask {
 public:
  /// `robot`: the arm whose tool frame is the hand, with T_sensor_base set.
  ValveTask(KinematicChain robot, ValveTaskOptions options)
      : robot_(std::move(robot)), options_(std::move(options)) {}
  explicit ValveTask(KinematicChain robot) : ValveTask(std::move(robot), ValveTaskOptions()) {}

  const ValveTaskOptions& options() const { return options_; }
  ValveTaskOptions& options() { return options_; }
  const KinematicChain& robot() const { return robot_; }
  /// Moves the arm's base (e.g. the robot walked, or the sensor moved).
  void set_T_sensor_base(const RigidTransformd& T_sensor_base) { robot_.set_T_sensor_base(T_sensor_base); }

  /// With the cloud's own intrinsics, or estimated from the grid when it has none.
  void run(const OrganizedCloud& cloud, ValveTaskResult* out) {
    run_impl(cloud, cloud.intrinsics ? &*cloud.intrinsics : nullptr, out);
  }
  void run(const OrganizedCloud& cloud, const PinholeIntrinsics& intrinsics, ValveTaskResult* out) {
    run_impl(cloud, &intrinsics, out);
  }
  ValveTaskResult run(const OrganizedCloud& cloud) {
    ValveTaskResult r;
    run(cloud, &r);
    return r;
  }

 private:
  using Clock = std::chrono::steady_clock;

  static void fail(ValveTaskResult* out, ValveTaskStatus s, std::string m) {
    out->status = s;
    out->message = std::move(m);
    out->valves.clear();
  }

  bool check_input(const OrganizedCloud& cloud, const PinholeIntrinsics* K, ValveTaskResult* out) {
    std::string why;
    if (!options_.validate(&why)) return fail(out, ValveTaskStatus::kInvalidOptions, why), false;
    if (!cloud.validate(&why)) return fail(out, ValveTaskStatus::kNotOrganized, why), false;
    if (cloud.width < 2 || cloud.height < 2)
      return fail(out, ValveTaskStatus::kNotOrganized,
                  "the valve task needs an organized cloud, got " + std::to_string(cloud.width) + "x" +
                      std::to_string(cloud.height)),
             false;
    if (cloud.finite_count() == 0) return fail(out, ValveTaskStatus::kNoValidPoints, "the cloud has no valid points"), false;
    if (K && !(K->width == cloud.width && K->height == cloud.height))
      return fail(out, ValveTaskStatus::kInvalidOptions,
                  "intrinsics are for " + std::to_string(K->width) + "x" + std::to_string(K->height) +
                      " images, the cloud is " + std::to_string(cloud.width) + "x" + std::to_string(cloud.height)),
             false;
    return true;
  }

  /// The view with intrinsics (given, or estimated); false after fail().
  bool make_view(const OrganizedCloud& cloud, const PinholeIntrinsics* K, OrganizedView* view, ValveTaskResult* out) {
    *view = OrganizedView::of(cloud);
    if (K) {
      *view = view->with_intrinsics(*K);
      return true;
    }
    const IntrinsicsEstimate e = estimate_intrinsics(*view);
    if (!e.ok()) return fail(out, ValveTaskStatus::kNoIntrinsics, "cannot estimate intrinsics: " + e.message), false;
    *view = view->with_intrinsics(e.intrinsics);
    return true;
  }

  void run_impl(const OrganizedCloud& cloud, const PinholeIntrinsics* K, ValveTaskResult* out) {
    const Clock::time_point start = Clock::now();
    out->status = ValveTaskStatus::kOk;
    out->message.clear();
    out->valves.clear();
    out->timings.clear();
    if (!check_input(cloud, K, out)) return;
    OrganizedView view;
    if (!make_view(cloud, K, &view, out)) return;
    ScopedTimer detect_timer(&out->timings, "detection");
    detect_cluster_models(view, options_.detection, &detect_ws_, &detection_);
    detect_timer.stop();
    if (!detection_.ok()) {
      const ValveTaskStatus s = detection_.status == DetectStatus::kNoValidPoints ? ValveTaskStatus::kNoValidPoints
                                                                                 : ValveTaskStatus::kDetectionFailed;
      return fail(out, s, "valve detection: " + detection_.message);
    }
    std::vector<std::size_t> order(detection_.valves.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return detection_.valves[a].inliers.size() > detection_.valves[b].inliers.size();
    });
    if (order.size() > static_cast<std::size_t>(options_.max_valves)) order.resize(options_.max_valves);
    for (const std::size_t i : order) {
      ValveTaskValve& v = out->valves.emplace_back();
      v.detection = detection_.valves[i];
      const bool ok = options_.baseline ? run_baseline(v, out) : run_patches(view, cloud, v, out);
      if (!ok) return;
    }
    out->timings.add("total", std::chrono::duration<double, std::milli>(Clock::now() - start).count());
  }

  int seed_count(const ValveDetection& d) const {
    if (options_.seeds_per_ring > 0) return options_.seeds_per_ring;
    return static_cast<int>(valve_seed_count(d.ring.radius, options_.hand_half_size_m, options_.seed_oversampling));
  }

  /// Stage III for one valve, then Stage IV; false after fail().
  bool run_patches(const OrganizedView& view, const OrganizedCloud& cloud, ValveTaskValve& v, ValveTaskResult* out) {
    ScopedTimer seeds_timer(&out->timings, "seeds");
    const int n = seed_count(v.detection);
    if (options_.seed_placement == SeedPlacement::kSectors) {
      detail::sector_seeds(view, v.detection, n, &seeds_);
    } else {
      seeds_ = uniform_seeds(view, Span<const std::uint32_t>(v.detection.inliers), static_cast<std::size_t>(n),
                             options_.seed);
    }
    seeds_timer.stop();
    ScopedTimer nb_timer(&out->timings, "neighbourhoods");
    const float r = static_cast<float>(options_.hand_half_size_m);
    neighbourhoods_.clear();
    for (const std::uint32_t s : seeds_) {
      radius_neighbourhood(view, s, r, &nb_);  // seeds are valid points: kOk, or an empty list
      neighbourhoods_.add(nb_.indices());
    }
    nb_timer.stop();
    ScopedTimer fit_timer(&out->timings, "localization");
    BatchLocalizationOptions lo = options_.localization;
    lo.validation.neighbourhood_radius = options_.hand_half_size_m;
    localizer_.localize(Span<const Vec3f>(cloud.points), options_.sensor, neighbourhoods_, lo,
                        &localization_);
    fit_timer.stop();
    if (!localization_.ok()) return fail(out, ValveTaskStatus::kLocalizationFailed, localization_.message), false;
    make_candidates(localization_, &set_);
    refine(v, out);
    v.patches.resize(set_.candidates.size());
    for (std::size_t k = 0; k < set_.candidates.size(); ++k) {
      const Candidate<double>& c = set_.candidates[k];
      ValveTaskPatch& p = v.patches[k];
      p.seed_index = static_cast<int>(seeds_[k]);
      p.fitted = c.fit.ok();
      p.patch = p.fitted ? c.patch
                         : Patch<double>(Surface<double>::plane(), Bound<double>::circle(options_.hand_half_size_m),
                                         {Mat3d::Identity(), view.point(seeds_[k]).cast<double>()});
      if (p.fitted) {
        p.residual = double(c.validation.residual);
        p.coverage = double(c.validation.coverage);
      }
    }
    if (v.grasp.found() && v.grasp.object.radius) v.refined_radius = double(*v.grasp.object.radius);
    return true;
  }

  /// The baseline: hand poses on the detected circle, reachability and
  /// minimum torque only. Always succeeds.
  bool run_baseline(ValveTaskValve& v, ValveTaskResult* out) {
    ScopedTimer timer(&out->timings, "baseline_poses");
    const int n = std::max(1, seed_count(v.detection));
    set_.candidates.assign(static_cast<std::size_t>(n), Candidate<double>{});
    set_.reports.clear();
    set_.updated_object.reset();
    for (int k = 0; k < n; ++k) {
      Candidate<double>& c = set_.candidates[static_cast<std::size_t>(k)];
      c.seed = k;
      c.patch = detail::baseline_pose(v.detection.ring, 2.0 * kPi<double> * k / n, options_.hand_half_size_m);
      c.T_sensor_hand = c.patch.pose();
      c.fit.status = FitStatus::kConverged;
    }
    timer.stop();
    Pipeline<ReachabilityStage, MinTorqueStage> pipeline;
    pipeline.stage<ReachabilityStage>() = options_.pipeline.stage<ReachabilityStage>();
    pipeline.stage<ReachabilityStage>().options.turn_deg = options_.turn_deg;
    pipeline.stage<MinTorqueStage>() = options_.pipeline.stage<MinTorqueStage>();
    run_timed(pipeline, context_for(v.detection), v, out);
    v.patches.resize(set_.candidates.size());
    for (std::size_t k = 0; k < set_.candidates.size(); ++k) {
      v.patches[k].patch = set_.candidates[k].patch;
      v.patches[k].fitted = true;
    }
    fill_status(v);
    return true;
  }

  RefineContext<double> context_for(const ValveDetection& d) const {
    RefineContext<double> ctx;
    ctx.object = ObjectModel<double>::circle(d.ring.centre, d.ring.normal, d.ring.radius);
    ctx.robot = &robot_;
    return ctx;
  }

  void refine(ValveTaskValve& v, ValveTaskResult* out) {
    ValveGraspPipeline pipeline = options_.pipeline;
    pipeline.stage<CurvatureStage>().options.hand_half_size_m = options_.hand_half_size_m;
    pipeline.stage<ReachabilityStage>().options.turn_deg = options_.turn_deg;
    run_timed(pipeline, context_for(v.detection), v, out);
    fill_status(v);
  }

  /// Pipeline::run with each stage timed (the same checks and loop step).
  template <typename PipelineT>
  void run_timed(const PipelineT& pipeline, const RefineContext<double>& ctx, ValveTaskValve& v, ValveTaskResult* out) {
    const PipelineRun run = detail::check_pipeline(ctx, [&](auto&& f) { pipeline.for_each(f); });
    if (!run.ok()) {
      v.grasp.status = run.status == PipelineStatus::kInvalidOptions ? GraspStatus::kInvalidOptions
                                                                     : GraspStatus::kInvalidContext;
      v.grasp.message = run.message;
      v.grasp.object = ctx.object;
      return;
    }
    set_.reports.clear();
    int index = 0;
    pipeline.for_each([&](const auto& stage) {
      ScopedTimer t(&out->timings, stage.name());
      detail::run_stage(stage, index++, set_, ctx);
    });
    v.grasp = select_grasp(set_, ctx);
    v.reports = set_.reports;
  }

  void fill_status(ValveTaskValve& v) const {
    v.patches.resize(set_.candidates.size());
    for (std::size_t k = 0; k < set_.candidates.size(); ++k) {
      const Candidate<double>& c = set_.candidates[k];
      v.patches[k].reason = c.reason;
      v.patches[k].status = patch_status(c.reason, v.grasp.found() && v.grasp.candidate == static_cast<int>(k));
    }
  }

  KinematicChain robot_;
  ValveTaskOptions options_;
  ClusterModelsWorkspace detect_ws_;
  ClusterModelsResult detection_;
  std::vector<std::uint32_t> seeds_;
  Neighbourhood nb_;
  NeighbourhoodList neighbourhoods_;
  BatchLocalizer<double, float> localizer_;
  BatchLocalizationResult<double> localization_;
  CandidateSet<double> set_;
};

}  // namespace cpatch
