// Peers of BM_Fit through Ceres, in the same binary: the same 64 noisy
// neighbourhoods (testing::reference_neighbourhoods), the same covariance
// weights, the same FitOptions.
//
// Every peer's timed loop includes the whole fit from the raw points, as
// BM_Fit's does: gathering, the weighted plane and the quadric start
// (quadric_initial_state), then the solve, then the canonical frame and the
// boundary. What differs is only the solve:
//
// - BM_Fit_CeresProblem/N: fit_patch_ceres, i.e. a ceres::Problem with one
//   AutoDiffCostFunction per point, the pose manifold, ceres::Solve with
//   DENSE_QR (BM_Fit_CeresProblemCholesky: DENSE_NORMAL_CHOLESKY), one
//   thread, silent. It also does the type decision and the covariance
//   (from autodiff Jacobians), as BM_Fit does. Problem construction
//   allocates per fit; that is part of what using ceres::Problem costs.
// - BM_Fit_TinySolver/N: ceres::TinySolver over the six normal-line
//   parameters with ceres::TinySolverAutoDiffFunction; functor, adapter and
//   solver are reused across fits (no allocation once warm, like BM_Fit).
//   It skips the covariance (one 6x6 inverse in BM_Fit) and has no type
//   decision refit (the reference data never triggers one: BM_Fit reports
//   the same lm_iterations either way).
#include <benchmark/benchmark.h>

#include <ceres/tiny_solver.h>
#include <ceres/tiny_solver_autodiff_function.h>

#include "cpatch/ceres/ceres_patch_fitter.hpp"
#include "support/synthetic_patch.hpp"

namespace cpatch {
namespace {

/// The reference neighbourhoods as plain arrays.
struct CeresPeerData {
  std::vector<std::vector<Vec3d>> points;
  std::vector<std::vector<Mat3d>> covariances;
};

CeresPeerData ceres_peer_data(int n) {
  CeresPeerData d;
  for (auto& s : testing::reference_neighbourhoods(n)) {
    d.points.push_back(std::move(s.points));
    d.covariances.push_back(std::move(s.covariances));
  }
  return d;
}

/// Skips the benchmark unless `peer` and the fast path agree on the first
/// neighbourhood (both minimise the same cost; with the default tolerances
/// they stop within a small fraction of sigma_k ~ 3 1/m of each other).
bool agrees_with_fast_path(benchmark::State& state, const CeresPeerData& d, const FitResult<double>& peer) {
  FitWorkspace<double> ws;
  const auto fast = fit_patch<double, double>(Span<const Vec3d>(d.points[0]), Span<const Mat3d>(d.covariances[0]),
                                              FitOptions{}, ws);
  if (!peer.ok() || !fast.ok() || std::abs(peer.patch.surface().ky() - fast.patch.surface().ky()) > 0.1 ||
      std::abs(peer.patch.surface().kx() - fast.patch.surface().kx()) > 0.1) {
    state.SkipWithError(("peer disagrees with fit_patch: " + peer.message).c_str());
    return false;
  }
  return true;
}

void BM_Fit_CeresProblem(benchmark::State& state, ceres::LinearSolverType solver) {
  const int n = static_cast<int>(state.range(0));
  const CeresPeerData d = ceres_peer_data(n);
  const FitOptions o;
  CeresFitOptions c;
  c.linear_solver = solver;
  auto fit = [&](std::size_t i) {
    return fit_patch_ceres<double>(Span<const Vec3d>(d.points[i]), Span<const Mat3d>(d.covariances[i]), o, c);
  };
  if (!agrees_with_fast_path(state, d, fit(0))) return;
  std::size_t i = 0, iterations = 0;
  for (auto _ : state) {
    const auto r = fit(i);
    benchmark::DoNotOptimize(r);
    iterations += static_cast<std::size_t>(r.iterations);
    i = (i + 1) % d.points.size();
  }
  state.counters["lm_iterations"] = benchmark::Counter(double(iterations), benchmark::Counter::kAvgIterations);
}
BENCHMARK_CAPTURE(BM_Fit_CeresProblem, dense_qr, ceres::DENSE_QR)
    ->Name("BM_Fit_CeresProblem")->Arg(20)->Arg(50)->Arg(100)->Arg(200);
BENCHMARK_CAPTURE(BM_Fit_CeresProblem, dense_normal_cholesky, ceres::DENSE_NORMAL_CHOLESKY)
    ->Name("BM_Fit_CeresProblemCholesky")->Arg(50);

/// The fit with ceres::TinySolver for the solve; see the file comment.
class TinyFitter {
 public:
  using Function = ceres::TinySolverAutoDiffFunction<TinySolverAlgebraicFunctor, Eigen::Dynamic, 6>;

