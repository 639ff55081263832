// Drawing one 640x480 frame's pictures: the depth background, the overlay
// (17 patches, a circle, a grasp frame, the legend), and, as the floor the
// overlay is measured against, the copy of the background it draws on.
// The frame is a rendered valve scene; the patches are placed on its ring
// analytically (no fit), sized and oriented like the fitted ones.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <string>
#include <unistd.h>

#include "cpatch/core/bound.hpp"
#include "cpatch/core/surface.hpp"
#include "cpatch/sim/sim.hpp"
#include "cpatch/viz/cloud_images.hpp"
#include "cpatch/viz/overlay.hpp"
#include "cpatch/viz/ply.hpp"
#include "cpatch/viz/png.hpp"

namespace {

using namespace cpatch;

struct Fixture {
  OrganizedCloud cloud;
  sim::ValveTruth truth;
  viz::OverlayScene scene;

  Fixture() {
    const sim::SceneResult s = sim::make_valve_scene({});
    sim::RenderOptions ro;
    ro.noise = sim::DepthNoiseOptions::kinect();
    const PinholeIntrinsics K = PinholeIntrinsics::kinect_vga();
    sim::RenderResult r = sim::render(s.scene, s.scene.T_world_sensor_default, K, ro);
    truth = sim::ground_truth(s.scene, s.scene.T_world_sensor_default, K, &r).valves[0];
    cloud = std::move(r.cloud);
    scene.circles.push_back(Circle3d{truth.centre_sensor, truth.normal_sensor, truth.ring_radius_m});
    // 17 elliptic patches on the ring, z toward the sensor, statuses cycling through all six.
    const Mat3d& R = truth.T_sensor_valve.rotation;
    for (int k = 0; k < 17; ++k) {
      const double a = 2.0 * kPi<double> * k / 17.0;
      const Vec3d radial = R * Vec3d(std::cos(a), std::sin(a), 0.0);
      Mat3d Rp;
      Rp.col(2) = truth.normal_sensor;
      Rp.col(1) = -radial;
      Rp.col(0) = Rp.col(1).cross(Rp.col(2));
      const Patchd p(Surface<double>::elliptic_paraboloid(-2.0, -25.0), Bound<double>::ellipse(0.04, 0.025),
                     {Rp, truth.centre_sensor + truth.ring_radius_m * radial});
      scene.patches.push_back({p, static_cast<PatchStatus>(k % kPatchStatusCount), k});
    }
    RigidTransformd grasp = scene.patches[0].patch.pose();
    scene.T_sensor_grasp = grasp;
    scene.title = "grasp on patch 0";
  }
  OrganizedView view() const { return OrganizedView::of(cloud).with_intrinsics(PinholeIntrinsics::kinect_vga()); }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void BM_DepthImage(benchmark::State& state) {
  const Fixture& f = fixture();
  viz::DepthImageOptions o;
  o.colour_map = viz::ColourMap::kGrey;
  o.shade = state.range(0) != 0;
  for (auto _ : state) {
    viz::ImageResult r = viz::depth_image(f.view(), o);
    benchmark::DoNotOptimize(r.image.data());
  }
}
BENCHMARK(BM_DepthImage)->Arg(0)->Arg(1)->ArgName("shade")->Unit(benchmark::kMillisecond);

void BM_CopyBackground(benchmark::State& state) {
  viz::DepthImageOptions o;
  o.colour_map = viz::ColourMap::kGrey;
  const viz::Image background = viz::depth_image(fixture().view(), o).image;
  for (auto _ : state) {
    viz::Image im = background;
    benchmark::DoNotOptimize(im.data());
  }
}
BENCHMARK(BM_CopyBackground)->Unit(benchmark::kMillisecond);

void BM_DrawOverlay(benchmark::State& state) {
  const Fixture& f = fixture();
  viz::DepthImageOptions o;
  o.colour_map = viz::ColourMap::kGrey;
  const viz::Image background = viz::depth_image(f.view(), o).image;
  viz::OverlayScene scene = f.scene;
  scene.patches.resize(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    viz::Image im = background;
    const bool ok = viz::draw_overlay(im, PinholeIntrinsics::kinect_vga(), scene);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(im.data());
  }
  state.counters["patches"] = static_cast<double>(scene.patches.size());
}
BENCHMARK(BM_DrawOverlay)->Arg(0)->Arg(17)->ArgName("patches")->Unit(benchmark::kMillisecond);

void BM_WritePng(benchmark::State& state) {
  viz::Image im = viz::depth_image(fixture().view()).image;
  viz::draw_overlay(im, PinholeIntrinsics::kinect_vga(), fixture().scene);
  const std::string path = "/tmp/cpatch_viz_bench_" + std::to_string(::getpid()) + ".png";
  viz::PngOptions o;
  o.compression_level = static_cast<int>(state.range(0));
  for (auto _ : state) {
    std::string why;
    if (!viz::write_png(im, path, o, &why)) state.SkipWithError(why.c_str());
  }
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f) {
    std::fseek(f, 0, SEEK_END);
    state.counters["kB"] = static_cast<double>(std::ftell(f)) / 1000.0;
    std::fclose(f);
  }
  std::remove(path.c_str());
}
BENCHMARK(BM_WritePng)->Arg(1)->Arg(6)->ArgName("level")->Unit(benchmark::kMillisecond);

void BM_WritePly(benchmark::State& state) {
  const Fixture& f = fixture();
  viz::PlyScene ply;
  viz::append_cloud(ply, f.cloud);
  for (const auto& p : f.scene.patches) viz::append_patch(ply, p.patch, p.status);
  const std::string path = "/tmp/cpatch_viz_bench_" + std::to_string(::getpid()) + ".ply";
  for (auto _ : state) {
    std::string why;
    if (!viz::write_ply(ply, path, &why)) state.SkipWithError(why.c_str());
  }
  state.counters["vertices"] = static_cast<double>(ply.vertices.size());
  std::remove(path.c_str());
}
BENCHMARK(BM_WritePly)->Unit(benchmark::kMillisecond);

}  // namespace
