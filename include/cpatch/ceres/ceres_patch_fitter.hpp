#pragma once
/// \file
/// The patch fit of fit/patch_fitter.hpp with the Levenberg-Marquardt solve
/// done by ceres::Solve on a ceres::Problem: for cross-checks of the fast
/// solver and for robust or offline fits. Everything else is the fast path's
/// own code: gathering, the weighted plane, the quadric start, the surface
/// models and their gauge masks, the type decision and refit, the canonical
/// frame, the boundary. Both minimise the same cost, so they agree to the
/// solvers' tolerances.
///
/// The problem: one ceres::AutoDiffCostFunction per point wrapping
/// weighted_algebraic_residual, a curvature block (a, b) (a SubsetManifold
/// or a constant block for the slots the model masks) and a pose block on
/// PatchPoseManifold (rotation about the patch's own axes, apex on the
/// normal line or free, with the model's gauge slots removed). Robust losses
/// map to ceres::HuberLoss / ceres::CauchyLoss with FitOptions::robust_scale:
/// Ceres's rho(s) on s = r^2 is the fast path's rho.
///
/// Costs: Ceres reports 0.5 sum rho(r_i^2); FitResult reports sum rho(r_i^2)
/// (a chi-square without a loss), so FitResult costs are twice the Ceres
/// summary's. Iterations are Ceres's steps, accepted and rejected (its
/// iteration 0, the start, is not one).
/// FitOptions maps onto ceres::Solver::Options as: max_iterations ->
/// max_num_iterations, function_tolerance and parameter_tolerance -> the
/// same names (Ceres measures the step relative to the norm of all
/// parameters), initial_lambda -> 1 / initial_trust_region_radius (Ceres's
/// LM damping is mu diag(J^T J), mu = 1 / radius, i.e. Marquardt's lambda);
/// lambda_factor has no Ceres counterpart (Ceres adapts mu from the gain ratio).
///
/// The covariance is (J^T W J)^-1 on the free parameters at the solution,
/// with J from Ceres autodiff in PatchPoseManifold's tangent and W the
/// iteratively reweighted least squares weights rho'(r^2) — the fast path's
/// definition, computed independently of its kernel.
///
/// Nothing is printed: Solver::Options::logging_type is SILENT, options are
/// checked with Solver::Options::IsValid before ceres::Solve (which would
/// log invalid ones through glog), and the summaries go to CeresFitReport.
/// Not supported (kInvalidOptions): FitOptions::residual = kGeometric, and
/// CentreMode::kFree, which the fast path refines on the geometric residual.
/// Thread safety: reentrant; each call builds its own problem.

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include "cpatch/ceres/ceres_residual.hpp"
#include "cpatch/ceres/patch_pose_manifold.hpp"
#include "cpatch/fit/patch_fitter.hpp"

namespace cpatch {

/// Ceres-specific settings; the fit itself is configured by FitOptions.
struct CeresFitOptions {
  /// DENSE_QR (Ceres's recommendation for small dense problems) or
  /// DENSE_NORMAL_CHOLESKY: the problem has at most 8 parameters.
  ceres::LinearSolverType linear_solver = ceres::DENSE_QR;
  /// Ceres's stop on the max-norm of the projected gradient (of 0.5 sum rho), >= 0.
  double gradient_tolerance = 1e-10;
  int num_threads = 1;  ///< >= 1; one thread is fastest for one patch

