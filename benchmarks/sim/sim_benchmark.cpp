// Rendering cost of the simulator's scenes at 640x480 on one core.
// Arg 0: exact depths; arg 1: with the scene's sensor noise (Kinect for the
// valve and table scenes, harsh for the plant wall), so the noise's share is
// the difference of the two rows.
#include <benchmark/benchmark.h>

#include "cpatch/sim/experiment_set.hpp"
#include "cpatch/sim/intersect.hpp"
#include "cpatch/sim/plant_wall.hpp"
#include "cpatch/sim/renderer.hpp"
#include "cpatch/sim/table_scene.hpp"
#include "cpatch/sim/valve_scene.hpp"

namespace {

using namespace cpatch;
using namespace cpatch::sim;

void run(benchmark::State& state, const Scene& scene, const DepthNoiseOptions& noise) {
  RenderOptions o;
  if (state.range(0) == 0) o.noise.reset(); else o.noise = noise;
  Renderer renderer;
  RenderResult out;
  const PinholeIntrinsics K = PinholeIntrinsics::kinect_vga();
  renderer.render(scene, scene.T_world_sensor_default, K, o, &out);  // warm: buffers allocated
  for (auto _ : state) {
    renderer.render(scene, scene.T_world_sensor_default, K, o, &out);
    benchmark::DoNotOptimize(out.cloud.points.data());
  }
  state.counters["points"] = static_cast<double>(out.cloud.finite_count());
  state.counters["parts"] = static_cast<double>(scene.parts.size());
  state.SetItemsProcessed(state.iterations() * K.width * K.height);
}

void BM_RenderValveScene(benchmark::State& state) {
  run(state, make_valve_scene({}).scene, DepthNoiseOptions::kinect());
}
BENCHMARK(BM_RenderValveScene)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_RenderPlantWallScene(benchmark::State& state) {
  run(state, make_plant_wall_scene({}).scene, DepthNoiseOptions::harsh());
}
BENCHMARK(BM_RenderPlantWallScene)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_RenderTableScene(benchmark::State& state) {
  run(state, make_table_scene({}).scene, DepthNoiseOptions::kinect());
}
BENCHMARK(BM_RenderTableScene)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_RenderExperimentFrame(benchmark::State& state) {
  run(state, make_experiment_frame({}, 42).frames[0].scene, DepthNoiseOptions::kinect());
}
BENCHMARK(BM_RenderExperimentFrame)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_BuildPlantWallScene(benchmark::State& state) {
  PlantWallOptions o;
  for (auto _ : state) {
    SceneResult r = make_plant_wall_scene(o);
    benchmark::DoNotOptimize(r.scene.parts.data());
  }
}
BENCHMARK(BM_BuildPlantWallScene)->Unit(benchmark::kMicrosecond);

// Per-ray cost of the exact intersections on rays that hit (torus: the quartic).
template <typename ShapeT>
void intersect_rays(benchmark::State& state, const ShapeT& shape) {
  Rng rng(5);
  std::vector<Vec3d> dirs(1024);
  for (Vec3d& d : dirs) d = Vec3d(rng.uniform(-0.15, 0.15), rng.uniform(-0.15, 0.15), 1.0);
  const Vec3d o(0.0, 0.0, -1.5);
  std::size_t i = 0;
  for (auto _ : state) {
    Hit h;
    benchmark::DoNotOptimize(intersect(shape, o, dirs[i++ & 1023], 1e-9, 1e30, &h));
  }
}
void BM_IntersectTorus(benchmark::State& state) { intersect_rays(state, Torus{0.12, 0.02, 2.0 * kPi<double>}); }
void BM_IntersectSphere(benchmark::State& state) { intersect_rays(state, Sphere{0.14}); }
void BM_IntersectCylinder(benchmark::State& state) { intersect_rays(state, Cylinder{0.1, 0.1, true, true}); }
BENCHMARK(BM_IntersectTorus);
BENCHMARK(BM_IntersectSphere);
BENCHMARK(BM_IntersectCylinder);

}  // namespace
