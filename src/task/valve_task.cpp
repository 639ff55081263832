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

/// IK attempts (the warm start, then restarts) per probe pose.
constexpr int kProbeIkAttempts = 2;

/// Angles about a detected ring: the ring's axis with two in-plane axes,
/// angles in [0, 2 pi] measured from -u (the sectors' convention).
struct RingAngles {
  Vec3d centre, u, w;
  explicit RingAngles(const Circle3d& ring)
      : centre(ring.centre), u(ring.normal.unitOrthogonal()), w(ring.normal.cross(u)) {}
  double of(const Vec3d& p) const {
    const Vec3d d = p - centre;
    return std::atan2(d.dot(w), d.dot(u)) + kPi<double>;
  }
  /// Unit in-plane direction from the centre at `angle`.
  Vec3d direction(double angle) const { return -(std::cos(angle) * u + std::sin(angle) * w); }
};

/// How n seeds are shared among `allowed.size()` equal sectors of a ring:
/// evenly among the allowed ones (every sector when none is allowed), each
/// sector's share as that many equal sub-sectors. first[k] is sector k's
/// first sub-sector, first[k + 1] - first[k] its count.
std::vector<int> sub_sectors(int n, const std::vector<char>& allowed) {
  const int sectors = static_cast<int>(allowed.size());
  int m = 0;
  for (const char a : allowed) m += a ? 1 : 0;
  std::vector<int> first(static_cast<std::size_t>(sectors) + 1, 0);
  for (int k = 0, rank = 0; k < sectors; ++k) {
    int share = 0;
    if (m == 0) {
      share = n / sectors + (k < n % sectors ? 1 : 0);
    } else if (allowed[static_cast<std::size_t>(k)]) {
      share = n / m + (rank++ < n % m ? 1 : 0);
    }
    first[static_cast<std::size_t>(k) + 1] = first[static_cast<std::size_t>(k)] + share;
  }
  return first;
}

/// Grid indices of up to n seeds on a ring's inliers, in angular order. The
/// ring is split into `allowed.size()` equal sectors about the detected axis
/// and the seeds are shared among the allowed ones (sub_sectors); each
/// sub-sector takes the inlier nearest its middle angle. With every sector
/// allowed and as many sectors as seeds, that is one seed per sector.
void sector_seeds(const OrganizedView& view, const ValveDetection& v, int n, const std::vector<char>& allowed,
                  std::vector<std::uint32_t>* out) {
  out->clear();
  const int sectors = static_cast<int>(allowed.size());
  if (n <= 0 || sectors <= 0) return;
  const std::vector<int> first = sub_sectors(n, allowed);
  const RingAngles angles(v.ring);
  const double sector = 2.0 * kPi<double> / sectors;
  const std::size_t slots = static_cast<std::size_t>(first.back());
  std::vector<double> best(slots, std::numeric_limits<double>::infinity());
  std::vector<std::uint32_t> pick(slots, std::numeric_limits<std::uint32_t>::max());
  for (const std::uint32_t i : v.inliers) {
    if (i >= view.size() || !view.is_valid(i)) continue;
    const double angle = angles.of(view.point(i).cast<double>());
    const int k = std::min(sectors - 1, static_cast<int>(angle / sector));
    const int share = first[static_cast<std::size_t>(k) + 1] - first[static_cast<std::size_t>(k)];
    if (share == 0) continue;
    const double local = angle - k * sector, width = sector / share;
    const int sub = std::min(share - 1, static_cast<int>(local / width));
    const std::size_t slot = static_cast<std::size_t>(first[static_cast<std::size_t>(k)] + sub);
    const double off = std::abs(local - (sub + 0.5) * width);
    if (off < best[slot]) {
      best[slot] = off;
      pick[slot] = i;
    }
  }
  for (const std::uint32_t i : pick) {
    if (i != std::numeric_limits<std::uint32_t>::max()) out->push_back(i);
  }
}

/// The ring inliers in the allowed sectors (all of them when none or all are).
void inliers_in_sectors(const OrganizedView& view, const ValveDetection& v, const std::vector<char>& allowed,
                        std::vector<std::uint32_t>* out) {
  out->clear();
  const int sectors = static_cast<int>(allowed.size());
  const std::ptrdiff_t m = std::count(allowed.begin(), allowed.end(), char(1));
  const bool any = m > 0 && m < sectors;  // else: every inlier
  const RingAngles angles(v.ring);
  const double sector = 2.0 * kPi<double> / std::max(1, sectors);
  for (const std::uint32_t i : v.inliers) {
    if (!any) {
      out->push_back(i);
      continue;
    }
    if (i >= view.size() || !view.is_valid(i)) continue;
    const int k = std::min(sectors - 1, static_cast<int>(angles.of(view.point(i).cast<double>()) / sector));
    if (allowed[static_cast<std::size_t>(k)]) out->push_back(i);
  }
}

