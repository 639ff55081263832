// Stage III and IV on the simulated valve frame of tests/refine/valve_fixture.hpp:
// a 12 cm valve (2 cm tube) in front of the COMAN-like robot's right
// shoulder, 0.5 m from its head sensor, Kinect noise. Hand half-size (the
// r-ball radius) r = 4 cm.
//
// - BM_BatchLocalization/<seeds>/<threads>: fit + validate one patch per
//   seed neighbourhood (Steps 7 and 9). 115 seeds: the paper's patch count
//   per valve (its Stage III: ~75 ms for 115 patches on a 1.7 GHz core);
//   12 seeds: Eq. 2 with p_s = 1.2 for this valve and hand. Wall time with
//   the process CPU time beside it, so the thread scaling shows.
// - BM_Stage<name>: one stage on the candidate set the stages before it
//   leave (115 seeds, from localization through the previous stage), each
//   iteration on a fresh copy of that set; BM_CandidateSetCopy is the copy
//   alone, to subtract.
// - BM_StageIIIandIV/<seeds>/<threads>: localization, candidates, the
//   whole valve pipeline with IK for every candidate that reaches Step 12.
//
// Counters: patches = neighbourhoods, pts = mean points per neighbourhood,
// kept = candidates the timed stage keeps, found = a grasp came out.

#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "cpatch/refine/refine.hpp"
#include "cpatch/robot/models.hpp"
#include "refine/valve_fixture.hpp"

namespace cpatch {
namespace {

constexpr double kHandHalfSize = 0.04;

const testing::ValveFrame& frame(int seeds) {
  static const testing::ValveFrame f115 = [] {
    testing::ValveFrameOptions o;
    o.seeds = 115;
    return testing::make_valve_frame(o);
  }();
  static const testing::ValveFrame f12 = testing::make_valve_frame({});
  return seeds == 115 ? f115 : f12;
}

const KinematicChain& robot() {
  static const KinematicChain r = make_coman_like_upper_body(frame(12).T_sensor_base);
  return r;
}

BatchLocalizationOptions localization_options(int threads) {
  BatchLocalizationOptions o;
  o.threads = threads;
  o.validation.neighbourhood_radius = kHandHalfSize;
  return o;
}

RefineContext<double> context(const testing::ValveFrame& f) {
  RefineContext<double> ctx;
  ctx.object = f.object;
  ctx.robot = &robot();
  return ctx;
}

ValveGraspPipeline valve_pipeline() {
  ValveGraspPipeline p;
  p.stage<CurvatureStage>().options.hand_half_size_m = kHandHalfSize;
  return p;
}

void BM_BatchLocalization(benchmark::State& state) {
  const testing::ValveFrame& f = frame(static_cast<int>(state.range(0)));
  const BatchLocalizationOptions o = localization_options(static_cast<int>(state.range(1)));
  BatchLocalizer<double, float> localizer;
  BatchLocalizationResult<double> r;
  localizer.localize(f.render.cloud.points, DisparityRangeError::kinect(), f.neighbourhoods, o, &r);  // warm
  for (auto _ : state) {
    localizer.localize(f.render.cloud.points, DisparityRangeError::kinect(), f.neighbourhoods, o, &r);
    benchmark::DoNotOptimize(r.patches.data());
  }
  state.counters["patches"] = f.neighbourhoods.size();
  state.counters["pts"] = double(f.neighbourhoods.total_indices()) / f.neighbourhoods.size();
  state.counters["fitted"] = r.fitted;
}
BENCHMARK(BM_BatchLocalization)
    ->ArgNames({"seeds", "threads"})
    ->Args({115, 1})
    ->Args({115, 2})
    ->Args({12, 1})
    ->Args({12, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

/// The 115-seed candidate set after localization.
const CandidateSet<double>& localized_set() {
  static const CandidateSet<double> set = [] {
    const testing::ValveFrame& f = frame(115);
    return make_candidates(
        localize_patches<double, float>(f.render.cloud.points, DisparityRangeError::kinect(), f.neighbourhoods,
                                        localization_options(2)));
  }();
  return set;
}

/// The set the first `stages` stages of the valve pipeline leave.
CandidateSet<double> set_before(int stages) {
  CandidateSet<double> set = localized_set();
  const ValveGraspPipeline p = valve_pipeline();
  const RefineContext<double> ctx = context(frame(115));
  int k = 0;
  p.for_each([&](const auto& stage) {
    if (k < stages) detail::run_stage(stage, k, set, ctx);
    ++k;
  });
  set.reports.clear();
  return set;
}

template <typename Stage, int kIndex>
void BM_Stage(benchmark::State& state) {
  const CandidateSet<double> input = set_before(kIndex);
  const Stage stage = std::get<kIndex>(valve_pipeline().stages);
  const RefineContext<double> ctx = context(frame(115));
  CandidateSet<double> work = input;
  for (auto _ : state) {
    work.candidates = input.candidates;  // same size: copies in place
    work.reports.clear();
    work.updated_object.reset();
    stage.apply(work, ctx);
    benchmark::DoNotOptimize(work.candidates.data());
  }
  state.counters["in"] = input.kept_count();
  state.counters["kept"] = work.kept_count();
}
BENCHMARK_TEMPLATE(BM_Stage, ValidationStage, 0)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Stage, GraspFrameStage, 1)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Stage, OrientationStage, 2)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Stage, CurvatureStage, 3)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Stage, ReachabilityStage, 4)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Stage, MinTorqueStage, 5)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Stage, ObjectUpdateStage, 6)->Unit(benchmark::kMicrosecond);

void BM_CandidateSetCopy(benchmark::State& state) {
  const CandidateSet<double>& input = localized_set();
  CandidateSet<double> work = input;
  for (auto _ : state) {
    work.candidates = input.candidates;
    benchmark::DoNotOptimize(work.candidates.data());
  }
  state.counters["candidates"] = double(input.candidates.size());
}
BENCHMARK(BM_CandidateSetCopy)->Unit(benchmark::kMicrosecond);

void BM_StageIIIandIV(benchmark::State& state) {
  const testing::ValveFrame& f = frame(static_cast<int>(state.range(0)));
  const BatchLocalizationOptions o = localization_options(static_cast<int>(state.range(1)));
  const RefineContext<double> ctx = context(f);
  const ValveGraspPipeline pipeline = valve_pipeline();
  BatchLocalizer<double, float> localizer;
  BatchLocalizationResult<double> r;
  CandidateSet<double> set;
  GraspAffordance<double> g;
  localizer.localize(f.render.cloud.points, DisparityRangeError::kinect(), f.neighbourhoods, o, &r);  // warm
  for (auto _ : state) {
    localizer.localize(f.render.cloud.points, DisparityRangeError::kinect(), f.neighbourhoods, o, &r);
    make_candidates(r, &set);
    g = refine_grasp(pipeline, set, ctx);
    benchmark::DoNotOptimize(g.T_sensor_hand.translation.data());
  }
  state.counters["patches"] = f.neighbourhoods.size();
  state.counters["ik_candidates"] = set.reports.size() > 4 ? set.reports[4].considered : 0;
  state.counters["found"] = g.found() ? 1 : 0;
}
BENCHMARK(BM_StageIIIandIV)
    ->ArgNames({"seeds", "threads"})
    ->Args({115, 1})
    ->Args({115, 2})
    ->Args({12, 1})
    ->Args({12, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

}  // namespace
}  // namespace cpatch
