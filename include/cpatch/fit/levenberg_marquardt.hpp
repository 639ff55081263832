#pragma once
/// \file
/// A fixed-size Levenberg-Marquardt loop over a problem that supplies its
/// own normal equations (so the problem can accumulate them without storing
/// a Jacobian, and nothing here allocates).
///
/// Problem concept:
/// ```
/// struct Problem {
///   using Scalar = ...;  using State = ...;  static constexpr int kParams = P;
///   // Cost and normal equations at a state; false if not finite.
///   bool evaluate(const State&, NormalEquations<Scalar, P>&);
///   // The cost alone (to verify a final step cheaply); false if not finite.
///   bool evaluate_cost(const State&, Scalar& cost);
///   // The state moved by a parameter step.
///   State retract(const State&, const Eigen::Matrix<Scalar, P, 1>& step) const;
///   // Whether a state lies where the model means something.
///   bool admissible(const State&) const;
///   // Which parameters move, and the scale each step is compared with.
///   const std::array<bool, P>& free() const;
///   Eigen::Matrix<Scalar, P, 1> step_scale() const;
/// };
/// ```
/// Damping is Marquardt's: (J^T J + lambda diag(J^T J)) step = -J^T r. A
/// step is accepted when it lowers the cost and stays admissible (a step
/// out of the admissible region is rejected like one that raises the
/// cost, so the damping pulls it back); lambda shrinks by `factor` on
/// success and grows on failure. It stops when the relative cost decrease,
/// actual or predicted by the Gauss-Newton model, falls below the function
/// tolerance, when every step is below the parameter tolerance relative to
/// the problem's scale, or when the cost vanishes. A step after which the
/// next predicted decrease, extrapolated from the last two, would be far
/// below the tolerance is verified with the cost alone and ends the loop;
/// the normal equations returned are then those one (negligible) step
/// before the returned state, with the returned state's cost.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "cpatch/fit/residual_evaluation.hpp"
#include "cpatch/fit/small_cholesky.hpp"

