// PatchPoseManifold: Ceres's manifold invariants (Plus/Minus inverse to
// each other, Jacobians against numeric differentiation) for every mask the
// surface models use, and Plus equal to the fast solver's retraction.
#include "cpatch/ceres/patch_pose_manifold.hpp"

#include <ceres/manifold_test_utils.h>
#include <gtest/gtest.h>

#include "cpatch/fit/patch_fitter.hpp"
#include "support/test_helpers.hpp"

namespace cpatch {
namespace {

Eigen::Matrix<double, 7, 1> some_pose() {
  Eigen::Matrix<double, 7, 1> x;
  pose_block_from_state(so3_exp(Vec3d(2.9, 0.3, -0.2)), Vec3d(0.004, -0.003, 0.002), x.data());
  return x;
}

TEST(PatchPoseManifold, InvariantsHoldForEveryModel) {
  const Vec3d n0 = Vec3d(0.1, -0.2, -1.0).normalized();
  for (CentreMode mode : {CentreMode::kOnNormalLine, CentreMode::kFree}) {
    for (SurfaceType type : testing::kAllSurfaceTypes) {
      const SurfaceModel<double> model = surface_model<double>(type, mode);
      const PatchPoseManifold m(model.free, mode, n0);
      const Eigen::Matrix<double, 7, 1> x = some_pose();
      const Eigen::VectorXd delta = Eigen::VectorXd::LinSpaced(m.TangentSize(), 0.03, -0.02);
      // y must be reachable from x along the free directions for Plus(x, Minus(y, x)) = y.
      Eigen::Matrix<double, 7, 1> y;
      const Eigen::VectorXd to_y = Eigen::VectorXd::LinSpaced(m.TangentSize(), -0.2, 0.15);
      ASSERT_TRUE(m.Plus(x.data(), to_y.data(), y.data()));
      using namespace ceres;  // the macro names Ceres's matchers unqualified
      // 1e-9: the utilities compare Jacobians with numeric differentiation.
      EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(m, x, delta, y, 1e-9);
    }
  }
}

TEST(PatchPoseManifold, TangentSizesFollowTheGaugeMasks) {
  const Vec3d n0 = Vec3d::UnitZ();
  // Normal line: rotation (2 or 3) plus t.
  EXPECT_EQ(PatchPoseManifold(surface_model<double>(SurfaceType::kEllipticParaboloid, CentreMode::kOnNormalLine).free,
                              CentreMode::kOnNormalLine, n0).TangentSize(), 4);
  EXPECT_EQ(PatchPoseManifold(surface_model<double>(SurfaceType::kSphere, CentreMode::kOnNormalLine).free,
                              CentreMode::kOnNormalLine, n0).TangentSize(), 3);
  // Free apex: a cylinder's axis direction and a sphere's tangent plane are held.
  EXPECT_EQ(PatchPoseManifold(surface_model<double>(SurfaceType::kEllipticParaboloid, CentreMode::kFree).free,
                              CentreMode::kFree, n0).TangentSize(), 6);
  EXPECT_EQ(PatchPoseManifold(surface_model<double>(SurfaceType::kCylindricParaboloid, CentreMode::kFree).free,
                              CentreMode::kFree, n0).TangentSize(), 5);
  EXPECT_EQ(PatchPoseManifold(surface_model<double>(SurfaceType::kSphere, CentreMode::kFree).free,
                              CentreMode::kFree, n0).TangentSize(), 3);
  EXPECT_EQ(PatchPoseManifold(surface_model<double>(SurfaceType::kPlane, CentreMode::kFree).free,
                              CentreMode::kFree, n0).TangentSize(), 3);
}

template <int P>
void expect_plus_is_the_fast_retraction(SurfaceType type, CentreMode mode) {
  const Vec3d n0 = Vec3d(0.1, -0.2, -1.0).normalized();
  const SurfaceModel<double> model = surface_model<double>(type, mode);
  const PatchPoseManifold m(model.free, mode, n0);
  ModelState<double> s;
  const Eigen::Matrix<double, 7, 1> x = some_pose();
  state_from_pose_block(x.data(), s.rotation, s.apex);
  Eigen::Matrix<double, P, 1> step = Eigen::Matrix<double, P, 1>::LinSpaced(0.05, -0.04);
  Eigen::VectorXd delta(m.TangentSize());
  int k = 0;
  for (int j = 2; j < P; ++j) {
    if (model.free[static_cast<std::size_t>(j)]) {
      delta[k++] = step[j];
    } else {
      step[j] = 0;
    }
  }
  FitOptions o;
  o.centre = mode;
  PointSet<double> set;
  ResidualScratch<double> scratch;
  const detail::ParaboloidProblem<double, P> problem(set, model, n0, o, scratch, 0.04);
  const ModelState<double> fast = problem.retract(s, step);
  Eigen::Matrix<double, 7, 1> y;
  ASSERT_TRUE(m.Plus(x.data(), delta.data(), y.data()));
  ModelState<double> mine;
  state_from_pose_block(y.data(), mine.rotation, mine.apex);
  // Both are exact formulas for the same map: equal to rounding.
  EXPECT_LT((mine.rotation - fast.rotation).norm(), 1e-14) << to_string(type);
  EXPECT_LT((mine.apex - fast.apex).norm(), 1e-15) << to_string(type);
}

TEST(PatchPoseManifold, PlusIsTheFastSolversRetraction) {
  for (SurfaceType type : testing::kAllSurfaceTypes) {
    expect_plus_is_the_fast_retraction<6>(type, CentreMode::kOnNormalLine);
    expect_plus_is_the_fast_retraction<8>(type, CentreMode::kFree);
  }
}

TEST(PatchPoseManifold, RoundTripsTheState) {
  const Mat3d R = so3_exp(Vec3d(-1.0, 2.0, 0.5));
  const Vec3d c(0.1, 0.2, -0.3);
  double pose[7];
  pose_block_from_state(R, c, pose);
  Mat3d R2;
  Vec3d c2;
  state_from_pose_block(pose, R2, c2);
  EXPECT_LT((R2 - R).norm(), 1e-15);
  EXPECT_EQ(c2, c);
}

}  // namespace
}  // namespace cpatch
