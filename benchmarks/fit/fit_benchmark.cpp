#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

#include "cpatch/fit/patch_fitter.hpp"
#include "support/synthetic_patch.hpp"

namespace cpatch {
namespace {

// The reference data (testing::reference_neighbourhoods): an
// ellipse-bounded elliptic paraboloid of radius 4 cm with Kinect covariance
// weights at about 1 m, 64 noisy neighbourhoods.
template <typename S>
void fit_reference(benchmark::State& state, CentreMode centre) {
  const int n = static_cast<int>(state.range(0));
  const auto data = testing::reference_neighbourhoods(n);
  std::vector<std::vector<Vec3<S>>> pts(data.size());
  std::vector<std::vector<Mat3<S>>> cov(data.size());
  for (std::size_t i = 0; i < data.size(); ++i) {
    for (int j = 0; j < n; ++j) {
      pts[i].push_back(data[i].points[j].cast<S>());
      cov[i].push_back(data[i].covariances[j].cast<S>());
    }
  }
  FitWorkspace<S> ws;
  FitOptions o;
  o.centre = centre;
  std::size_t i = 0, iterations = 0;
  for (auto _ : state) {
    const auto r = fit_patch<S, S>(Span<const Vec3<S>>(pts[i]), Span<const Mat3<S>>(cov[i]), o, ws);
    benchmark::DoNotOptimize(r);
    iterations += r.iterations;
    i = (i + 1) % data.size();
  }
  state.counters["lm_iterations"] = benchmark::Counter(double(iterations), benchmark::Counter::kAvgIterations);
}

template <typename S>
void BM_Fit(benchmark::State& state) {
  fit_reference<S>(state, CentreMode::kOnNormalLine);
}
BENCHMARK_TEMPLATE(BM_Fit, double)->Name("BM_Fit")->Arg(20)->Arg(50)->Arg(100)->Arg(200);
BENCHMARK_TEMPLATE(BM_Fit, float)->Name("BM_Fit_float")->Arg(50);

// The same fits with a free apex (CentreMode::kFree: the normal-line fit,
// then the apex released on the geometric residual).
void BM_Fit_FreeCentre(benchmark::State& state) { fit_reference<double>(state, CentreMode::kFree); }
BENCHMARK(BM_Fit_FreeCentre)->Arg(50);

// BM_Fit/50 with the kernels capped at a level (simd_level.hpp), the
// second argument: 0 baseline, 1 AVX2, 2 AVX-512 (capped at what the CPU
// has; BM_Fit itself runs the detected level). The baseline is what the
// fit costs without run-time dispatch, in the same binary.
template <typename S>
void BM_Fit_SimdLevel(benchmark::State& state) {
  const auto level = static_cast<SimdLevel>(state.range(1));
  set_simd_level(level);
  state.SetLabel(to_string(simd_level()));
  BM_Fit<S>(state);
  set_simd_level(SimdLevel::kAvx512);
}
BENCHMARK_TEMPLATE(BM_Fit_SimdLevel, double)->Name("BM_Fit_SimdLevel")->Args({50, 0})->Args({50, 1})->Args({50, 2});
BENCHMARK_TEMPLATE(BM_Fit_SimdLevel, float)->Name("BM_Fit_float_SimdLevel")->Args({50, 0})->Args({50, 2});

// The quadric start alone (quadric_initialisation.hpp: its 21 weighted
// sums, the 6x6 solve, the principal curvatures) on the gathered, plane-
// centred reference neighbourhoods of 50 points, at each level (second
// argument as above; levels the CPU lacks run the widest it has).
void BM_QuadricStart(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto level = static_cast<SimdLevel>(std::min<int>(static_cast<int>(state.range(1)),
                                                          static_cast<int>(detected_simd_level())));
  state.SetLabel(to_string(level));
  const auto data = testing::reference_neighbourhoods(n);
  std::vector<PointSet<double>> sets(data.size());
  std::vector<PlaneEstimate<double>> planes(data.size());
  for (std::size_t i = 0; i < data.size(); ++i) {
    gather_points<double, double>(Span<const Vec3d>(data[i].points), Span<const Mat3d>(data[i].covariances), nullptr,
                                  n, sets[i]);
    if (fit_weighted_plane(sets[i], Vec3d(Vec3d::Zero()), 1e-3, planes[i]) != PlaneDegeneracy::kNone) {
      state.SkipWithError("degenerate reference neighbourhood");
      return;
    }
  }
  const SurfaceModel<double> model = surface_model<double>(SurfaceType::kEllipticParaboloid, CentreMode::kOnNormalLine);
  std::size_t i = 0;
  for (auto _ : state) {
    const ModelState<double> s = quadric_initial_state(sets[i], planes[i], model, level);
    benchmark::DoNotOptimize(s);
    i = (i + 1) % sets.size();
  }
}
BENCHMARK(BM_QuadricStart)->Args({50, 0})->Args({50, 1})->Args({50, 2});

}  // namespace
}  // namespace cpatch
