// Fit plus validation, and validation's two measures alone, on the same
// neighbourhoods as BM_Fit.
#include <map>

#include <benchmark/benchmark.h>

#include "cpatch/fit/patch_fitter.hpp"
#include "cpatch/validate/patch_validation.hpp"
#include "support/synthetic_patch.hpp"

namespace cpatch {
namespace {

/// The reference neighbourhoods and the patch fitted to each.
struct FittedNeighbourhoods {
  std::vector<testing::PatchSamples> samples;
  std::vector<Patchd> fitted;
};

const FittedNeighbourhoods& fitted_neighbourhoods(int n) {
  static std::map<int, FittedNeighbourhoods> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  FittedNeighbourhoods nb;
  nb.samples = testing::reference_neighbourhoods(n);
  FitWorkspace<double> ws;
  for (const auto& s : nb.samples) {
    nb.fitted.push_back(
        fit_patch<double, double>(Span<const Vec3d>(s.points), Span<const Mat3d>(s.covariances), FitOptions{}, ws).patch);
  }
  return cache.emplace(n, std::move(nb)).first->second;
}

void BM_FitValidate(benchmark::State& state) {
  const auto& nb = fitted_neighbourhoods(static_cast<int>(state.range(0)));
  FitWorkspace<double> ws;
  const FitOptions fo;
  const ValidationOptions vo;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& s = nb.samples[i];
    const auto r = fit_patch<double, double>(Span<const Vec3d>(s.points), Span<const Mat3d>(s.covariances), fo, ws);
    const auto v = validate_patch(r.patch, Span<const Vec3d>(s.points), vo);
    benchmark::DoNotOptimize(v);
    i = (i + 1) % nb.samples.size();
  }
}
BENCHMARK(BM_FitValidate)->Arg(20)->Arg(50)->Arg(100)->Arg(200);

void BM_Residual(benchmark::State& state) {
  const auto& nb = fitted_neighbourhoods(static_cast<int>(state.range(0)));
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(surface_residual(nb.fitted[i], Span<const Vec3d>(nb.samples[i].points)));
    i = (i + 1) % nb.samples.size();
  }
}
BENCHMARK(BM_Residual)->Arg(50);

void BM_Coverage(benchmark::State& state) {
  const auto& nb = fitted_neighbourhoods(static_cast<int>(state.range(0)));
  const ValidationOptions vo;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(bound_coverage(nb.fitted[i], Span<const Vec3d>(nb.samples[i].points), vo));
    i = (i + 1) % nb.samples.size();
  }
}
BENCHMARK(BM_Coverage)->Arg(50);

}  // namespace
}  // namespace cpatch