/// The hand pose at in-plane direction `radial` on the detected circle: palm
/// on the centre circle, z along the detected normal, y toward the centre.
Patch<double> circle_pose(const Circle3d& ring, const Vec3d& radial, double hand_half_size) {
  const Vec3d z = ring.normal, y = -radial;
  Mat3d R;
  R << y.cross(z), y, z;
  return Patch<double>(Surface<double>::plane(), Bound<double>::circle(hand_half_size),
                       {R, ring.centre + ring.radius * radial});
}

/// n hand poses on the detected circle as candidates, the k-th at the
/// sectors' angle `angle(k)`, taken as fitted (the baseline and the
/// reachability probe: no patch behind them).
template <typename AngleOf>
void circle_candidates(const Circle3d& ring, int n, double hand_half_size, AngleOf angle, CandidateSet<double>* set) {
  set->candidates.assign(static_cast<std::size_t>(n), Candidate<double>{});
  set->reports.clear();
  set->updated_object.reset();
  const RingAngles angles(ring);
  for (int k = 0; k < n; ++k) {
    Candidate<double>& c = set->candidates[static_cast<std::size_t>(k)];
    c.seed = k;
    c.patch = circle_pose(ring, angles.direction(angle(k)), hand_half_size);
    c.T_sensor_grasp = c.patch.pose();
    c.T_sensor_hand = c.T_sensor_grasp;
    c.fit.status = FitStatus::kConverged;
  }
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
  CandidateSet<double> probe;     // hand poses at the sectors' middles (seed_reachable_sectors)
  std::vector<char> reachable;    // per sector
  std::vector<std::uint32_t> pool;  // kUniform: the inliers seeds are drawn from

  /// reachable[k]: the hand pose a patch at the middle of sector k of n
  /// would give passes the pipeline's GraspFrameStage and ReachabilityStage.
  /// The probe patch is the ideal one: flat, on the detected centre circle,
  /// facing along the axis.
  void reachable_sectors(const ValveTaskOptions& o, const RefineContext<double>& ctx, const ValveDetection& d,
                         int n) {
    circle_candidates(d.ring, n, o.hand_half_size_m, [n](int k) { return (k + 0.5) * 2.0 * kPi<double> / n; }, &probe);
    Pipeline<GraspFrameStage, ReachabilityStage> pipeline;
    pipeline.stage<GraspFrameStage>() = o.pipeline.stage<GraspFrameStage>();
    pipeline.stage<ReachabilityStage>() = o.pipeline.stage<ReachabilityStage>();
    pipeline.stage<ReachabilityStage>().options.turn_deg = o.turn_deg;
    // A probe only steers the seeds, so it may give up sooner than the real
    // test: a pose out of reach runs every restart, most of the probe's time.
    IkOptions& ik = pipeline.stage<ReachabilityStage>().options.ik;
    ik.max_attempts = std::min(ik.max_attempts, kProbeIkAttempts);
    reachable.assign(static_cast<std::size_t>(n), 0);
    if (!pipeline.run(probe, ctx).ok()) return;  // the real run reports the problem
    for (int k = 0; k < n; ++k) reachable[static_cast<std::size_t>(k)] = probe.candidates[static_cast<std::size_t>(k)].kept();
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
    const int n = seed_count(o, v.detection);
    const RefineContext<double> ctx = context_for(o, v.detection, robot);
    if (o.seed_reachable_sectors) {
      ScopedTimer t(&out->timings, "seed_reachability");
      reachable_sectors(o, ctx, v.detection, n);
      v.reachable_sectors = reachable;
    } else {
      reachable.assign(static_cast<std::size_t>(n), 0);  // none marked: every sector
    }
    ScopedTimer seeds_timer(&out->timings, "seeds");
    if (o.seed_placement == SeedPlacement::kSectors) {
      sector_seeds(view, v.detection, n, reachable, &seeds);
    } else {
      inliers_in_sectors(view, v.detection, reachable, &pool);
      seeds = uniform_seeds(view, Span<const std::uint32_t>(pool), static_cast<std::size_t>(n), o.seed);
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
    run_timed(pipeline, ctx, v, out);
    fill_status(v);
    for (std::size_t k = 0; k < set.candidates.size(); ++k) {
      const Candidate<double>& c = set.candidates[k];
      ValveTaskPatch& p = v.patches[k];
      p.seed_index = static_cast<int>(seeds[k]);
      p.fitted = c.fit.ok();
      p.fit_status = c.fit.status;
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
    // Angle 2 pi k / n from +u, i.e. pi + 2 pi k / n in the sectors' angles.
    circle_candidates(v.detection.ring, n, o.hand_half_size_m,
                      [n](int k) { return kPi<double> + 2.0 * kPi<double> * k / n; }, &set);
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
