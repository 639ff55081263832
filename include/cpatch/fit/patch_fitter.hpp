#pragma once
/// \file
/// Fits a bounded curved patch to a neighbourhood of points (the paper's
/// Step 7; the algorithm of patch_algorithms.md section 2):
///
/// 1. drop non-finite points (and points with unusable covariances),
///    subsample to FitOptions::max_points with a fixed stride;
/// 2. weighted plane: centroid and smallest-eigenvalue normal, toward the viewpoint;
/// 3. closed-form start from a weighted height-field quadric (quadric_initialisation.hpp);
/// 4. weighted Levenberg-Marquardt with the exact analytic Jacobian, the apex
///    on the normal line through the centroid (or free);
/// 5. automatic type: the scale-aware rule, then a refit in the reduced form;
/// 6. canonical frame (|kx| <= |ky|), normal toward the viewpoint, boundary
///    from moments, parameter covariance.
///
/// Thread safety: the functions are reentrant; a FitWorkspace must not be
/// shared between threads (use one per thread, or the overloads without a
/// workspace, which use a thread_local one). Once a workspace has seen the
/// largest point count, fitting allocates nothing (unless a fit fails and
/// writes its message).
///
/// Determinism: the result depends only on the inputs and options.

#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>

#include <Eigen/Geometry>

#include "cpatch/core/patch.hpp"
#include "cpatch/core/span.hpp"
#include "cpatch/fit/boundary_fit.hpp"
#include "cpatch/fit/fit_options.hpp"
#include "cpatch/fit/fit_result.hpp"
#include "cpatch/fit/geometric_residual.hpp"
#include "cpatch/fit/levenberg_marquardt.hpp"
#include "cpatch/fit/plane_fit.hpp"
#include "cpatch/fit/point_set.hpp"
#include "cpatch/fit/quadric_initialisation.hpp"
#include "cpatch/fit/residual_evaluation.hpp"
#include "cpatch/fit/small_cholesky.hpp"
#include "cpatch/fit/surface_model.hpp"
#include "cpatch/fit/surface_type_decision.hpp"

namespace cpatch {

/// Reusable buffers of the fit. Not thread-safe; cheap to keep one per thread.
template <typename S>
struct FitWorkspace {
  PointSet<S> points;
  ResidualScratch<S> scratch;
};

namespace detail {

/// |k| allowed for a patch of `radius` at `ratio` = |k| r. Without a finite
/// radius there is no scale (coordinates overflowed): no limit, and later
/// stages report the overflow.
template <typename S>
S curvature_limit(S radius, double ratio) {
  return std::isfinite(radius) ? S(ratio) / radius : std::numeric_limits<S>::infinity();
}

template <typename S>
bool curvatures_within(const ModelState<S>& s, S limit) {
  return std::abs(s.k.x()) <= limit && std::abs(s.k.y()) <= limit;
}

/// The paraboloid fit as a problem for levenberg_marquardt().
template <typename S, int P>
class ParaboloidProblem {
 public:
  using Scalar = S;
  using State = ModelState<S>;
  static constexpr int kParams = P;

  ParaboloidProblem(const PointSet<S>& set, const SurfaceModel<S>& model, const Vec3<S>& n0, const FitOptions& o,
                    ResidualScratch<S>& scratch, S radius)
      : set_(set), model_(model), n0_(n0), options_(o), scratch_(scratch), radius_(radius) {
    for (int j = 0; j < P; ++j) free_[j] = model.free[j];
  }

  bool evaluate(const State& s, NormalEquations<S, P>& ne) {
    if (options_.residual == ResidualKind::kGeometric) {
      return evaluate_geometric<S, P>(set_, model_, s, n0_, options_.robust_loss, S(options_.robust_scale), ne,
                                      jacobian_out);
    }
    return evaluate_algebraic<S, P>(set_, model_, s, n0_, options_.robust_loss, S(options_.robust_scale), ne,
                                    jacobian_out, level_);
  }

  /// The cost alone at `s` (what evaluate() would put in ne.cost).
  bool evaluate_cost(const State& s, S& cost) {
    if (options_.residual == ResidualKind::kGeometric) {
      NormalEquations<S, P> ne;
      const bool ok = evaluate_geometric<S, P>(set_, model_, s, n0_, options_.robust_loss, S(options_.robust_scale),
                                               ne, nullptr);
      cost = ne.cost;
      return ok;
    }
    return evaluate_algebraic_cost<S>(set_, model_, s, options_.robust_loss, S(options_.robust_scale), cost, level_);
  }

