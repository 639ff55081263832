// Detection stages on 640x480 frames, one core:
// - real Kinect frames (mOSD learn*.pcd under CPATCH_DATA_DIR; the mOSD
//   benchmarks are skipped with an error message when it is absent): grid
//   clustering, dominant plane, Method III (plane-clusters; peer:
//   plane-euclidean), each iteration one frame, cycling over the 16 frames;
// - simulated valve walls (cpatch::sim, Kinect noise): Method I whole, its
//   plane stage alone and its clustering + ring/circle fit stage alone,
//   cycling over 10 frames of the paper's evaluation set (one per valve,
//   0.5-3 m) or over 4 plant walls.
// Targets (issue 3): Method III <= 15 ms; Method I clustering + circle fit <= 5 ms.
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "cpatch/detect/cluster_models.hpp"
#include "cpatch/detect/dominant_plane.hpp"
#include "cpatch/detect/grid_clustering.hpp"
#include "cpatch/detect/plane_segmentation.hpp"
#include "cpatch/fit/simd_level.hpp"
#include "cpatch/pcl/pcd_io.hpp"
#include "detect/valve_evaluation.hpp"

namespace {

using namespace cpatch;
namespace fs = std::filesystem;

const std::vector<OrganizedCloud>& mosd_frames() {
  static const std::vector<OrganizedCloud> frames = [] {
    std::vector<std::string> paths;
    std::error_code ec;
    const fs::path dir = fs::path(CPATCH_DATA_DIR) / "mosd";
    if (fs::is_directory(dir, ec)) {
      for (const auto& e : fs::directory_iterator(dir, ec)) {
        if (e.path().filename().string().rfind("learn", 0) == 0 && e.path().extension() == ".pcd") {
          paths.push_back(e.path().string());
        }
      }
    }
    std::sort(paths.begin(), paths.end());
    std::vector<OrganizedCloud> out;
    PcdReadOptions ro;
    ro.read_colors = false;
    ro.read_labels = false;
    for (const auto& p : paths) {
      PcdReadResult r = read_pcd(p, ro);
      if (r.ok()) out.push_back(std::move(r.cloud));
    }
    return out;
  }();
  return frames;
}

std::vector<OrganizedCloud> valve_frames(bool plant) {
  std::vector<OrganizedCloud> out;
  for (int i = 0; i < (plant ? 4 : 10); ++i) {
    testing::ValveFrame f = plant ? testing::plant_wall_frame(std::uint64_t(i + 1)) : testing::experiment_frame(5 * i + 2);
    if (f.ok) out.push_back(std::move(f.cloud));
  }
  return out;
}

const std::vector<OrganizedCloud>& experiment_frames() {
  static const std::vector<OrganizedCloud> f = valve_frames(false);
  return f;
}
const std::vector<OrganizedCloud>& plant_frames() {
  static const std::vector<OrganizedCloud> f = valve_frames(true);
  return f;
}

bool need_mosd(benchmark::State& state) {
  if (!mosd_frames().empty()) return true;
  state.SkipWithError("no mosd/learn*.pcd under CPATCH_DATA_DIR");
  return false;
}

void BM_GridClustering_Mosd(benchmark::State& state) {
  if (!need_mosd(state)) return;
  const auto& frames = mosd_frames();
  const GridClusteringOptions o = PlaneSegmentationOptions{}.clusters;  // whole grid, no mask
  GridClusters out;
  std::size_t k = 0, clusters = 0;
  for (auto _ : state) {
    const OrganizedView v = OrganizedView::of(frames[k++ % frames.size()]);
    grid_clusters(v, o, Span<const std::uint8_t>(), &out);
    clusters += out.size();
    benchmark::DoNotOptimize(out);
  }
  state.counters["clusters"] = benchmark::Counter(double(clusters), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_GridClustering_Mosd)->Unit(benchmark::kMillisecond);

void BM_DominantPlane_Mosd(benchmark::State& state) {
  if (!need_mosd(state)) return;
  const auto& frames = mosd_frames();
  const DominantPlaneOptions o = PlaneSegmentationOptions{}.plane;
  std::size_t k = 0;
  for (auto _ : state) {
    const DominantPlaneResult r = find_dominant_plane(OrganizedView::of(frames[k++ % frames.size()]), o);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_DominantPlane_Mosd)->Unit(benchmark::kMillisecond);

/// Method III per frame, warm buffers; arg 1 = convex parts (plane-clusters), 0 = plain clusters.
void BM_MethodIII_Mosd(benchmark::State& state) {
  if (!need_mosd(state)) return;
  const auto& frames = mosd_frames();
  PlaneSegmentationOptions o;
  o.split_concave = state.range(0) != 0;
  PlaneSegmentationWorkspace ws;
  PlaneSegmentation out;
  std::size_t k = 0, objects = 0;
  for (auto _ : state) {
    segment_plane_objects(OrganizedView::of(frames[k++ % frames.size()]), o, &ws, &out);
    objects += out.size();
    benchmark::DoNotOptimize(out);
  }
  state.counters["objects"] = benchmark::Counter(double(objects), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_MethodIII_Mosd)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

/// Method I whole; arg 0 = experiment set, 1 = plant walls.
void BM_MethodI(benchmark::State& state) {
  const auto& frames = state.range(0) ? plant_frames() : experiment_frames();
  ClusterModelsWorkspace ws;
  ClusterModelsResult out;
  std::size_t k = 0, valves = 0;
  for (auto _ : state) {
    detect_cluster_models(OrganizedView::of(frames[k++ % frames.size()]), ClusterModelOptions{}, &ws, &out);
    valves += out.valves.size();
    benchmark::DoNotOptimize(out);
  }
  state.counters["valves"] = benchmark::Counter(double(valves), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_MethodI)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

/// Method I step 1 alone: removing the wall and floor planes.
void BM_MethodI_Planes(benchmark::State& state) {
  const auto& frames = state.range(0) ? plant_frames() : experiment_frames();
  ClusterModelsWorkspace ws;
  ClusterModelsResult out;
  const ClusterModelOptions o;
  std::size_t k = 0;
  for (auto _ : state) {
    detail::cluster_models_planes(OrganizedView::of(frames[k++ % frames.size()]), o, &ws, &out);
    benchmark::DoNotOptimize(ws.mask.data());
  }
}
BENCHMARK(BM_MethodI_Planes)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

/// Method I steps 2-4 alone (clustering, ring RANSAC + circle/torus fit and
/// validation, and with other_models:1 the plane, sphere and cylinder models
/// of the clusters without a ring) on step 1's products (the plane-free
/// mask and the removed planes' pixels), computed beforehand. other_models:0
/// is what the valve task runs (valve_detection_options).
void BM_MethodI_ClusteringAndCircleFit(benchmark::State& state) {
  const auto& frames = state.range(0) ? plant_frames() : experiment_frames();
  ClusterModelOptions o;
  o.fit_other_models = state.range(1) != 0;
  ClusterModelsWorkspace ws;
  ClusterModelsResult out;
  std::vector<std::vector<std::uint8_t>> masks, removed;
  for (const auto& f : frames) {
    detail::cluster_models_planes(OrganizedView::of(f), o, &ws, &out);
    masks.push_back(ws.mask);
    removed.push_back(ws.removed);
  }
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % frames.size();
    std::copy(masks[i].begin(), masks[i].end(), ws.mask.begin());  // 300 kB each: about 10 us
    std::copy(removed[i].begin(), removed[i].end(), ws.removed.begin());
    detail::cluster_models_fit(OrganizedView::of(frames[i]), o, &ws, &out);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_MethodI_ClusteringAndCircleFit)
    ->ArgNames({"plant", "other_models"})
    ->ArgsProduct({{0, 1}, {1, 0}})
    ->Unit(benchmark::kMillisecond);

/// The same with the SIMD level capped to the build's baseline: the ring
/// tests' four-lane loop, which a CPU without AVX2 runs (the default
/// above takes the eight-lane one where the CPU has AVX2).
void BM_MethodI_ClusteringAndCircleFit_Baseline(benchmark::State& state) {
  set_simd_level(SimdLevel::kBaseline);
  BM_MethodI_ClusteringAndCircleFit(state);
  set_simd_level(SimdLevel::kAvx512);
}
BENCHMARK(BM_MethodI_ClusteringAndCircleFit_Baseline)
    ->ArgNames({"plant", "other_models"})
    ->Args({1, 0})
    ->Unit(benchmark::kMillisecond);

/// Method I's clustering alone (step 2) on the plane-free masks.
void BM_MethodI_Clustering(benchmark::State& state) {
  const auto& frames = state.range(0) ? plant_frames() : experiment_frames();
  const ClusterModelOptions o;
  ClusterModelsWorkspace ws;
  ClusterModelsResult out;
  std::vector<std::vector<std::uint8_t>> masks;
  for (const auto& f : frames) {
    detail::cluster_models_planes(OrganizedView::of(f), o, &ws, &out);
    masks.push_back(ws.mask);
  }
  GridClusters clusters;
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % frames.size();
    grid_clusters(OrganizedView::of(frames[i]), o.clustering, masks[i], &clusters);
    benchmark::DoNotOptimize(clusters);
  }
}
BENCHMARK(BM_MethodI_Clustering)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
