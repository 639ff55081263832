// Cost of the exact closest point per query, per surface type, on the
// validation workload: 50 points of a 4 cm patch (radius 2 cm), within a few
// millimetres of the surface (Kinect-class noise), curvatures of hand-sized
// objects (|k| in [5, 50] 1/m, random signs).
//
// Each iteration solves the 50 points of one patch; 64 patches with
// different curvatures are cycled so that branches are not learnt from one
// set. Counters: ns per point (items) and the mean number of phi
// evaluations of the paraboloid solver.
//
// BM_ClosestPoints runs the same 50 points through the batch closest_points()
// (four queries in lockstep).
//
// BM_VerticalDistance is the cheapest approximation (|F(q)| / 2 for a
// paraboloid), run on the same points as a floor for comparison.

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "cpatch/core/closest_point.hpp"

namespace cpatch {
namespace {

constexpr int kPointsPerPatch = 50;
constexpr int kPatches = 64;

template <typename S>
struct Workload {
  std::vector<Surface<S>> surfaces;  // one per patch
  std::vector<Vec3<S>> points;       // kPointsPerPatch per patch, local frame
};

template <typename S>
Surface<S> make_surface(SurfaceType type, std::mt19937& rng) {
  std::uniform_real_distribution<double> mag(5.0, 50.0);
  std::bernoulli_distribution coin(0.5);
  const S a = S((coin(rng) ? 1 : -1) * mag(rng)), b = S((coin(rng) ? 1 : -1) * mag(rng));
  switch (type) {
    case SurfaceType::kPlane: return Surface<S>::plane();
    case SurfaceType::kEllipticParaboloid: return Surface<S>::elliptic_paraboloid(a, std::copysign(b, a));
    case SurfaceType::kHyperbolicParaboloid: return Surface<S>::hyperbolic_paraboloid(a, -std::copysign(b, a));
    case SurfaceType::kCylindricParaboloid: return Surface<S>::cylindric_paraboloid(a);
    case SurfaceType::kCircularParaboloid: return Surface<S>::circular_paraboloid(a);
    case SurfaceType::kSphere: return Surface<S>::sphere(a);
    case SurfaceType::kCircularCylinder: return Surface<S>::circular_cylinder(a);
  }
  return {};
}

template <typename S>
Workload<S> make_workload(SurfaceType type) {
  std::mt19937 rng(20240601u + static_cast<unsigned>(type));
  std::uniform_real_distribution<double> u(-1, 1);
  Workload<S> w;
  for (int p = 0; p < kPatches; ++p) {
    w.surfaces.push_back(make_surface<S>(type, rng));
    const Surface<double> sd = w.surfaces.back().template cast<double>();
    for (int i = 0; i < kPointsPerPatch;) {
      const double x = 0.02 * u(rng), y = 0.02 * u(rng);
      if (x * x + y * y > 0.02 * 0.02) continue;  // inside the 2 cm circle bound
      const double h = sd.height(x, y);
      if (!std::isfinite(h)) continue;
      w.points.push_back(Vec3d(x, y, h + 0.003 * u(rng)).cast<S>());
      ++i;
    }
  }
  return w;
}

template <typename S>
void BM_ClosestPoint(benchmark::State& state) {
  const auto type = static_cast<SurfaceType>(state.range(0));
  const Workload<S> w = make_workload<S>(type);
  int patch = 0;
  for (auto _ : state) {
    const Surface<S>& s = w.surfaces[patch];
    const Vec3<S>* q = &w.points[static_cast<std::size_t>(patch) * kPointsPerPatch];
    S sum = S(0);
    for (int i = 0; i < kPointsPerPatch; ++i) sum += closest_point(s, q[i]).distance;
    benchmark::DoNotOptimize(sum);
    patch = (patch + 1) % kPatches;
  }
  state.SetItemsProcessed(state.iterations() * kPointsPerPatch);
  long evals = 0;
  for (int p = 0; p < kPatches; ++p) {
    for (int i = 0; i < kPointsPerPatch; ++i) {
      evals += detail::closest_point_solve(w.surfaces[p], w.points[p * kPointsPerPatch + i]).iterations;
    }
  }
  state.counters["evals_per_point"] = double(evals) / (kPatches * kPointsPerPatch);
  state.counters["ns_per_point"] =
      benchmark::Counter(double(state.iterations()) * kPointsPerPatch,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(to_string(type));
}

template <typename S>
void BM_ClosestPoints(benchmark::State& state) {
  const auto type = static_cast<SurfaceType>(state.range(0));
  const Workload<S> w = make_workload<S>(type);
  std::vector<ClosestPoint<S>> out(kPointsPerPatch);
  int patch = 0;
  for (auto _ : state) {
    closest_points(w.surfaces[patch], &w.points[static_cast<std::size_t>(patch) * kPointsPerPatch], kPointsPerPatch,
                   out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
    patch = (patch + 1) % kPatches;
  }
  state.SetItemsProcessed(state.iterations() * kPointsPerPatch);
  state.counters["ns_per_point"] =
      benchmark::Counter(double(state.iterations()) * kPointsPerPatch,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(to_string(type));
}

template <typename S>
void BM_VerticalDistance(benchmark::State& state) {
  const auto type = static_cast<SurfaceType>(state.range(0));
  const Workload<S> w = make_workload<S>(type);
  int patch = 0;
  for (auto _ : state) {
    const Surface<S>& s = w.surfaces[patch];
    const Vec3<S>* q = &w.points[static_cast<std::size_t>(patch) * kPointsPerPatch];
    S sum = S(0);
    for (int i = 0; i < kPointsPerPatch; ++i) sum += std::abs(s.implicit(q[i])) / S(2);
    benchmark::DoNotOptimize(sum);
    patch = (patch + 1) % kPatches;
  }
  state.SetItemsProcessed(state.iterations() * kPointsPerPatch);
  state.counters["ns_per_point"] =
      benchmark::Counter(double(state.iterations()) * kPointsPerPatch,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(to_string(type));
}

void AllTypes(benchmark::internal::Benchmark* b) {
  for (int t = 0; t < kSurfaceTypeCount; ++t) b->Arg(t);
}

BENCHMARK_TEMPLATE(BM_ClosestPoint, double)->Apply(AllTypes);
BENCHMARK_TEMPLATE(BM_ClosestPoint, float)->Apply(AllTypes);
BENCHMARK_TEMPLATE(BM_ClosestPoints, double)->Apply(AllTypes);
BENCHMARK_TEMPLATE(BM_ClosestPoints, float)->Apply(AllTypes);
BENCHMARK_TEMPLATE(BM_VerticalDistance, double)->Apply(AllTypes);

}  // namespace
}  // namespace cpatch
