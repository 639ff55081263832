// The analytic Jacobian of the weighted algebraic residual (including the
// derivative of each point's weight) against central finite differences of
// the scalar-generic residual functor, for both centre modes and every
// surface model.
#include <gtest/gtest.h>

#include "cpatch/fit/algebraic_residual.hpp"
#include "cpatch/fit/patch_fitter.hpp"
#include "support/synthetic_patch.hpp"

namespace cpatch {
namespace {

template <int P>
void check_jacobian(SurfaceType type, CentreMode mode) {
  const SensorModel kinect = DisparityRangeError::kinect();
  const auto s = testing::sample_patch(testing::reference_patch(), 40, 17, &kinect);
  PointSet<double> set;
  gather_points<double, double>(Span<const Vec3d>(s.points), Span<const Mat3d>(s.covariances), nullptr, 256, set);

  FitOptions o;
  o.centre = mode;
  const SurfaceModel<double> model = surface_model<double>(type, mode);
  ModelState<double> state;
  state.rotation = so3_exp(Vec3d(2.9, 0.3, -0.2));  // some frame, away from the truth
  state.apex = Vec3d(0.004, -0.003, 0.002);
  state.k = model.curvature_map * Vec2<double>(7.0, 18.0);
  const Vec3d n0 = Vec3d(0.1, -0.2, -1.0).normalized();

  ResidualScratch<double> w;
  detail::ParaboloidProblem<double, P> problem(set, model, n0, o, w, 0.04);
  Eigen::Matrix<double, Eigen::Dynamic, 8> jac;
  problem.jacobian_out = &jac;
  NormalEquations<double, P> ne;
  ASSERT_TRUE(problem.evaluate(state, ne));
  problem.jacobian_out = nullptr;

  auto residual = [&](const ModelState<double>& st, int i) {
    return weighted_algebraic_residual<double, double>(st.k, st.rotation, st.apex, set.point(i), set.covariance(i));
  };
  // Steps sized to each parameter's scale; central differences are then
  // accurate to ~h^2 ~ 1e-10 relative, so 1e-6 relative is a safe bound.
  const double h[8] = {1e-4, 1e-4, 1e-6, 1e-6, 1e-6, 1e-8, 1e-8, 1e-8};
  for (int j = 0; j < P; ++j) {
    if (!model.free[j]) continue;
    Eigen::Matrix<double, P, 1> e = Eigen::Matrix<double, P, 1>::Zero();
    e[j] = h[j];
    const auto plus = problem.retract(state, e), minus = problem.retract(state, -e);
    for (int i = 0; i < set.size; ++i) {
      const double numeric = (residual(plus, i) - residual(minus, i)) / (2 * h[j]);
      const double analytic = jac(i, j);
      EXPECT_NEAR(analytic, numeric, 1e-6 * (std::abs(numeric) + 1.0))
          << "parameter " << j << " point " << i << " type " << to_string(type);
    }
  }
  // The fused kernel's cost and gradient equal the generic functor's.
  double cost = 0;
  Eigen::Matrix<double, P, 1> jtr = Eigen::Matrix<double, P, 1>::Zero();
  for (int i = 0; i < set.size; ++i) {
    const double r = residual(state, i);
    cost += r * r;
    jtr += jac.row(i).template head<P>().transpose() * r;
  }
  EXPECT_NEAR(ne.cost, cost, 1e-12 * cost);
  EXPECT_LT((ne.jtr - jtr).norm(), 1e-10 * (1 + jtr.norm()));
  // Padding rows contribute nothing.
  for (int i = set.size; i < set.padded_size(); ++i) EXPECT_EQ(jac.row(i).norm(), 0.0);
}

TEST(Jacobian, MatchesFiniteDifferencesOnTheNormalLine) {
  for (SurfaceType t : {SurfaceType::kEllipticParaboloid, SurfaceType::kCylindricParaboloid,
                        SurfaceType::kCircularParaboloid, SurfaceType::kSphere, SurfaceType::kCircularCylinder,
                        SurfaceType::kPlane}) {
    check_jacobian<6>(t, CentreMode::kOnNormalLine);
  }
}

TEST(Jacobian, MatchesFiniteDifferencesWithAFreeCentre) {
  for (SurfaceType t : {SurfaceType::kEllipticParaboloid, SurfaceType::kSphere, SurfaceType::kCircularCylinder}) {
    check_jacobian<8>(t, CentreMode::kFree);
  }
}

}  // namespace
}  // namespace cpatch