  State retract(const State& s, const Eigen::Matrix<S, P, 1>& step) const {
    State out = s;
    out.k += model_.curvature_map * step.template head<2>();
    out.rotation = s.rotation * so3_exp(Vec3<S>(step.template segment<3>(2)));
    if constexpr (P == 6) {
      out.apex += step[5] * n0_;
    } else {
      out.apex += s.rotation * step.template tail<3>();
    }
    return out;
  }

  const std::array<bool, P>& free() const { return free_; }

  /// Both curvatures within FitOptions::max_curvature_ratio over the patch
  /// radius (NaN curvatures are not admissible).
  bool admissible(const State& s) const { return curvatures_within(s, curvature_limit_); }

  /// Curvatures are compared with 1/r, rotations with 1 rad, the apex with r.
  Eigen::Matrix<S, P, 1> step_scale() const {
    Eigen::Matrix<S, P, 1> s = Eigen::Matrix<S, P, 1>::Ones();
    s.template head<2>().setConstant(S(1) / radius_);
    s.template tail<P - 5>().setConstant(radius_);
    return s;
  }

  /// (J^T J)^-1 on the free parameters, mapped to the 8-entry layout of
  /// FitResult::covariance (CovarianceIndex).
  Eigen::Matrix<S, 8, 8> covariance(const State& s, const NormalEquations<S, P>& ne) const {
    // Fixed parameters get a unit row for the inversion and zero covariance.
    Eigen::Matrix<S, P, P> A;
    for (int j = 0; j < P; ++j) {
      for (int i = j; i < P; ++i) A(i, j) = free_[i] && free_[j] ? ne.jtj(i, j) : S(i == j);
    }
    detail::SmallCholesky<S, P> chol;
    Eigen::Matrix<S, P, P> C = Eigen::Matrix<S, P, P>::Zero();
    if (chol.compute(A)) {
      C = chol.inverse();
      for (int j = 0; j < P; ++j) {
        if (free_[j]) continue;
        C.row(j).setZero();
        C.col(j).setZero();
      }
    }
    // The map to the 8-entry layout is block diagonal: the curvature map K
    // on (a, b), the identity on the rotation, and on the centre the normal
    // line's direction in the patch frame (6 parameters) or the identity (8).
    constexpr int kC = P - 5;  // centre parameters
    const Mat2<S> K = model_.curvature_map.template topRows<2>();
    Eigen::Matrix<S, 3, kC> N;
    if constexpr (P == 6) {
      N = s.rotation.transpose() * n0_;
    } else {
      N.setIdentity();
    }
    // One declaration each: the blocks have different types.
    const auto C00 = C.template block<2, 2>(0, 0);
    const auto C01 = C.template block<2, 3>(0, 2);
    const auto C02 = C.template block<2, kC>(0, 5);
    const auto C11 = C.template block<3, 3>(2, 2);
    const auto C12 = C.template block<3, kC>(2, 5);
    const auto C22 = C.template block<kC, kC>(5, 5);
    Eigen::Matrix<S, 8, 8> out;
    out.template block<2, 2>(0, 0) = K.lazyProduct(C00).lazyProduct(K.transpose());
    out.template block<2, 3>(0, 2) = K.lazyProduct(C01);
    out.template block<2, 3>(0, 5) = K.lazyProduct(C02).lazyProduct(N.transpose());
    out.template block<3, 3>(2, 2) = C11;
    out.template block<3, 3>(2, 5) = C12.lazyProduct(N.transpose());
    out.template block<3, 3>(5, 5) = N.lazyProduct(C22).lazyProduct(N.transpose());
    out.template block<3, 2>(2, 0) = out.template block<2, 3>(0, 2).transpose();
    out.template block<3, 2>(5, 0) = out.template block<2, 3>(0, 5).transpose();
    out.template block<3, 3>(5, 2) = out.template block<3, 3>(2, 5).transpose();
    return out;
  }

 private:
  const PointSet<S>& set_;
  SurfaceModel<S> model_;
  Vec3<S> n0_;
  const FitOptions& options_;
  ResidualScratch<S>& scratch_;
  S radius_;
  std::array<bool, P> free_{};
  SimdLevel level_ = simd_level();  // read once: every evaluation of one solve runs the same kernel
  S curvature_limit_ = curvature_limit(radius_, options_.max_curvature_ratio);

