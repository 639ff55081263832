// r-ball neighbourhoods on a 640x480 Kinect-like frame: cpatch's grid
// back-projection against PCL's OrganizedNeighbor and k-d tree (FLANN), same
// seeds, same radius, same cloud. Counter `points` = mean neighbourhood size.
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <pcl/console/print.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/search/organized.h>

#include "cloud/synthetic_scene.hpp"
#include "cpatch/cloud/intrinsics_estimation.hpp"
#include "cpatch/cloud/neighbourhood.hpp"
#include "cpatch/pcl/organized_view.hpp"

namespace {

using namespace cpatch;

/// A wall 1.2 m away with a few objects in front, Kinect-like depth noise.
struct Frame {
  OrganizedCloud cloud;
  pcl::PointCloud<pcl::PointXYZ>::Ptr pcl_cloud{new pcl::PointCloud<pcl::PointXYZ>};
  std::vector<int> seeds;

  Frame() {
    testing::Scene scene;
    scene.plane({0, 0, 1.2}, {0.15, -0.1, -1}, 1)
        .sphere({-0.15, 0.05, 0.9}, 0.1, 2)
        .box({0.2, -0.1, 1.0}, testing::frame_with_z({0.2, 0.3, -1}), {0.08, 0.06, 0.05}, 3)
        .torus({0.05, 0.15, 1.0}, {0.1, 0.1, -1}, 0.12, 0.015, 4);
    cloud = scene.render(testing::NoiseModel{0.0015, 0.02, 0.0, 6.0, 5});
    pcl_cloud->width = cloud.width;
    pcl_cloud->height = cloud.height;
    pcl_cloud->is_dense = false;
    pcl_cloud->points.resize(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Vec3f& p = cloud.points[i];
      pcl_cloud->points[i] = pcl::PointXYZ(p.x(), p.y(), p.z());
    }
    std::mt19937 rng(3);
    while (seeds.size() < 4096) {
      const std::size_t i = rng() % cloud.size();
      if (cloud.points[i].allFinite()) seeds.push_back(int(i));
    }
  }
};

const Frame& frame() {
  static const Frame f;
  return f;
}

/// The radius whose r-balls around the seeds hold `target` points on average
/// (bisection on our own query, which the tests check against brute force).
float radius_for(int target) {
  const Frame& f = frame();
  const OrganizedView view = OrganizedView::of(f.cloud);
  Neighbourhood nb;
  float lo = 0.001f, hi = 0.1f;
  for (int it = 0; it < 30; ++it) {
    const float mid = 0.5f * (lo + hi);
    std::size_t total = 0;
    for (std::size_t k = 0; k < 512; ++k) {
      radius_neighbourhood(view, std::size_t(f.seeds[k]), mid, &nb);
      total += nb.size();
    }
    (double(total) / 512.0 < target ? lo : hi) = mid;
  }
  return 0.5f * (lo + hi);
}

void BM_Neighbourhood_Cpatch(benchmark::State& state) {
  const Frame& f = frame();
  const OrganizedView view = pcl_view(*f.pcl_cloud, PinholeIntrinsics::kinect_vga());
  const float r = radius_for(int(state.range(0)));
  Neighbourhood nb;
  std::size_t k = 0, points = 0, queries = 0;
  for (auto _ : state) {
    radius_neighbourhood(view, std::size_t(f.seeds[k]), r, &nb);
    benchmark::DoNotOptimize(nb.points().data());
    points += nb.size();
    ++queries;
    k = (k + 1) % f.seeds.size();
  }
  state.counters["points"] = double(points) / double(queries);
}
BENCHMARK(BM_Neighbourhood_Cpatch)->Arg(50)->Arg(200);

void BM_Neighbourhood_PclOrganized(benchmark::State& state) {
  const Frame& f = frame();
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  pcl::search::OrganizedNeighbor<pcl::PointXYZ> search;
  search.setInputCloud(f.pcl_cloud);
  const double r = radius_for(int(state.range(0)));
  pcl::Indices indices;
  std::vector<float> d2;
  std::size_t k = 0, points = 0, queries = 0;
  for (auto _ : state) {
    search.radiusSearch(f.pcl_cloud->points[std::size_t(f.seeds[k])], r, indices, d2);
    benchmark::DoNotOptimize(indices.data());
    points += indices.size();
    ++queries;
    k = (k + 1) % f.seeds.size();
  }
  state.counters["points"] = double(points) / double(queries);
}
BENCHMARK(BM_Neighbourhood_PclOrganized)->Arg(50)->Arg(200);

void BM_Neighbourhood_PclKdTree(benchmark::State& state) {
  const Frame& f = frame();
  pcl::search::KdTree<pcl::PointXYZ> search;
  search.setInputCloud(f.pcl_cloud);
  const double r = radius_for(int(state.range(0)));
  pcl::Indices indices;
  std::vector<float> d2;
  std::size_t k = 0, points = 0, queries = 0;
  for (auto _ : state) {
    search.radiusSearch(f.pcl_cloud->points[std::size_t(f.seeds[k])], r, indices, d2);
    benchmark::DoNotOptimize(indices.data());
    points += indices.size();
    ++queries;
    k = (k + 1) % f.seeds.size();
  }
  state.counters["points"] = double(points) / double(queries);
}
BENCHMARK(BM_Neighbourhood_PclKdTree)->Arg(50)->Arg(200);

void BM_EstimateIntrinsics(benchmark::State& state) {
  const OrganizedView view = OrganizedView::of(frame().cloud);
  for (auto _ : state) {
    auto e = estimate_intrinsics(view);
    benchmark::DoNotOptimize(e.intrinsics.fx);
  }
}
BENCHMARK(BM_EstimateIntrinsics)->Unit(benchmark::kMillisecond);

}  // namespace
