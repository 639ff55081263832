// The valve task on one simulated Kinect frame (a 12 cm valve on a wall at
// 1.2 m, the COMAN-like arm in front of it): BM_ValvePipeline is the whole
// task as a 30 Hz node runs it (warm buffers); the others time its steps.

#include <benchmark/benchmark.h>

#include "cpatch/robot/inverse_kinematics.hpp"
#include "cpatch/robot/jacobian.hpp"
#include "cpatch/robot/manipulability.hpp"
#include "cpatch/sim/valve_scene.hpp"
#include "cpatch/task/valve_scenario.hpp"
#include "cpatch/task/valve_task.hpp"

namespace cpatch {
namespace {

const ValveScenario& scenario() {
  static const ValveScenario s = [] {
    sim::ValveSceneOptions so;
    so.valve.ring_radius_m = 0.12;
    so.valve.tube_radius_m = 0.02;
    so.sensor_distance_m = 1.2;
    const sim::SceneResult scene = sim::make_valve_scene(so);
    sim::RenderOptions ro;
    ro.seed = 3;
    return make_valve_scenario(scene.scene, scene.scene.T_world_sensor_default, ro, 0);
  }();
  return s;
}

void run_task(benchmark::State& state, bool baseline) {
  const ValveScenario& s = scenario();
  ValveTaskOptions o;
  o.baseline = baseline;
  ValveTask task(make_coman_like_upper_body(s.T_sensor_base), o);
  ValveTaskResult r;
  task.run(s.render.cloud, &r);  // warm
  if (!r.ok() || r.valves.empty() || !r.valves[0].grasp.found()) {
    state.SkipWithError("the task finds no grasp on the benchmark frame");
    return;
  }
  StageTimings sum;
  for (auto _ : state) {
    task.run(s.render.cloud, &r);
    benchmark::DoNotOptimize(r.valves.data());
    for (const auto& e : r.timings.entries()) sum.add(e.first, e.second);
  }
  // Mean time of each step per frame [ms], as counters.
  for (const auto& e : sum.entries()) state.counters[e.first + "_ms"] = e.second / double(state.iterations());
  int ik = 0;
  for (const StageReport& rep : r.valves[0].reports) {
    if (rep.name == "reachability") ik = rep.considered;
  }
  state.counters["ik_candidates"] = ik;
}

void BM_ValvePipeline(benchmark::State& state) { run_task(state, false); }
BENCHMARK(BM_ValvePipeline)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ValveBaseline(benchmark::State& state) { run_task(state, true); }
BENCHMARK(BM_ValveBaseline)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ValveDetection(benchmark::State& state) {
  const ValveScenario& s = scenario();
  const OrganizedView view = OrganizedView::of(s.render.cloud).with_intrinsics(*s.render.cloud.intrinsics);
  ClusterModelsWorkspace ws;
  ClusterModelsResult r;
  const ClusterModelOptions o;
  for (auto _ : state) {
    detect_cluster_models(view, o, &ws, &r);
    benchmark::DoNotOptimize(r.valves.data());
  }
}
BENCHMARK(BM_ValveDetection)->Unit(benchmark::kMillisecond)->UseRealTime();

/// IK at a reachable grasp pose plus the manipulability at the solution:
/// the per-candidate cost of Steps 12-13 (without the turn).
void BM_IkAndManipulabilityPerCandidate(benchmark::State& state) {
  const ValveScenario& s = scenario();
  ValveTask task(make_coman_like_upper_body(s.T_sensor_base));
  ValveTaskResult r;
  task.run(s.render.cloud, &r);
  if (!r.ok() || r.valves.empty() || !r.valves[0].grasp.found()) {
    state.SkipWithError("no grasp on the benchmark frame");
    return;
  }
  const KinematicChain& robot = task.robot();
  const RigidTransformd T = r.valves[0].grasp.T_sensor_hand;
  JointVector q0 = robot.mid_configuration();
  const IkOptions io;
  for (auto _ : state) {
    const IkResult ik = solve_ik(robot, T, q0, io);
    const Manipulability m = manipulability(geometric_jacobian(robot, ik.q), JacobianPart::kTranslational);
    benchmark::DoNotOptimize(m.force_ellipsoid_volume);
  }
}
BENCHMARK(BM_IkAndManipulabilityPerCandidate)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
}  // namespace cpatch