 public:
  /// When set, evaluate() also stores the weighted Jacobian rows (tests).
  Eigen::Matrix<S, Eigen::Dynamic, 8>* jacobian_out = nullptr;
};

/// Re-expresses the state (and the covariance) in the frame R' = R M, where
/// the curvature pair changes by `kmap` (a permutation for the canonical
/// swap, -I for the half-turn flip).
template <typename S>
void change_frame(ModelState<S>& s, Eigen::Matrix<S, 8, 8>& cov, const Mat3<S>& M, const Mat2<S>& kmap) {
  s.rotation = s.rotation * M;
  const Vec3<S> k = s.k;
  s.k.template head<2>() = kmap * k.template head<2>();
  s.k.z() = kmap(0, 0) + kmap(0, 1) < S(0) ? -k.z() : k.z();  // kz flips with the frame, never swaps
  // cov <- Q cov Q^T for the block-diagonal Q = diag(kmap, M^T, M^T), block by block.
  const int start[3] = {0, 2, 5};
  Eigen::Matrix<S, 8, 8> out;
  for (int bi = 0; bi < 3; ++bi) {
    for (int bj = 0; bj < 3; ++bj) {
      for (int i = 0; i < (bi == 0 ? 2 : 3); ++i) {
        for (int j = 0; j < (bj == 0 ? 2 : 3); ++j) {
          S sum = S(0);
          for (int k = 0; k < (bi == 0 ? 2 : 3); ++k) {
            const S qik = bi == 0 ? kmap(i, k) : M(k, i);
            for (int l = 0; l < (bj == 0 ? 2 : 3); ++l) {
              const S qjl = bj == 0 ? kmap(j, l) : M(l, j);
              sum += qik * cov(start[bi] + k, start[bj] + l) * qjl;
            }
          }
          out(start[bi] + i, start[bj] + j) = sum;
        }
      }
    }
  }
  cov = out;
}

/// The frame turned +90 degrees about z (x' = y, y' = -x): curvatures swap.
template <typename S>
void swap_axes(ModelState<S>& s, Eigen::Matrix<S, 8, 8>& cov) {
  Mat3<S> M;
  M << S(0), S(-1), S(0), S(1), S(0), S(0), S(0), S(0), S(1);
  Mat2<S> kmap;
  kmap << S(0), S(1), S(1), S(0);
  change_frame(s, cov, M, kmap);
}

template <typename S>
void swap_to_canonical(ModelState<S>& s, Eigen::Matrix<S, 8, 8>& cov) {
  if (std::abs(s.k.x()) > std::abs(s.k.y())) swap_axes(s, cov);
}

/// The patch radius the points span: sqrt(2 <x^2 + y^2>) in the patch frame
/// (the radius of a uniformly covered disk).
template <typename S>
S span_radius(const ResidualScratch<S>& w, int n) {
  return std::sqrt(S(2) * (w.xl.head(n).square() + w.yl.head(n).square()).mean());
}

template <typename S>
FitResult<S> failure(FitStatus status, std::string message, int used, int skipped) {
  FitResult<S> r;
  r.status = status;
  r.message = std::move(message);
  r.points_used = used;
  r.points_skipped = skipped;
  return r;
}

/// Whether fitted curvatures respect a forced type's invariant.
template <typename S>
bool curvatures_fit_type(SurfaceType type, S kx, S ky) {
  // Signs compared directly: kx * ky underflows to 0 for tiny float curvatures.
  const bool curved = kx != S(0) && ky != S(0) && std::isfinite(kx) && std::isfinite(ky);
  switch (type) {
    case SurfaceType::kPlane: return true;
    case SurfaceType::kEllipticParaboloid: return curved && (kx > S(0)) == (ky > S(0));
    case SurfaceType::kHyperbolicParaboloid: return curved && (kx > S(0)) != (ky > S(0));
    default: return ky != S(0) && std::isfinite(ky);
  }
}

/// Whether LM ended toward the curvature limit (half of it or more; no
/// patch that validation could accept comes near): the cost then falls
/// toward a needle and the points do not determine a curved patch.
template <typename S>
bool ran_toward_curvature_limit(const ModelState<S>& s, S radius, const FitOptions& o) {
  return !curvatures_within(s, curvature_limit(radius, 0.5 * o.max_curvature_ratio));
}

template <typename S>
FitResult<S> curvature_runaway(const ModelState<S>& s, S radius, const FitOptions& o, int used, int skipped,
                               int iterations) {
  const double kr = double(std::max(std::abs(s.k.x()), std::abs(s.k.y())) * radius);
  char text[256];
  std::snprintf(text, sizeof text,
                "the curvature runs to the limit: |k| r = %.3g for r = %.3g mm (FitOptions.max_curvature_ratio = "
                "%.3g); the points do not determine a curved patch (noise too large for its size?)",
                kr, 1000.0 * double(radius), o.max_curvature_ratio);
  FitResult<S> r = failure<S>(FitStatus::kDegenerate, text, used, skipped);
  r.iterations = iterations;
  return r;
}

template <typename S, int P>
FitResult<S> fit_gathered(FitWorkspace<S>& ws, const PlaneEstimate<S>& plane, const FitOptions& o, int skipped);

}  // namespace detail

/// Fits a patch to `points` (sensor frame) with per-point covariances
/// `covariances` (same length as `points`, or empty for isotropic unit
/// weights). P is the points' scalar, S the fit's.
template <typename S, typename P>
FitResult<S> fit_patch(Span<const Vec3<P>> points, Span<const Mat3<S>> covariances, const FitOptions& options,
                       FitWorkspace<S>& workspace);

/// Fits a patch with covariances from a range-sensor error model.
template <typename S, typename P>
FitResult<S> fit_patch(Span<const Vec3<P>> points, const SensorModel& sensor, const FitOptions& options,
                       FitWorkspace<S>& workspace);

namespace detail {

template <typename S, typename P>
FitResult<S> fit_patch_impl(Span<const Vec3<P>> points, Span<const Mat3<S>> covariances, const SensorModel* model,
                            const FitOptions& o, FitWorkspace<S>& ws) {
  std::string why;
  const int total = static_cast<int>(points.size());
  if (!o.validate(&why)) return failure<S>(FitStatus::kInvalidOptions, why, 0, total);
  if (!covariances.empty() && covariances.size() != points.size()) {
    return failure<S>(FitStatus::kInvalidOptions,
                      "covariances has " + std::to_string(covariances.size()) + " entries, expected one per point (" +
                          std::to_string(total) + ") or none",
                      0, total);
  }
  if (model && !validate(*model, &why)) return failure<S>(FitStatus::kInvalidOptions, why, 0, total);
  if (total == 0) return failure<S>(FitStatus::kTooFewPoints, "no points given", 0, 0);

  const GatherCounts counts = gather_points<S, P>(points, covariances, model, o.max_points, ws.points);
  const int used = ws.points.size;
  const int skipped = counts.non_finite + counts.subsampled_out;
  if (counts.finite == 0) {
    return failure<S>(FitStatus::kNonFiniteInput,
                      "all " + std::to_string(total) + " points have non-finite coordinates or unusable covariances", 0,
                      total);
  }
  if (used < o.min_points) {
    return failure<S>(FitStatus::kTooFewPoints,
                      std::to_string(used) + " usable points (" + std::to_string(counts.non_finite) +
                          " non-finite dropped), need at least min_points = " + std::to_string(o.min_points),
                      used, skipped);
  }
  PlaneEstimate<S> plane;
  const PlaneDegeneracy deg = fit_weighted_plane(ws.points, Vec3<S>(o.viewpoint.cast<S>()), S(o.min_spread_ratio), plane);
  if (deg != PlaneDegeneracy::kNone) {
    const Vec3<S> sd = plane.variances.cwiseSqrt();
    return failure<S>(FitStatus::kDegenerate,
                      std::string(deg == PlaneDegeneracy::kCoincident ? "points coincide" : "points are collinear") +
                          ": principal spreads " + std::to_string(sd[0]) + ", " + std::to_string(sd[1]) + ", " +
                          std::to_string(sd[2]) + " m (second/first must exceed min_spread_ratio = " +
                          std::to_string(o.min_spread_ratio) + ")",
                      used, skipped);
  }
  return o.centre == CentreMode::kOnNormalLine ? fit_gathered<S, 6>(ws, plane, o, skipped)
                                               : fit_gathered<S, 8>(ws, plane, o, skipped);
}

/// Runs LM for `model` from `state` (normal equations evaluated inside).
template <typename S, int P>
bool solve_model(FitWorkspace<S>& ws, const SurfaceModel<S>& model, const Vec3<S>& n0, const FitOptions& o, S radius,
                 int max_iterations, ModelState<S>& state, NormalEquations<S, P>& ne, LmSummary<S>& summary,
                 Eigen::Matrix<S, 8, 8>& cov) {
  ParaboloidProblem<S, P> problem(ws.points, model, n0, o, ws.scratch, radius);
  if (!problem.evaluate(state, ne)) return false;
  LmSettings settings{max_iterations, o.initial_lambda, o.lambda_factor, o.function_tolerance, o.parameter_tolerance};
  summary = levenberg_marquardt(problem, state, ne, settings);
  cov = o.compute_covariance ? problem.covariance(state, ne) : Eigen::Matrix<S, 8, 8>::Zero();
  return std::isfinite(ne.cost);
}

/// The last steps: normal toward the viewpoint, boundary from moments (with
/// the in-plane apex shift and spin it implies), the Patch value.
template <typename S>
FitResult<S> finish_patch(FitWorkspace<S>& ws, ModelState<S> state, Eigen::Matrix<S, 8, 8> cov, SurfaceType type,
                          const Vec3<S>& viewpoint, const FitOptions& o, LmTermination termination, S initial_cost,
                          S final_cost, int iterations, int skipped, int parameters) {
  const int n = ws.points.size;
  if (state.rotation.col(2).dot(viewpoint - state.apex) < S(0)) {
    change_frame<S>(state, cov, Vec3<S>(S(1), S(-1), S(-1)).asDiagonal(), -Mat2<S>::Identity());
  }
  local_coordinates(ws.points, state, ws.scratch.xl, ws.scratch.yl, ws.scratch.zl);
  FitResult<S> r;
  // The boundary throws too: second moments of finite points can overflow
  // (float coordinates near FLT_MAX), and a bound must have finite sizes.
  try {
    const BoundaryFit<S> b = fit_boundary(ws.scratch.xl, ws.scratch.yl, n, type, o.bound_type, S(o.bound_containment));
    state.apex += state.rotation * Vec3<S>(b.apex_shift.x(), b.apex_shift.y(), S(0));  // along invariant directions
    if (b.spin != S(0)) {
      change_frame<S>(state, cov, Eigen::AngleAxis<S>(b.spin, Vec3<S>::UnitZ()).toRotationMatrix(),
                      Mat2<S>::Identity());
    }
    r.patch = Patch<S>(Surface<S>::make(type, state.k.x(), state.k.y()), b.bound,
                       RigidTransform<S>{state.rotation, ws.points.origin + state.apex});
  } catch (const std::invalid_argument& e) {
    return failure<S>(FitStatus::kNumericalFailure, std::string("the fitted patch is invalid: ") + e.what(), n,
                      skipped);
  }
  r.status = termination == LmTermination::kMaxIterations ? FitStatus::kMaxIterations : FitStatus::kConverged;
  r.covariance = cov;
  r.iterations = iterations;
  r.initial_cost = initial_cost;
  r.final_cost = final_cost;
  r.points_used = n;
  r.points_skipped = skipped;
  r.parameters = parameters;
  return r;
}

template <typename S, int P>
FitResult<S> fit_gathered(FitWorkspace<S>& ws, const PlaneEstimate<S>& plane, const FitOptions& o, int skipped) {
  const int n = ws.points.size;
  const Vec3<S> n0 = plane.normal();
  const Vec3<S> viewpoint = o.viewpoint.cast<S>() - ws.points.origin;
  const bool automatic = !o.surface_type.has_value();
  SurfaceType type = o.surface_type.value_or(SurfaceType::kEllipticParaboloid);
  SurfaceModel<S> model = surface_model<S>(type, o.centre);
  ModelState<S> state = quadric_initial_state(ws.points, plane, model);
  local_coordinates(ws.points, state, ws.scratch.xl, ws.scratch.yl, ws.scratch.zl);
  S radius = std::max(span_radius(ws.scratch, n), S(1e-6));

  NormalEquations<S, P> ne;
  LmSummary<S> summary;
  Eigen::Matrix<S, 8, 8> cov;
  if (!solve_model<S, P>(ws, model, n0, o, radius, o.max_iterations, state, ne, summary, cov)) {
    return failure<S>(FitStatus::kNumericalFailure, "the weighted cost is not finite at the initial patch", n, skipped);
  }
  const S initial_cost = summary.initial_cost;
  int iterations = summary.iterations;
  if (ran_toward_curvature_limit(state, radius, o)) return curvature_runaway(state, radius, o, n, skipped, iterations);
  swap_to_canonical(state, cov);

  if (automatic) {
    local_coordinates(ws.points, state, ws.scratch.xl, ws.scratch.yl, ws.scratch.zl);
    radius = std::max(span_radius(ws.scratch, n), S(1e-6));
    Vec2<S> sigma = Vec2<S>::Zero();
    if (o.compute_covariance && n > 6) {
      // Scaled by the observed scatter (reduced chi-square), so that an
      // unknown or wrong covariance scale (no covariances given: unit
      // weights) does not decide the type.
      const S chi2 = ne.cost / S(n - 6);
      sigma = (chi2 * Vec2<S>(cov(kCovKx, kCovKx), cov(kCovKy, kCovKy))).cwiseMax(S(0)).cwiseSqrt();
    }
    type = decide_surface_type(state.k.x(), state.k.y(), radius, S(o.type_tolerance), sigma,
                               S(o.type_significance));
    if (type != SurfaceType::kEllipticParaboloid && type != SurfaceType::kHyperbolicParaboloid) {
      // Refit in the reduced form from the projected curvatures.
      model = surface_model<S>(type, o.centre);
      const S kx = state.k.x(), ky = state.k.y();
      state.k = type == SurfaceType::kPlane ? Vec3<S>::Zero()
                : type == SurfaceType::kCircularParaboloid ? Vec3<S>(S(0.5) * (kx + ky), S(0.5) * (kx + ky), S(0))
                                                           : Vec3<S>(S(0), ky, S(0));
      const int budget = std::max(1, o.max_iterations - iterations);
      if (!solve_model<S, P>(ws, model, n0, o, radius, budget, state, ne, summary, cov)) {
        return failure<S>(FitStatus::kNumericalFailure, "the weighted cost is not finite in the reduced refit", n,
                          skipped);
      }
      iterations += summary.iterations;
      if (ran_toward_curvature_limit(state, radius, o)) {
        return curvature_runaway(state, radius, o, n, skipped, iterations);
      }
    }
  }
  if (!curvatures_fit_type(type, state.k.x(), state.k.y())) {
    return failure<S>(FitStatus::kDegenerate,
                      std::string("the points do not fit the forced type ") + to_string(type) + ": kx = " +
                          std::to_string(state.k.x()) + ", ky = " + std::to_string(state.k.y()) + " 1/m",
                      n, skipped);
  }
  if (automatic && type == SurfaceType::kEllipticParaboloid && state.k.x() * state.k.y() < S(0)) {
    type = SurfaceType::kHyperbolicParaboloid;
  }
  int parameters = 0;
  for (int j = 0; j < P; ++j) parameters += model.free[j] ? 1 : 0;
  return finish_patch<S>(ws, state, cov, type, viewpoint, o, summary.termination, initial_cost, summary.final_cost,
                         iterations, skipped, parameters);
}

}  // namespace detail

template <typename S, typename P>
FitResult<S> fit_patch(Span<const Vec3<P>> points, Span<const Mat3<S>> covariances, const FitOptions& options,
                       FitWorkspace<S>& workspace) {
  return detail::fit_patch_impl<S, P>(points, covariances, nullptr, options, workspace);
}

template <typename S, typename P>
FitResult<S> fit_patch(Span<const Vec3<P>> points, const SensorModel& sensor, const FitOptions& options,
                       FitWorkspace<S>& workspace) {
  return detail::fit_patch_impl<S, P>(points, Span<const Mat3<S>>(), &sensor, options, workspace);
}

/// As above, with a thread_local workspace (allocates on a thread's first
/// fits only).
template <typename S, typename P>
FitResult<S> fit_patch(Span<const Vec3<P>> points, const SensorModel& sensor, const FitOptions& options = {}) {
  thread_local FitWorkspace<S> workspace;
  return fit_patch<S, P>(points, sensor, options, workspace);
}

}  // namespace cpatch