  bool validate(std::string* why = nullptr) const {
    auto fail = [&](const char* field, double value, const char* expected) {
      if (why) *why = std::string("CeresFitOptions.") + field + " = " + std::to_string(value) + ", expected " + expected;
      return false;
    };
    if (linear_solver != ceres::DENSE_QR && linear_solver != ceres::DENSE_NORMAL_CHOLESKY) {
      return fail("linear_solver", static_cast<double>(linear_solver), "DENSE_QR or DENSE_NORMAL_CHOLESKY");
    }
    if (!(std::isfinite(gradient_tolerance) && gradient_tolerance >= 0)) {
      return fail("gradient_tolerance", gradient_tolerance, ">= 0");
    }
    if (num_threads < 1) return fail("num_threads", num_threads, ">= 1");
    return true;
  }
};

/// What Ceres said: one summary per solve (the general fit, then the
/// reduced refit when the automatic type decision chose a reduced form).
struct CeresFitReport {
  std::vector<ceres::Solver::Summary> solves;
};

/// The Solver::Options a fit uses (silent, single problem, LM).
inline ceres::Solver::Options ceres_solver_options(const FitOptions& o, const CeresFitOptions& c) {
  ceres::Solver::Options s;
  s.minimizer_type = ceres::TRUST_REGION;
  s.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  s.linear_solver_type = c.linear_solver;
  s.num_threads = c.num_threads;
  s.max_num_iterations = o.max_iterations;
  s.function_tolerance = o.function_tolerance;
  s.parameter_tolerance = o.parameter_tolerance;
  s.gradient_tolerance = c.gradient_tolerance;
  s.initial_trust_region_radius = 1.0 / o.initial_lambda;
  s.logging_type = ceres::SILENT;
  s.minimizer_progress_to_stdout = false;
  return s;
}

/// Fits a patch to `points` (sensor frame) with per-point covariances
/// (same length, or empty for isotropic unit weights); see the file comment.
template <typename P>
FitResult<double> fit_patch_ceres(Span<const Vec3<P>> points, Span<const Mat3d> covariances, const FitOptions& options,
                                  const CeresFitOptions& ceres_options = {}, CeresFitReport* report = nullptr);

/// As above with covariances from a range-sensor error model.
template <typename P>
FitResult<double> fit_patch_ceres(Span<const Vec3<P>> points, const SensorModel& sensor, const FitOptions& options,
                                  const CeresFitOptions& ceres_options = {}, CeresFitReport* report = nullptr);

namespace detail {

/// Options checks, in the fast path's order, plus the Ceres ones.
inline bool ceres_options_ok(const FitOptions& o, const CeresFitOptions& c, std::string* why) {
  if (!o.validate(why) || !c.validate(why)) return false;
  if (o.residual != ResidualKind::kAlgebraic) {
    *why = std::string("FitOptions.residual = ") + to_string(o.residual) + ", the Ceres backend supports algebraic";
    return false;
  }
  if (o.centre != CentreMode::kOnNormalLine) {
    // The fast path refines a free apex on the geometric residual, which
    // this backend does not have.
    *why = "FitOptions.centre = free, the Ceres backend fits the apex on the normal line";
    return false;
  }
  std::string ceres_why;
  if (!ceres_solver_options(o, c).IsValid(&ceres_why)) {
    *why = "ceres::Solver::Options: " + ceres_why;
    return false;
  }
  return true;
}

/// Curvature parameters (a, b) with K = map (a, b), for a K on the map
/// (the map's columns are orthogonal).
inline Vec2<double> curvature_parameters(const SurfaceModel<double>& model, const Vec3d& k) {
  Vec2<double> ab = Vec2<double>::Zero();
  for (int j = 0; j < 2; ++j) {
    const double norm2 = model.curvature_map.col(j).squaredNorm();
    if (norm2 > 0) ab[j] = model.curvature_map.col(j).dot(k) / norm2;
  }
  return ab;
}

inline ceres::LossFunction* make_ceres_loss(const FitOptions& o) {
  switch (o.robust_loss) {
    case RobustLoss::kHuber: return new ceres::HuberLoss(o.robust_scale);
    case RobustLoss::kCauchy: return new ceres::CauchyLoss(o.robust_scale);
    case RobustLoss::kNone: break;
  }
  return nullptr;
}

/// The problem of one solve; the blocks live here, the problem owns the rest.
struct CeresPatchProblem {
  double ab[2] = {0, 0};
  double pose[PatchPoseManifold::kAmbientSize] = {1, 0, 0, 0, 0, 0, 0};
  ceres::Problem problem;
  std::vector<ceres::CostFunction*> costs;  ///< owned by `problem`
  ceres::LossFunction* loss = nullptr;      ///< owned by `problem` (shared by every block)
};

inline void build_ceres_problem(const PointSet<double>& set, const SurfaceModel<double>& model, const Vec3d& n0,
                                const FitOptions& o, const ModelState<double>& state, CeresPatchProblem& p) {
  const Vec2<double> ab = curvature_parameters(model, state.k);
  p.ab[0] = ab[0];
  p.ab[1] = ab[1];
  pose_block_from_state(state.rotation, state.apex, p.pose);
  p.loss = make_ceres_loss(o);
  p.costs.reserve(static_cast<std::size_t>(set.size));
  for (int i = 0; i < set.size; ++i) {
    p.costs.push_back(AlgebraicResidualFunctor::create(set.point(i), set.covariance(i), model.curvature_map));
    p.problem.AddResidualBlock(p.costs.back(), p.loss, p.ab, p.pose);
  }
  if (!model.free[0] && !model.free[1]) {
    p.problem.SetParameterBlockConstant(p.ab);
  } else if (!model.free[0] || !model.free[1]) {
    p.problem.SetManifold(p.ab, new ceres::SubsetManifold(2, {model.free[0] ? 1 : 0}));
  }
  p.problem.SetManifold(p.pose, new PatchPoseManifold(model.free, o.centre, n0));
}

/// (J^T W J)^-1 from the problem's autodiff Jacobians in the full tangent
/// (masked slots included, then zeroed by the mapping), in FitResult's layout.
template <int NP>
Eigen::Matrix<double, 8, 8> ceres_covariance(FitWorkspace<double>& ws, const SurfaceModel<double>& model,
                                             const Vec3d& n0, const FitOptions& o, const ModelState<double>& state,
                                             const CeresPatchProblem& p) {
  std::array<bool, 8> all{};
  all.fill(true);
  const Eigen::Matrix<double, 7, 6> plus = PatchPoseManifold(all, o.centre, n0).full_plus_jacobian(p.pose);
  NormalEquations<double, NP> ne;
  const double* blocks[2] = {p.ab, p.pose};
  for (const ceres::CostFunction* cost : p.costs) {
    double r = 0;
    Eigen::Matrix<double, 1, 2> j_ab;
    Eigen::Matrix<double, 1, 7> j_pose;
    double* jacobians[2] = {j_ab.data(), j_pose.data()};
    if (!cost->Evaluate(blocks, &r, jacobians)) return Eigen::Matrix<double, 8, 8>::Zero();
    double rho[3] = {r * r, 1.0, 0.0};
    if (p.loss) p.loss->Evaluate(r * r, rho);
    Eigen::Matrix<double, 1, NP> row;
    row << j_ab, (j_pose * plus).template leftCols<NP - 2>();
    ne.jtj.noalias() += rho[1] * row.transpose() * row;
  }
  return ParaboloidProblem<double, NP>(ws.points, model, n0, o, ws.scratch, 1.0).covariance(state, ne);
}

/// Steps taken (accepted and rejected); Ceres lists the start as iteration 0
/// and counts it as a successful step.
inline int ceres_iterations(const ceres::Solver::Summary& s) {
  return std::max(0, static_cast<int>(s.iterations.size()) - 1);
}

/// One ceres::Solve from `state` for `model`; false when Ceres found no
/// usable solution (its message is in `summary`).
template <int NP>
bool ceres_solve_model(FitWorkspace<double>& ws, const SurfaceModel<double>& model, const Vec3d& n0,
                       const FitOptions& o, const CeresFitOptions& c, int max_iterations, ModelState<double>& state,
                       ceres::Solver::Summary& summary, Eigen::Matrix<double, 8, 8>& cov) {
  CeresPatchProblem p;
  build_ceres_problem(ws.points, model, n0, o, state, p);
  ceres::Solver::Options so = ceres_solver_options(o, c);
  so.max_num_iterations = max_iterations;
  ceres::Solve(so, &p.problem, &summary);
  if (!summary.IsSolutionUsable() || !std::isfinite(summary.final_cost)) return false;
  state.k = model.curvature_map * Vec2<double>(p.ab[0], p.ab[1]);
  state_from_pose_block(p.pose, state.rotation, state.apex);
  cov = o.compute_covariance ? ceres_covariance<NP>(ws, model, n0, o, state, p) : Eigen::Matrix<double, 8, 8>::Zero();
  return true;
}

/// The reduced form's start from the general fit (as in fit_gathered).
inline Vec3d reduced_curvatures(SurfaceType type, const Vec3d& k) {
  if (type == SurfaceType::kPlane) return Vec3d::Zero();
  if (type == SurfaceType::kCircularParaboloid) return Vec3d(0.5 * (k.x() + k.y()), 0.5 * (k.x() + k.y()), 0);
  return Vec3d(0, k.y(), 0);
}

/// Step 5 of patch_fitter.hpp: the scale-aware type decision and, for a
/// reduced form, a refit from the projected curvatures. False if that
/// refit found no usable solution.
template <int NP>
bool ceres_decide_and_refit(FitWorkspace<double>& ws, const Vec3d& n0, const FitOptions& o, const CeresFitOptions& c,
                            SurfaceType& type, SurfaceModel<double>& model, ModelState<double>& state,
                            Eigen::Matrix<double, 8, 8>& cov, int& iterations,
                            std::vector<ceres::Solver::Summary>& solves) {
  const int n = ws.points.size;
  local_coordinates(ws.points, state, ws.scratch);
  const double radius = std::max(span_radius(ws.scratch, n), 1e-6);
  // The fast path's rule, curvature sigmas included (Ceres's cost is half
  // the fast path's).
  const Vec2<double> sigma = curvature_sigmas(o.compute_covariance, cov(kCovKx, kCovKx), cov(kCovKy, kCovKy),
                                              2.0 * solves.back().final_cost, n, NP);
  type = decide_surface_type(state.k.x(), state.k.y(), radius, o.type_tolerance, sigma, o.type_significance);
  if (type == SurfaceType::kEllipticParaboloid || type == SurfaceType::kHyperbolicParaboloid) return true;
  model = surface_model<double>(type, o.centre);
  state.k = reduced_curvatures(type, state.k);
  solves.emplace_back();
  if (!ceres_solve_model<NP>(ws, model, n0, o, c, std::max(1, o.max_iterations - iterations), state, solves.back(),
                             cov)) {
    return false;
  }
  iterations += ceres_iterations(solves.back());
  return true;
}

/// Steps 3-6 of patch_fitter.hpp with ceres::Solve for the LM loop.
template <int NP>
FitResult<double> ceres_fit_gathered(FitWorkspace<double>& ws, const PlaneEstimate<double>& plane,
                                     const FitOptions& o, const CeresFitOptions& c, int skipped,
                                     std::vector<ceres::Solver::Summary>& solves) {
  const int n = ws.points.size;
  const Vec3d n0 = plane.normal();
  const bool automatic = !o.surface_type.has_value();
  SurfaceType type = o.surface_type.value_or(SurfaceType::kEllipticParaboloid);
  SurfaceModel<double> model = surface_model<double>(type, o.centre);
  ModelState<double> state = quadric_initial_state(ws.points, plane, model);
  Eigen::Matrix<double, 8, 8> cov;
  solves.emplace_back();
  if (!ceres_solve_model<NP>(ws, model, n0, o, c, o.max_iterations, state, solves.back(), cov)) {
    return failure<double>(FitStatus::kNumericalFailure, "ceres: " + solves.back().message, n, skipped);
  }
  int iterations = ceres_iterations(solves.back());
  swap_to_canonical(state, cov);
  if (automatic && !ceres_decide_and_refit<NP>(ws, n0, o, c, type, model, state, cov, iterations, solves)) {
    return failure<double>(FitStatus::kNumericalFailure, "ceres (reduced refit): " + solves.back().message, n,
                           skipped);
  }
  if (!curvatures_fit_type(type, state.k.x(), state.k.y())) {
    return failure<double>(FitStatus::kDegenerate,
                           std::string("the points do not fit the forced type ") + to_string(type) + ": kx = " +
                               std::to_string(state.k.x()) + ", ky = " + std::to_string(state.k.y()) + " 1/m",
                           n, skipped);
  }
  if (automatic && type == SurfaceType::kEllipticParaboloid && state.k.x() * state.k.y() < 0) {
    type = SurfaceType::kHyperbolicParaboloid;
  }
  int parameters = 0;
  for (int j = 0; j < NP; ++j) parameters += model.free[static_cast<std::size_t>(j)] ? 1 : 0;
  const LmTermination termination = solves.back().termination_type == ceres::NO_CONVERGENCE
                                         ? LmTermination::kMaxIterations
                                         : LmTermination::kFunctionTolerance;
  return finish_patch<double>(ws, state, cov, type, Vec3d(o.viewpoint - ws.points.origin), o, termination,
                              2.0 * solves.front().initial_cost, 2.0 * solves.back().final_cost, iterations, skipped,
                              parameters);
}

/// The fast path's checks of options and input sizes, plus the Ceres ones;
/// false with the failure in `out`.
template <typename P>
bool ceres_inputs_ok(Span<const Vec3<P>> points, Span<const Mat3d> covariances, const SensorModel* sensor,
                     const FitOptions& o, const CeresFitOptions& c, FitResult<double>& out) {
  std::string why;
  const int total = static_cast<int>(points.size());
  if (!ceres_options_ok(o, c, &why)) {
    out = failure<double>(FitStatus::kInvalidOptions, why, 0, total);
  } else if (!covariances.empty() && covariances.size() != points.size()) {
    out = failure<double>(FitStatus::kInvalidOptions,
                          "covariances has " + std::to_string(covariances.size()) +
                              " entries, expected one per point (" + std::to_string(total) + ") or none",
                          0, total);
  } else if (sensor && !validate(*sensor, &why)) {
    out = failure<double>(FitStatus::kInvalidOptions, why, 0, total);
  } else if (total == 0) {
    out = failure<double>(FitStatus::kTooFewPoints, "no points given", 0, 0);
  } else {
    return true;
  }
  return false;
}

/// Steps 1-2 of patch_fitter.hpp (gathering, weighted plane) with the fast
/// path's statuses and messages; false with the failure in `out`.
template <typename P>
bool ceres_gather(Span<const Vec3<P>> points, Span<const Mat3d> covariances, const SensorModel* sensor,
                  const FitOptions& o, FitWorkspace<double>& ws, PlaneEstimate<double>& plane, int& skipped,
                  FitResult<double>& out) {
  const int total = static_cast<int>(points.size());
  const GatherCounts counts = gather_points<double, P>(points, covariances, sensor, o.max_points, ws.points);
  const int used = ws.points.size;
  skipped = counts.non_finite + counts.subsampled_out;
  if (counts.finite == 0) {
    out = failure<double>(FitStatus::kNonFiniteInput,
                          "all " + std::to_string(total) +
                              " points have non-finite coordinates or unusable covariances",
                          0, total);
    return false;
  }
  if (used < o.min_points) {
    out = failure<double>(FitStatus::kTooFewPoints,
                          std::to_string(used) + " usable points (" + std::to_string(counts.non_finite) +
                              " non-finite dropped), need at least min_points = " + std::to_string(o.min_points),
                          used, skipped);
    return false;
  }
  const PlaneDegeneracy deg = fit_weighted_plane(ws.points, Vec3d(o.viewpoint), o.min_spread_ratio, plane);
  if (deg == PlaneDegeneracy::kNone) return true;
  const Vec3d sd = plane.variances.cwiseSqrt();
  out = failure<double>(FitStatus::kDegenerate,
                        std::string(deg == PlaneDegeneracy::kCoincident ? "points coincide" : "points are collinear") +
                            ": principal spreads " + std::to_string(sd[0]) + ", " + std::to_string(sd[1]) + ", " +
                            std::to_string(sd[2]) + " m (second/first must exceed min_spread_ratio = " +
                            std::to_string(o.min_spread_ratio) + ")",
                        used, skipped);
  return false;
}

template <typename P>
FitResult<double> fit_patch_ceres_impl(Span<const Vec3<P>> points, Span<const Mat3d> covariances,
                                       const SensorModel* sensor, const FitOptions& o, const CeresFitOptions& c,
                                       CeresFitReport* report) {
  if (report) report->solves.clear();
  FitResult<double> out;
  FitWorkspace<double> ws;
  PlaneEstimate<double> plane;
  int skipped = 0;
  if (!ceres_inputs_ok<P>(points, covariances, sensor, o, c, out) ||
      !ceres_gather<P>(points, covariances, sensor, o, ws, plane, skipped, out)) {
    return out;
  }
  std::vector<ceres::Solver::Summary> local;
  std::vector<ceres::Solver::Summary>& solves = report ? report->solves : local;
  return ceres_fit_gathered<6>(ws, plane, o, c, skipped, solves);  // ceres_options_ok admits only the normal line
}

}  // namespace detail

template <typename P>
FitResult<double> fit_patch_ceres(Span<const Vec3<P>> points, Span<const Mat3d> covariances, const FitOptions& options,
                                  const CeresFitOptions& ceres_options, CeresFitReport* report) {
  return detail::fit_patch_ceres_impl<P>(points, covariances, nullptr, options, ceres_options, report);
}

template <typename P>
FitResult<double> fit_patch_ceres(Span<const Vec3<P>> points, const SensorModel& sensor, const FitOptions& options,
                                  const CeresFitOptions& ceres_options, CeresFitReport* report) {
  return detail::fit_patch_ceres_impl<P>(points, Span<const Mat3d>(), &sensor, options, ceres_options, report);
}

}  // namespace cpatch
