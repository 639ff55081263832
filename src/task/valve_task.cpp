// ValveTask::run, compiled once (see include/cpatch/task/valve_task.hpp).
#include "cpatch/task/valve_task.hpp"

#include <algorithm>
#include <chrono>

#include "cpatch/cloud/intrinsics_estimation.hpp"
#include "cpatch/cloud/organized_view.hpp"
#include "cpatch/cloud/seeds.hpp"

namespace cpatch {

namespace {

using Clock = std::chrono::steady_clock;

/// Grid indices of n seeds on a ring's inliers, one per angular sector of
/// the detected circle (the inlier nearest each sector's middle angle), in
/// angular order.
void sector_seeds(const OrganizedView& view, const ValveDetection& v, int n, std::vector<std::uint32_t>* out) {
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
Patch<double> baseline_pose(const Circle3d& ring, double t, double hand_half_size) {
  const Vec3d z = ring.normal, u = z.unitOrthogonal(), w = z.cross(u);
  const Vec3d radial = std::cos(t) * u + std::sin(t) * w;
  const Vec3d y = -radial;
  Mat3d R;
  R << y.cross(z), y, z;
  return Patch<double>(Surface<double>::plane(), Bound<double>::circle(hand_half_size),
                       {R, ring.centre + ring.radius * radial});
}

void fail(ValveTaskResult* out, ValveTaskStatus s, std::string m) {
  out->status = s;
  out->message = std::move(m);
  out->valves.clear();
}

bool check_input(const ValveTaskOptions& options, const OrganizedCloud& cloud, const PinholeIntrinsics* K,
                 ValveTaskResult* out) {
  std::string why;
  if (!options.validate(&why)) return fail(out, ValveTaskStatus::kInvalidOptions, why), false;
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

int seed_count(const ValveTaskOptions& o, const ValveDetection& d) {
  if (o.seeds_per_ring > 0) return o.seeds_per_ring;
  return static_cast<int>(valve_seed_count(d.ring.radius, o.hand_half_size_m, o.seed_oversampling));
}

RefineContext<double> context_for(const ValveTaskOptions& o, const ValveDetection& d, const KinematicChain& robot) {
  RefineContext<double> ctx;
  ctx.object = d.tube_radius > 0 ? ObjectModel<double>::ring(d.ring.centre, d.ring.normal, d.ring.radius, d.tube_radius)
                                 : ObjectModel<double>::circle(d.ring.centre, d.ring.normal, d.ring.radius);
  ctx.approach = o.approach;
  ctx.sensor = o.sensor;
  ctx.robot = &robot;
  return ctx;
}

}  // namespace

struct ValveTask::Buffers {
  ClusterModelsWorkspace detect_ws;
  ClusterModelsResult detection;
  std::vector<std::uint32_t> seeds;
  Neighbourhood nb;
  NeighbourhoodList neighbourhoods;
  BatchLocalizer<double, float> localizer;
  BatchLocalizationResult<double> localization;
  CandidateSet<double> set;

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
    set.reports.clear();
    int index = 0;
    pipeline.for_each([&](const auto& stage) {
      ScopedTimer t(&out->timings, stage.name());
      detail::run_stage(stage, index++, set, ctx);
    });
    v.grasp = select_grasp(set, ctx);
    v.reports = set.reports;
  }

  void fill_status(ValveTaskValve& v) const {
    v.patches.resize(set.candidates.size());
    for (std::size_t k = 0; k < set.candidates.size(); ++k) {
      const Candidate<double>& c = set.candidates[k];
      v.patches[k].reason = c.reason;
      v.patches[k].status = patch_status(c.reason, v.grasp.found() && v.grasp.candidate == static_cast<int>(k));
    }
  }

  /// Stage III for one valve, then Stage IV; false after fail().
  bool run_patches(const ValveTaskOptions& o, const KinematicChain& robot, const OrganizedView& view,
                   const OrganizedCloud& cloud, ValveTaskValve& v, ValveTaskResult* out) {
    ScopedTimer seeds_timer(&out->timings, "seeds");
    const int n = seed_count(o, v.detection);
    if (o.seed_placement == SeedPlacement::kSectors) {
      sector_seeds(view, v.detection, n, &seeds);
    } else {
      seeds = uniform_seeds(view, Span<const std::uint32_t>(v.detection.inliers), static_cast<std::size_t>(n), o.seed);
    }
    seeds_timer.stop();
    ScopedTimer nb_timer(&out->timings, "neighbourhoods");
    neighbourhoods.clear();
    for (const std::uint32_t s : seeds) {
      radius_neighbourhood(view, s, static_cast<float>(o.hand_half_size_m), &nb);  // seeds are valid points
      neighbourhoods.add(nb.indices());
    }
    nb_timer.stop();
    ScopedTimer fit_timer(&out->timings, "localization");
    BatchLocalizationOptions lo = o.localization;
    lo.validation.neighbourhood_radius = o.hand_half_size_m;
    localizer.localize(Span<const Vec3f>(cloud.points), o.sensor, neighbourhoods, lo, &localization);
    fit_timer.stop();
    if (!localization.ok()) return fail(out, ValveTaskStatus::kLocalizationFailed, localization.message), false;
    make_candidates(localization, &set);
    ValveGraspPipeline pipeline = o.pipeline;
    pipeline.stage<CurvatureStage>().options.hand_half_size_m = o.hand_half_size_m;
    pipeline.stage<ReachabilityStage>().options.turn_deg = o.turn_deg;
    run_timed(pipeline, context_for(o, v.detection, robot), v, out);
    fill_status(v);
    for (std::size_t k = 0; k < set.candidates.size(); ++k) {
      const Candidate<double>& c = set.candidates[k];
      ValveTaskPatch& p = v.patches[k];
      p.seed_index = static_cast<int>(seeds[k]);
      p.fitted = c.fit.ok();
      p.patch = p.fitted ? c.patch
                         : Patch<double>(Surface<double>::plane(), Bound<double>::circle(o.hand_half_size_m),
                                         {Mat3d::Identity(), view.point(seeds[k]).cast<double>()});
      if (p.fitted) {
        p.residual = double(c.validation.residual);
        p.coverage = double(c.validation.coverage);
      }
    }
    if (v.grasp.found() && v.grasp.object.radius) v.refined_radius = double(*v.grasp.object.radius);
    return true;
  }

  /// The baseline: hand poses on the detected circle, then reachability and
  /// minimum torque only.
  void run_baseline(const ValveTaskOptions& o, const KinematicChain& robot, ValveTaskValve& v, ValveTaskResult* out) {
    ScopedTimer timer(&out->timings, "baseline_poses");
    const int n = std::max(1, seed_count(o, v.detection));
    set.candidates.assign(static_cast<std::size_t>(n), Candidate<double>{});
    set.reports.clear();
    set.updated_object.reset();
    for (int k = 0; k < n; ++k) {
      Candidate<double>& c = set.candidates[static_cast<std::size_t>(k)];
      c.seed = k;
      c.patch = baseline_pose(v.detection.ring, 2.0 * kPi<double> * k / n, o.hand_half_size_m);
      c.T_sensor_grasp = c.patch.pose();
      c.T_sensor_hand = c.T_sensor_grasp;
      c.fit.status = FitStatus::kConverged;
    }
    timer.stop();
    Pipeline<ReachabilityStage, MinTorqueStage> pipeline;
    pipeline.stage<ReachabilityStage>() = o.pipeline.stage<ReachabilityStage>();
    pipeline.stage<ReachabilityStage>().options.turn_deg = o.turn_deg;
    pipeline.stage<MinTorqueStage>() = o.pipeline.stage<MinTorqueStage>();
    run_timed(pipeline, context_for(o, v.detection, robot), v, out);
    fill_status(v);
    for (std::size_t k = 0; k < set.candidates.size(); ++k) {
      v.patches[k].patch = set.candidates[k].patch;
      v.patches[k].fitted = true;
    }
  }
};

ValveTask::ValveTask(KinematicChain robot, ValveTaskOptions options)
    : robot_(std::move(robot)), options_(std::move(options)), buffers_(std::make_unique<Buffers>()) {}
ValveTask::ValveTask(KinematicChain robot) : ValveTask(std::move(robot), ValveTaskOptions()) {}
ValveTask::~ValveTask() = default;
ValveTask::ValveTask(ValveTask&&) noexcept = default;
ValveTask& ValveTask::operator=(ValveTask&&) noexcept = default;

void ValveTask::run(const OrganizedCloud& cloud, ValveTaskResult* out) {
  run_impl(cloud, cloud.intrinsics ? &*cloud.intrinsics : nullptr, out);
}
void ValveTask::run(const OrganizedCloud& cloud, const PinholeIntrinsics& intrinsics, ValveTaskResult* out) {
  run_impl(cloud, &intrinsics, out);
}
ValveTaskResult ValveTask::run(const OrganizedCloud& cloud) {
  ValveTaskResult r;
  run(cloud, &r);
  return r;
}

void ValveTask::run_impl(const OrganizedCloud& cloud, const PinholeIntrinsics* K, ValveTaskResult* out) {
  const Clock::time_point start = Clock::now();
  out->status = ValveTaskStatus::kOk;
  out->message.clear();
  out->valves.clear();
  out->timings.clear();
  if (!check_input(options_, cloud, K, out)) return;
  OrganizedView view;
  if (!make_view(cloud, K, &view, out)) return;
  Buffers& b = *buffers_;
  ScopedTimer detect_timer(&out->timings, "detection");
  detect_cluster_models(view, options_.detection, &b.detect_ws, &b.detection);
  detect_timer.stop();
  if (!b.detection.ok()) {
    const ValveTaskStatus s = b.detection.status == DetectStatus::kNoValidPoints ? ValveTaskStatus::kNoValidPoints
                                                                                : ValveTaskStatus::kDetectionFailed;
    return fail(out, s, "valve detection: " + b.detection.message);
  }
  std::vector<std::size_t> order(b.detection.valves.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return b.detection.valves[x].inliers.size() > b.detection.valves[y].inliers.size();
  });
  if (order.size() > static_cast<std::size_t>(options_.max_valves)) order.resize(options_.max_valves);
  for (const std::size_t i : order) {
    ValveTaskValve& v = out->valves.emplace_back();
    v.detection = b.detection.valves[i];
    if (options_.baseline) {
      b.run_baseline(options_, robot_, v, out);
    } else if (!b.run_patches(options_, robot_, view, cloud, v, out)) {
      return;
    }
  }
  out->timings.add("total", std::chrono::duration<double, std::milli>(Clock::now() - start).count());
}

}  // namespace cpatch