namespace cpatch {

struct LmSettings {
  int max_iterations = 50;
  double initial_lambda = 1e-3;
  double lambda_factor = 10.0;
  double function_tolerance = 1e-6;
  double parameter_tolerance = 1e-10;
};

enum class LmTermination {
  kFunctionTolerance,   ///< relative cost decrease below tolerance
  kParameterTolerance,  ///< every step below tolerance relative to its scale
  kZeroCost,            ///< the residuals vanished (noise-free data)
  kNoProgress,          ///< no damping lowers the cost: a minimum to working precision
  kMaxIterations,
};

template <typename S>
struct LmSummary {
  LmTermination termination = LmTermination::kMaxIterations;
  int iterations = 0;
  S initial_cost = S(0);
  S final_cost = S(0);
};

namespace detail {

/// Solves the damped system on the free parameters; returns false when it is
/// singular even with damping. Masked parameters get a zero step.
template <typename S, int P>
bool damped_step(const NormalEquations<S, P>& ne, const std::array<bool, static_cast<std::size_t>(P)>& free, S lambda,
                 Eigen::Matrix<S, P, 1>& step) {
  // A parameter moves when it is free and the data say something about it
  // this iteration; the others get a unit row and a zero step.
  std::array<bool, static_cast<std::size_t>(P)> moves;
  for (int j = 0; j < P; ++j) moves[j] = free[j] && ne.jtj(j, j) > S(0);
  // The damped matrix's lower triangle, all the factorisation reads (built
  // entry by entry: a whole-matrix copy compiles to a string move that
  // costs more than these loads).
  Eigen::Matrix<S, P, P> A;
  for (int j = 0; j < P; ++j) {
    A(j, j) = moves[j] ? ne.jtj(j, j) * (S(1) + lambda) : S(1);
    for (int i = j + 1; i < P; ++i) A(i, j) = moves[i] && moves[j] ? ne.jtj(i, j) : S(0);
    step[j] = moves[j] ? -ne.jtr[j] : S(0);
  }
  // J^T J is positive semidefinite and the damping makes it definite on the
  // moving parameters, so a factorisation without pivoting suffices.
  SmallCholesky<S, P> chol;
  if (!chol.compute(A)) return false;
  chol.solve_in_place(step);
  return step.allFinite();
}

}  // namespace detail

/// Runs LM from `state`, whose normal equations `ne` the caller has already
/// evaluated; on return both hold the best state found.
template <typename Problem>
LmSummary<typename Problem::Scalar> levenberg_marquardt(
    Problem& problem, typename Problem::State& state,
    NormalEquations<typename Problem::Scalar, Problem::kParams>& ne, const LmSettings& settings) {
  using S = typename Problem::Scalar;
  constexpr int P = Problem::kParams;
  LmSummary<S> summary;
  summary.initial_cost = summary.final_cost = ne.cost;
  const auto& free = problem.free();
  const Eigen::Matrix<S, P, 1> scale = problem.step_scale();
  const S tiny_cost = S(1e3) * std::numeric_limits<S>::min();
  if (ne.cost <= tiny_cost) {
    summary.termination = LmTermination::kZeroCost;
    return summary;
  }
  S lambda = S(settings.initial_lambda);
  // Tolerances below what the scalar can resolve would only burn iterations.
  const S eps = std::numeric_limits<S>::epsilon();
  const S ftol = std::max(S(settings.function_tolerance), S(100) * eps);
  const S xtol = std::max(S(settings.parameter_tolerance), S(10) * eps);
  NormalEquations<S, P> trial_ne;
  S previous_predicted = S(0);  // predicted decrease of the last accepted step (0: none yet)
  Eigen::Matrix<S, P, 1> step;
  for (int it = 1; it <= settings.max_iterations; ++it) {
    summary.iterations = it;
    if (!detail::damped_step(ne, free, lambda, step)) {
      lambda *= S(settings.lambda_factor);
      if (lambda > S(1e16)) {
        summary.termination = LmTermination::kNoProgress;
        return summary;
      }
      continue;
    }
    const bool small_step = ((step.array().abs() - xtol * scale.array()) <= S(0)).all();
    // The Gauss-Newton model's predicted decrease. Once it is below the
    // function tolerance the step cannot matter (for a chi-square cost it is
    // a fraction of a standard deviation in every parameter), so stop
    // without spending an evaluation on verifying it.
    const S predicted = -step.dot(ne.jtr) - S(0.5) * step.dot(ne.jtj * step);
    if (predicted <= ftol * ne.cost && lambda <= S(1e-2)) {
      summary.termination = LmTermination::kFunctionTolerance;
      return summary;
    }
    typename Problem::State trial = problem.retract(state, step);
    // Near the minimum the predicted decreases shrink by a steady factor
    // from step to step. When the one after this step, extrapolated with
    // that factor, is far below the function tolerance, this step is the
    // last: verify it with the cost alone (no Jacobian) and stop. The normal
    // equations then stay those of the previous state, one step of
    // negligible size (predicted decrease < sqrt(ftol / 10) of the cost)
    // away.
    if (previous_predicted > S(0) && lambda <= S(1e-2) &&
        predicted * predicted <= S(0.1) * ftol * ne.cost * previous_predicted) {
      S trial_cost = S(0);
      if (problem.admissible(trial) && problem.evaluate_cost(trial, trial_cost) && trial_cost < ne.cost &&
          ne.cost - trial_cost >= S(0.5) * predicted) {
        state = trial;
        ne.cost = summary.final_cost = trial_cost;
        summary.termination = trial_cost <= tiny_cost ? LmTermination::kZeroCost : LmTermination::kFunctionTolerance;
        return summary;
      }
      // The model did not predict the step well: evaluate it fully below.
    }
    const bool ok = problem.admissible(trial) && problem.evaluate(trial, trial_ne);
    if (ok && trial_ne.cost < ne.cost) {
      const S decrease = (ne.cost - trial_ne.cost) / ne.cost;
      state = trial;
      ne = trial_ne;
      summary.final_cost = ne.cost;
      previous_predicted = predicted;
      lambda = std::max(lambda / S(settings.lambda_factor), S(1e-12));
      if (ne.cost <= tiny_cost) {
        summary.termination = LmTermination::kZeroCost;
        return summary;
      }
      if (small_step) {
        summary.termination = LmTermination::kParameterTolerance;
        return summary;
      }
      if (decrease <= ftol) {
        summary.termination = LmTermination::kFunctionTolerance;
        return summary;
      }
    } else {
      if (small_step) {  // the step no longer changes anything that matters
        summary.termination = LmTermination::kParameterTolerance;
        return summary;
      }
      previous_predicted = S(0);
      lambda *= S(settings.lambda_factor);
      if (lambda > S(1e16)) {
        summary.termination = LmTermination::kNoProgress;
        return summary;
      }
    }
  }
  summary.termination = LmTermination::kMaxIterations;
  return summary;
}

}  // namespace cpatch