  /// `n` points per fit (all finite here, so the residual count is fixed).
  explicit TinyFitter(int n)
      : model_(surface_model<double>(SurfaceType::kEllipticParaboloid, CentreMode::kOnNormalLine)),
        functor_(ws_.points, model_.curvature_map, Mat3d::Identity(), Vec3d::Zero(), Vec3d::UnitZ()) {
    ws_.points.size = n;  // the adapter sizes its buffers from NumResiduals() once
    function_ = std::make_unique<Function>(functor_);
    solver_.options.max_num_iterations = options_.max_iterations;
    solver_.options.initial_trust_region_radius = 1.0 / options_.initial_lambda;
    // TinySolver's function tolerance is absolute on sum r^2; the fast
    // path's is relative, and sum r^2 ~ n at the minimum (a chi-square).
    solver_.options.function_tolerance = options_.function_tolerance * n;
  }

  FitResult<double> fit(const std::vector<Vec3d>& points, const std::vector<Mat3d>& covariances) {
    gather_points<double, double>(Span<const Vec3d>(points), Span<const Mat3d>(covariances), nullptr,
                                  options_.max_points, ws_.points);
    PlaneEstimate<double> plane;
    if (fit_weighted_plane(ws_.points, Vec3d(options_.viewpoint), options_.min_spread_ratio, plane) !=
        PlaneDegeneracy::kNone) {
      return detail::failure<double>(FitStatus::kDegenerate, "degenerate", ws_.points.size, 0);
    }
    ModelState<double> state = quadric_initial_state(ws_.points, plane, model_);
    functor_.set_start(state.rotation, state.apex, plane.normal());
    Eigen::Matrix<double, 6, 1> x;
    x << state.k.x(), state.k.y(), 0, 0, 0, 0;
    const auto& summary = solver_.Solve(*function_, &x);
    state.k = model_.curvature_map * Vec2<double>(x[0], x[1]);
    state.rotation = state.rotation * so3_exp(Vec3d(x.segment<3>(2)));
    state.apex += x[5] * plane.normal();
    Eigen::Matrix<double, 8, 8> cov = Eigen::Matrix<double, 8, 8>::Zero();
    detail::swap_to_canonical(state, cov);
    const SurfaceType type =
        state.k.x() * state.k.y() < 0 ? SurfaceType::kHyperbolicParaboloid : SurfaceType::kEllipticParaboloid;
    const LmTermination end = summary.status == decltype(solver_)::HIT_MAX_ITERATIONS
                                  ? LmTermination::kMaxIterations
                                  : LmTermination::kFunctionTolerance;
    return detail::finish_patch<double>(ws_, state, cov, type, Vec3d(options_.viewpoint - ws_.points.origin),
                                        options_, end, 2 * summary.initial_cost, 2 * summary.final_cost,
                                        summary.iterations, 0, 6);
  }

 private:
  FitOptions options_;
  FitWorkspace<double> ws_;
  SurfaceModel<double> model_;
  TinySolverAlgebraicFunctor functor_;
  std::unique_ptr<Function> function_;
  ceres::TinySolver<Function> solver_;
};

void BM_Fit_TinySolver(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const CeresPeerData d = ceres_peer_data(n);
  TinyFitter fitter(n);
  if (!agrees_with_fast_path(state, d, fitter.fit(d.points[0], d.covariances[0]))) return;
  std::size_t i = 0, iterations = 0;
  for (auto _ : state) {
    const auto r = fitter.fit(d.points[i], d.covariances[i]);
    benchmark::DoNotOptimize(r);
    iterations += static_cast<std::size_t>(r.iterations);
    i = (i + 1) % d.points.size();
  }
  state.counters["lm_iterations"] = benchmark::Counter(double(iterations), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_Fit_TinySolver)->Arg(20)->Arg(50)->Arg(100)->Arg(200);

}  // namespace
}  // namespace cpatch
