// The fast kernel's analytic Jacobian (evaluate_algebraic with jacobian_out)
// against Ceres autodiff of weighted_algebraic_residual, point by point, for
// every surface model and both centre modes; the problem the Ceres backend
// builds against the kernel's cost, gradient and Jacobian; the TinySolver
// functor against the fast solver.
#include "cpatch/ceres/ceres_residual.hpp"

#include <ceres/crs_matrix.h>
#include <ceres/tiny_solver.h>
#include <ceres/tiny_solver_autodiff_function.h>
#include <gtest/gtest.h>

#include "cpatch/ceres/ceres_patch_fitter.hpp"
#include "support/synthetic_patch.hpp"
#include "support/test_helpers.hpp"

namespace cpatch {
namespace {

PointSet<double> kinect_points(int n, std::uint64_t seed) {
  const SensorModel kinect = DisparityRangeError::kinect();
  const auto s = testing::sample_patch(testing::reference_patch(), n, seed, &kinect);
  PointSet<double> set;
  gather_points<double, double>(Span<const Vec3d>(s.points), Span<const Mat3d>(s.covariances), nullptr, 256, set);
  return set;
}

/// A state away from the truth, as in tests/fit/jacobian_test.cpp; the
/// hyperbolic model gets curvatures of opposite signs.
ModelState<double> some_state(const SurfaceModel<double>& model) {
  ModelState<double> state;
  state.rotation = so3_exp(Vec3d(2.9, 0.3, -0.2));
  state.apex = Vec3d(0.004, -0.003, 0.002);
  const double a = model.type == SurfaceType::kHyperbolicParaboloid ? -7.0 : 7.0;
  state.k = model.curvature_map * Vec2<double>(a, 18.0);
  return state;
}

/// Ceres's Jacobian of one point in the full tangent (a, b, dx, dy, dz, centre...).
template <int P>
Eigen::Matrix<double, 1, P> autodiff_row(const PointSet<double>& set, int i, const SurfaceModel<double>& model,
                                         const ModelState<double>& state, CentreMode mode, const Vec3d& n0,
                                         double& residual) {
  const Vec2<double> ab = detail::curvature_parameters(model, state.k);
  double pose[7];
  pose_block_from_state(state.rotation, state.apex, pose);
  std::unique_ptr<ceres::CostFunction> cost(
      AlgebraicResidualFunctor::create(set.point(i), set.covariance(i), model.curvature_map));
  const double* blocks[2] = {ab.data(), pose};
  Eigen::Matrix<double, 1, 2> j_ab;
  Eigen::Matrix<double, 1, 7> j_pose;
  double* jacobians[2] = {j_ab.data(), j_pose.data()};
  EXPECT_TRUE(cost->Evaluate(blocks, &residual, jacobians));
  std::array<bool, 8> all{};
  all.fill(true);
  const Eigen::Matrix<double, 7, 6> plus = PatchPoseManifold(all, mode, n0).full_plus_jacobian(pose);
  Eigen::Matrix<double, 1, P> row;
  row << j_ab, (j_pose * plus).template leftCols<P - 2>();
  return row;
}

/// Largest |analytic - autodiff| over the column's largest |entry|, over all
/// columns and points.
template <int P>
double jacobian_mismatch(SurfaceType type, CentreMode mode) {
  const PointSet<double> set = kinect_points(40, 17);
  const SurfaceModel<double> model = surface_model<double>(type, mode);
  const ModelState<double> state = some_state(model);
  const Vec3d n0 = Vec3d(0.1, -0.2, -1.0).normalized();
  Eigen::Matrix<double, Eigen::Dynamic, 8> jac;
  NormalEquations<double, P> ne;
  EXPECT_TRUE((evaluate_algebraic<double, P>(set, model, state, n0, RobustLoss::kNone, 1.0, ne, &jac)));
  Eigen::Matrix<double, Eigen::Dynamic, P> ad(set.size, P);
  double cost = 0;
  for (int i = 0; i < set.size; ++i) {
    double r = 0;
    ad.row(i) = autodiff_row<P>(set, i, model, state, mode, n0, r);
    cost += r * r;
  }
  EXPECT_NEAR(ne.cost, cost, 1e-12 * cost) << to_string(type);
  // Columns of a slot the model masks can be zero in exact arithmetic (the
  // map's zero columns; spin about a symmetry axis; sliding along a
  // cylinder), so they are compared with the scale of their group's free
  // columns (curvatures, rotation, centre) instead of their own rounding.
  auto group_scale = [&](int j) {
    const int first = j < 2 ? 0 : j < 5 ? 2 : 5, last = j < 2 ? 2 : j < 5 ? 5 : P;
    double m = 0;
    for (int c = first; c < last; ++c) {
      if (model.free[static_cast<std::size_t>(c)]) m = std::max(m, ad.col(c).cwiseAbs().maxCoeff());
    }
    return m;
  };
  double worst = 0;
  for (int j = 0; j < P; ++j) {
    const bool masked = !model.free[static_cast<std::size_t>(j)];
    const double scale = masked ? group_scale(j) : ad.col(j).cwiseAbs().maxCoeff();
    if (scale == 0) {  // a masked group with no free member: the plane's curvatures
      EXPECT_EQ(jac.col(j).head(set.size).cwiseAbs().maxCoeff(), 0.0) << to_string(type) << " column " << j;
      EXPECT_EQ(ad.col(j).cwiseAbs().maxCoeff(), 0.0) << to_string(type) << " column " << j;
      continue;
    }
    const double error = (jac.col(j).head(set.size) - ad.col(j)).cwiseAbs().maxCoeff() / scale;
    worst = std::max(worst, error);
  }
  return worst;
}

// Autodiff is exact to rounding and the analytic Jacobian is exact: they
// differ by accumulated rounding of ~50 flops on O(1) terms (~1e-14 of the
// column's scale). 1e-10 relative to the column's largest entry leaves room
// for cancellation in the weight-derivative terms without hiding a wrong
// term, which would show at ~1e-2.
TEST(CeresJacobian, KernelMatchesAutodiffOnTheNormalLine) {
  for (SurfaceType type : testing::kAllSurfaceTypes) {
    EXPECT_LT(jacobian_mismatch<6>(type, CentreMode::kOnNormalLine), 1e-10) << to_string(type);
  }
}

TEST(CeresJacobian, KernelMatchesAutodiffWithAFreeCentre) {
  for (SurfaceType type : testing::kAllSurfaceTypes) {
    EXPECT_LT(jacobian_mismatch<8>(type, CentreMode::kFree), 1e-10) << to_string(type);
  }
}

/// The backend's ceres::Problem (masks, manifolds, loss) against the
/// kernel: Ceres cost = kernel cost / 2, Ceres gradient = kernel J^T r on
/// the free parameters, and without a loss the tangent Jacobian equals the
/// kernel's free columns.
template <int P>
void check_problem(SurfaceType type, CentreMode mode, RobustLoss loss) {
  const PointSet<double> set = kinect_points(40, 23);
  const SurfaceModel<double> model = surface_model<double>(type, mode);
  const ModelState<double> state = some_state(model);
  const Vec3d n0 = Vec3d(0.1, -0.2, -1.0).normalized();
  FitOptions o;
  o.centre = mode;
  o.robust_loss = loss;
  o.robust_scale = 1.5;  // many points beyond the knee at this state
  Eigen::Matrix<double, Eigen::Dynamic, 8> jac;
  NormalEquations<double, P> ne;
  ASSERT_TRUE((evaluate_algebraic<double, P>(set, model, state, n0, loss, o.robust_scale, ne, &jac)));

  detail::CeresPatchProblem p;
  detail::build_ceres_problem(set, model, n0, o, state, p);
  double cost = 0;
  std::vector<double> gradient;
  ceres::CRSMatrix crs;
  ASSERT_TRUE(p.problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, &gradient, &crs));
  EXPECT_NEAR(2.0 * cost, ne.cost, 1e-12 * ne.cost) << to_string(type) << " " << to_string(loss);
  // Ceres's columns: the curvature block's tangent (a constant block keeps
  // its two columns, zero), then the pose tangent: the free slots in order.
  std::vector<int> slot;  // -1 for a constant block's column
  const bool curvature_constant = !model.free[0] && !model.free[1];
  for (int j = 0; j < P; ++j) {
    if (j < 2 && curvature_constant) {
      slot.push_back(-1);
    } else if (model.free[static_cast<std::size_t>(j)]) {
      slot.push_back(j);
    }
  }
  ASSERT_EQ(gradient.size(), slot.size()) << to_string(type);
  for (std::size_t k = 0; k < slot.size(); ++k) {
    const double g = slot[k] < 0 ? 0.0 : ne.jtr[slot[k]];
    EXPECT_NEAR(gradient[k], g, 1e-10 * ne.jtr.cwiseAbs().maxCoeff()) << to_string(type) << " slot " << slot[k];
  }
  if (loss != RobustLoss::kNone) return;  // Ceres's rows carry Triggs's correction, the kernel's IRLS weights
  ASSERT_EQ(crs.num_cols, static_cast<int>(slot.size()));
  for (int i = 0; i < crs.num_rows; ++i) {
    for (int e = crs.rows[i]; e < crs.rows[i + 1]; ++e) {
      const int j = slot[static_cast<std::size_t>(crs.cols[e])];
      const double kernel = j < 0 ? 0.0 : jac(i, j);
      const double scale = j < 0 ? 1.0 : jac.col(j).head(set.size).cwiseAbs().maxCoeff();
      EXPECT_NEAR(crs.values[e], kernel, 1e-10 * scale) << to_string(type) << " row " << i;
    }
  }
}

TEST(CeresProblem, MatchesTheKernelForEveryModelAndLoss) {
  for (RobustLoss loss : {RobustLoss::kNone, RobustLoss::kHuber, RobustLoss::kCauchy}) {
    for (SurfaceType type : testing::kAllSurfaceTypes) {
      check_problem<6>(type, CentreMode::kOnNormalLine, loss);
      check_problem<8>(type, CentreMode::kFree, loss);
    }
  }
}

TEST(TinySolverFunctor, ReachesTheFastSolversMinimum) {
  // The reference patch with Kinect noise, elliptic on the normal line: six
  // free parameters. Both solvers run to tight tolerances from the quadric
  // start, so they stop at the same minimum to ~1e-9 relative (see
  // ceres_patch_fitter_test.cpp for the argument).
  PointSet<double> set = kinect_points(50, 41);
  PlaneEstimate<double> plane;
  ASSERT_EQ(fit_weighted_plane(set, Vec3d(Vec3d::Zero()), 1e-3, plane), PlaneDegeneracy::kNone);
  const SurfaceModel<double> model = surface_model<double>(SurfaceType::kEllipticParaboloid, CentreMode::kOnNormalLine);
  const ModelState<double> start = quadric_initial_state(set, plane, model);

  const TinySolverAlgebraicFunctor functor(set, model.curvature_map, start.rotation, start.apex, plane.normal());
  using Function = ceres::TinySolverAutoDiffFunction<TinySolverAlgebraicFunctor, Eigen::Dynamic, 6>;
  const Function f(functor);
  ceres::TinySolver<Function> solver;
  solver.options.max_num_iterations = 100;
  solver.options.gradient_tolerance = 1e-14;
  solver.options.parameter_tolerance = 1e-15;
  solver.options.function_tolerance = 1e-15;
  Eigen::Matrix<double, 6, 1> x;
  x << start.k.x(), start.k.y(), 0, 0, 0, 0;
  const auto& summary = solver.Solve(f, &x);
  EXPECT_NE(summary.status, decltype(solver)::HIT_MAX_ITERATIONS);

  ModelState<double> fast = start;
  NormalEquations<double, 6> ne;
  FitOptions o;
  o.function_tolerance = 0;
  o.parameter_tolerance = 0;
  o.max_iterations = 200;
  ResidualScratch<double> scratch;
  detail::ParaboloidProblem<double, 6> problem(set, model, plane.normal(), o, scratch, 0.04);
  ASSERT_TRUE(problem.evaluate(fast, ne));
  levenberg_marquardt(problem, fast, ne, LmSettings{200, 1e-3, 10, 0, 0});

  EXPECT_NEAR(x[0], fast.k.x(), 1e-7 * std::abs(fast.k.x()));
  EXPECT_NEAR(x[1], fast.k.y(), 1e-7 * std::abs(fast.k.y()));
  const Mat3d R = start.rotation * so3_exp(Vec3d(x.segment<3>(2)));
  EXPECT_LT(so3_log(Mat3d(R.transpose() * fast.rotation)).norm(), 1e-8);
  EXPECT_LT((start.apex + x[5] * plane.normal() - fast.apex).norm(), 1e-10);
  EXPECT_NEAR(2.0 * summary.final_cost, ne.cost, 1e-10 * ne.cost);
}

}  // namespace
}  // namespace cpatch
