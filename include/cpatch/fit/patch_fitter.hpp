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
///    on the normal line through the centroid;
/// 5. automatic type: the scale-aware rule, then a refit in the reduced form;
///    with CentreMode::kFree, the apex then released in 3D (release_centre);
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

  /// Grows the buffers for fits of up to `max_points` points, so that no
  /// fit of that size allocates (a fit grows them on demand otherwise).
  void reserve(int max_points) {
    points.reserve(std::max(max_points, 1));
    scratch.reserve(max_points);
  }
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

template <typename S>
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
  return fit_gathered<S>(ws, plane, o, skipped);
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
/// `local_current`: ws.scratch already holds the points' in-plane
/// coordinates in `state`'s frame (the flip toward the viewpoint then only
/// negates y, exactly).
template <typename S>
FitResult<S> finish_patch(FitWorkspace<S>& ws, ModelState<S> state, Eigen::Matrix<S, 8, 8> cov, SurfaceType type,
                          const Vec3<S>& viewpoint, const FitOptions& o, LmTermination termination, S initial_cost,
                          S final_cost, int iterations, int skipped, int parameters, bool local_current = false) {
  const int n = ws.points.size;
  const bool flip = state.rotation.col(2).dot(viewpoint - state.apex) < S(0);
  if (flip) change_frame<S>(state, cov, Vec3<S>(S(1), S(-1), S(-1)).asDiagonal(), -Mat2<S>::Identity());
  if (!local_current) {
    local_coordinates(ws.points, state, ws.scratch);
  } else if (flip) {
    ws.scratch.yl.head(n) = -ws.scratch.yl.head(n);
  }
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

/// A solved model before its last steps (finish_patch).
template <typename S>
struct SolvedModel {
  ModelState<S> state;
  SurfaceType type = SurfaceType::kEllipticParaboloid;
  Eigen::Matrix<S, 8, 8> cov = Eigen::Matrix<S, 8, 8>::Zero();
  LmTermination termination = LmTermination::kMaxIterations;
  S initial_cost = S(0), final_cost = S(0);
  int iterations = 0;
  int parameters = 0;  ///< free parameters of the last solve
  /// Whether the workspace's scratch holds the points' in-plane coordinates
  /// in `state`'s frame (computed for the type decision or the apex check,
  /// and still valid: each costs a pass over the points).
  bool local_current = false;
};

template <typename S>
int free_parameters(const SurfaceModel<S>& model) {
  int n = 0;
  for (const bool f : model.free) n += f ? 1 : 0;
  return n;
}

/// The automatic label of a general paraboloid from its curvature signs
/// (compared directly: kx * ky underflows for tiny float curvatures).
template <typename S>
SurfaceType paraboloid_label(SurfaceType type, const ModelState<S>& s) {
  if (type != SurfaceType::kEllipticParaboloid && type != SurfaceType::kHyperbolicParaboloid) return type;
  return (s.k.x() > S(0)) != (s.k.y() > S(0)) ? SurfaceType::kHyperbolicParaboloid : SurfaceType::kEllipticParaboloid;
}

/// One LM solve of a fit in progress, from m.state on `model`, its
/// iterations counted in m; false with `failed` set when the cost is not
/// finite (`where` says which solve) or the curvature ran to the limit.
template <typename S, int P>
bool solve_stage(FitWorkspace<S>& ws, const SurfaceModel<S>& model, const Vec3<S>& n0, const FitOptions& o, S radius,
                 int budget, const char* where, int skipped, SolvedModel<S>& m, NormalEquations<S, P>& ne,
                 LmSummary<S>& summary, FitResult<S>& failed) {
  const int n = ws.points.size;
  if (!solve_model<S, P>(ws, model, n0, o, radius, budget, m.state, ne, summary, m.cov)) {
    failed = failure<S>(FitStatus::kNumericalFailure, std::string("the weighted cost is not finite ") + where, n,
                        skipped);
    return false;
  }
  m.iterations += summary.iterations;
  if (ran_toward_curvature_limit(m.state, radius, o)) {
    failed = curvature_runaway(m.state, radius, o, n, skipped, m.iterations);
    return false;
  }
  return true;
}

/// The well-posed fit, apex on the normal line through the centroid: LM,
/// the automatic type decision and the reduced refit. False with `failed`
/// set when the points do not determine the patch.
template <typename S>
bool solve_on_normal_line(FitWorkspace<S>& ws, const PlaneEstimate<S>& plane, const FitOptions& o, int skipped,
                          SolvedModel<S>& m, FitResult<S>& failed) {
  const int n = ws.points.size;
  const Vec3<S> n0 = plane.normal();
  const bool automatic = !o.surface_type.has_value();
  SurfaceType type = o.surface_type.value_or(SurfaceType::kEllipticParaboloid);
  SurfaceModel<S> model = surface_model<S>(type, CentreMode::kOnNormalLine);
  m.state = quadric_initial_state(ws.points, plane, model);
  local_coordinates(ws.points, m.state, ws.scratch);
  S radius = std::max(span_radius(ws.scratch, n), S(1e-6));

  NormalEquations<S, 6> ne;
  LmSummary<S> summary;
  if (!solve_stage<S, 6>(ws, model, n0, o, radius, o.max_iterations, "at the initial patch", skipped, m, ne, summary,
                         failed)) {
    return false;
  }
  m.initial_cost = summary.initial_cost;
  swap_to_canonical(m.state, m.cov);

  if (automatic) {
    local_coordinates(ws.points, m.state, ws.scratch);
    radius = std::max(span_radius(ws.scratch, n), S(1e-6));
    const Vec2<S> sigma =
        curvature_sigmas(o.compute_covariance, m.cov(kCovKx, kCovKx), m.cov(kCovKy, kCovKy), ne.cost, n, 6);
    type = decide_surface_type(m.state.k.x(), m.state.k.y(), radius, S(o.type_tolerance), sigma,
                               S(o.type_significance));
    m.local_current = true;
    if (type != SurfaceType::kEllipticParaboloid && type != SurfaceType::kHyperbolicParaboloid) {
      // Refit in the reduced form from the projected curvatures.
      m.local_current = false;
      model = surface_model<S>(type, CentreMode::kOnNormalLine);
      const S kx = m.state.k.x(), ky = m.state.k.y();
      m.state.k = type == SurfaceType::kPlane ? Vec3<S>::Zero()
                  : type == SurfaceType::kCircularParaboloid ? Vec3<S>(S(0.5) * (kx + ky), S(0.5) * (kx + ky), S(0))
                                                             : Vec3<S>(S(0), ky, S(0));
      const int budget = std::max(1, o.max_iterations - m.iterations);
      if (!solve_stage<S, 6>(ws, model, n0, o, radius, budget, "in the reduced refit", skipped, m, ne, summary, failed)) {
        return false;
      }
    }
  }
  if (!curvatures_fit_type(type, m.state.k.x(), m.state.k.y())) {
    failed = failure<S>(FitStatus::kDegenerate,
                        std::string("the points do not fit the forced type ") + to_string(type) + ": kx = " +
                            std::to_string(m.state.k.x()) + ", ky = " + std::to_string(m.state.k.y()) + " 1/m",
                        n, skipped);
    return false;
  }
  m.type = automatic ? paraboloid_label(type, m.state) : type;
  m.termination = summary.termination;
  m.final_cost = summary.final_cost;
  m.parameters = free_parameters(model);
  return true;
}

/// CentreMode::kFree: the apex released in 3D, starting from the
/// normal-line solution of the decided type, on the geometric residual.
/// - Released from the start, the 8-parameter problem is nearly singular
///   for a small noisy patch (an apex sliding over the surface, the normal
///   following its slope, barely changes the cost): LM crawled to
///   max_iterations in three fits of four, and the type decision on the
///   inflated curvature variances turned curved patches into planes.
/// - The algebraic residual's weights depend on the frame's tilt, and with
///   the apex free its minimum slides the apex away over the surface: on
///   the reference neighbourhoods (50 points, Kinect noise) the median apex
///   error was 23 mm on a 4 cm patch, against 3.9 mm geometric, as on the
///   normal line.
/// An apex that still ends outside the points' footprint describes none of
/// them (a patch is bounded about its apex): the fit is then degenerate.
template <typename S>
bool release_centre(FitWorkspace<S>& ws, const PlaneEstimate<S>& plane, const FitOptions& o, int skipped,
                    SolvedModel<S>& m, FitResult<S>& failed) {
  const int n = ws.points.size;
  const SurfaceModel<S> model = surface_model<S>(m.type, CentreMode::kFree);
  if (!m.local_current) local_coordinates(ws.points, m.state, ws.scratch);
  const S radius = std::max(span_radius(ws.scratch, n), S(1e-6));
  NormalEquations<S, 8> ne;
  LmSummary<S> summary;
  const int budget = std::max(1, o.max_iterations - m.iterations);
  FitOptions geometric = o;
  geometric.residual = ResidualKind::kGeometric;
  if (!solve_stage<S, 8>(ws, model, plane.normal(), geometric, radius, budget, "with the centre released", skipped, m,
                         ne, summary, failed)) {
    return false;
  }
  swap_to_canonical(m.state, m.cov);
  // The apex against the points' footprint in the patch plane: their
  // centroid's offset from it, and their span_radius about that centroid
  // (span_radius about the apex, less the offset: <r^2> = <r_c^2> + offset^2).
  local_coordinates(ws.points, m.state, ws.scratch);
  m.local_current = true;
  const S mx = ws.scratch.xl.head(n).mean(), my = ws.scratch.yl.head(n).mean();
  const S offset = std::sqrt(mx * mx + my * my), about_apex = span_radius(ws.scratch, n);
  const S spread = std::sqrt(std::max(S(0), about_apex * about_apex - S(2) * offset * offset));
  if (!(offset <= spread)) {
    char text[256];
    std::snprintf(text, sizeof text,
                  "the free apex left the points: %.3g mm from their centroid, beyond the %.3g mm they span; a "
                  "patch is bounded about its apex, so this one would describe none of them (CentreMode::kOnNormalLine "
                  "keeps the apex among them)",
                  1000.0 * double(offset), 1000.0 * double(spread));
    failed = failure<S>(FitStatus::kDegenerate, text, n, skipped);
    failed.iterations = m.iterations;
    return false;
  }
  // An automatic general paraboloid takes the label its signs give; a
  // forced or reduced type must still hold.
  const bool general = !o.surface_type.has_value() &&
                       (m.type == SurfaceType::kEllipticParaboloid || m.type == SurfaceType::kHyperbolicParaboloid);
  if (general) {
    m.type = paraboloid_label(m.type, m.state);
  } else if (!curvatures_fit_type(m.type, m.state.k.x(), m.state.k.y())) {
    failed = failure<S>(FitStatus::kDegenerate,
                        std::string("with the centre released, the points do not fit the type ") + to_string(m.type) +
                            ": kx = " + std::to_string(m.state.k.x()) + ", ky = " + std::to_string(m.state.k.y()) +
                            " 1/m",
                        n, skipped);
    failed.iterations = m.iterations;
    return false;
  }
  m.termination = summary.termination;
  m.final_cost = summary.final_cost;
  m.parameters = free_parameters(model);
  return true;
}

template <typename S>
FitResult<S> fit_gathered(FitWorkspace<S>& ws, const PlaneEstimate<S>& plane, const FitOptions& o, int skipped) {
  SolvedModel<S> m;
  FitResult<S> failed;
  if (!solve_on_normal_line(ws, plane, o, skipped, m, failed)) return failed;
  if (o.centre == CentreMode::kFree && !release_centre(ws, plane, o, skipped, m, failed)) return failed;
  const Vec3<S> viewpoint = o.viewpoint.cast<S>() - ws.points.origin;
  return finish_patch<S>(ws, m.state, m.cov, m.type, viewpoint, o, m.termination, m.initial_cost, m.final_cost,
                         m.iterations, skipped, m.parameters, m.local_current);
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
