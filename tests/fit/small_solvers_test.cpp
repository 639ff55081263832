// The fit's small dense solvers against Eigen's general ones: the
// square-root-free Cholesky factorisation (solve, inverse, refusal of
// matrices that are not positive definite) and the closed-form principal
// curvatures of the quadric start.
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "cpatch/fit/quadric_initialisation.hpp"
#include "cpatch/fit/small_cholesky.hpp"
#include "support/test_helpers.hpp"

namespace cpatch {
namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

// J^T J of a random 20x6 Jacobian with column scales spread over six
// decades, as the fit's curvature, rotation and apex columns are.
Mat6 random_spd(std::mt19937& rng) {
  std::normal_distribution<double> g;
  Eigen::Matrix<double, 20, 6> J;
  for (int i = 0; i < 20; ++i) {
    for (int j = 0; j < 6; ++j) J(i, j) = g(rng) * std::pow(10.0, j - 3);
  }
  return J.transpose() * J;
}

TEST(SmallCholesky, SolveAndInverseMatchEigensLlt) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 200; ++trial) {
    const Mat6 A = random_spd(rng);
    Vec6 b;
    for (int j = 0; j < 6; ++j) b[j] = g(rng);
    const Eigen::LLT<Mat6> llt(A);
    ASSERT_EQ(llt.info(), Eigen::Success);
    const Vec6 reference = llt.solve(b);
    const Mat6 reference_inverse = llt.solve(Mat6::Identity());

    detail::SmallCholesky<double, 6> chol;
    ASSERT_TRUE(chol.compute(A));
    Vec6 x = b;
    chol.solve_in_place(x);
    // Relative to the solution's size; the condition numbers here reach
    // about 1e13, so agreement is to about that times machine epsilon.
    EXPECT_LE((x - reference).norm(), 1e-3 * reference.norm()) << "trial " << trial;
    EXPECT_LE((A * x - b).norm(), 1e-6 * (A.norm() * x.norm() + b.norm())) << "trial " << trial;

    const Mat6 inv = chol.inverse();
    EXPECT_TRUE(inv.isApprox(inv.transpose(), 0.0)) << "the inverse must be symmetric bit for bit";
    EXPECT_LE((inv - reference_inverse).norm(), 1e-3 * reference_inverse.norm()) << "trial " << trial;
    Mat6 via_spd_inverse;
    ASSERT_TRUE(spd_inverse(A, via_spd_inverse));
    CPATCH_ASSERT_SAME_ROUNDING_MATRIX(via_spd_inverse, inv);
  }
}

TEST(SmallCholesky, WellConditionedSystemsToMachinePrecision) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    Mat6 B;
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 6; ++j) B(i, j) = u(rng);
    }
    const Mat6 A = B * B.transpose() + 6.0 * Mat6::Identity();
    detail::SmallCholesky<double, 6> chol;
    ASSERT_TRUE(chol.compute(A));
    EXPECT_LE((A * chol.inverse() - Mat6::Identity()).norm(), 1e-14);
  }
}

TEST(SmallCholesky, RefusesMatricesThatAreNotPositiveDefinite) {
  detail::SmallCholesky<double, 3> chol;
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
  A(2, 2) = 0.0;  // singular
  EXPECT_FALSE(chol.compute(A));
  A(2, 2) = -1.0;  // indefinite
  EXPECT_FALSE(chol.compute(A));
  A << 1, 2, 0, 2, 1, 0, 0, 0, 1;  // positive diagonal, negative eigenvalue
  EXPECT_FALSE(chol.compute(A));
  A = Eigen::Matrix3d::Identity();
  A(1, 0) = A(0, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(chol.compute(A));
  A = Eigen::Matrix3d::Identity();
  A(2, 2) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(chol.compute(A));

  Eigen::Matrix3d inv = Eigen::Matrix3d::Constant(5.0);
  A = Eigen::Matrix3d::Zero();
  EXPECT_FALSE(spd_inverse(A, inv));
  EXPECT_EQ(inv, Eigen::Matrix3d::Constant(5.0)) << "a refused inverse leaves its output untouched";
}

TEST(SmallCholesky, Float) {
  Eigen::Matrix3f A;
  A << 4, 1, 0.5f, 1, 3, 0.25f, 0.5f, 0.25f, 2;
  detail::SmallCholesky<float, 3> chol;
  ASSERT_TRUE(chol.compute(A));
  EXPECT_LE((A * chol.inverse() - Eigen::Matrix3f::Identity()).norm(), 1e-6f);
}

// Eigen's decomposition, ordered and signed as principal_curvatures promises.
PrincipalCurvatures<double> reference_curvatures(double hxx, double hxy, double hyy) {
  Eigen::Matrix2d H;
  H << hxx, hxy, hxy, hyy;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(H);
  int x = std::abs(eig.eigenvalues()[0]) <= std::abs(eig.eigenvalues()[1]) ? 0 : 1;
  PrincipalCurvatures<double> pc;
  pc.kx = eig.eigenvalues()[x];
  pc.ky = eig.eigenvalues()[1 - x];
  pc.x_direction = eig.eigenvectors().col(x);
  if (pc.x_direction.x() < 0 || (pc.x_direction.x() == 0 && pc.x_direction.y() < 0)) pc.x_direction *= -1.0;
  return pc;
}

TEST(PrincipalCurvatures, MatchEigensDecomposition) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-30.0, 30.0);
  for (int trial = 0; trial < 1000; ++trial) {
    const double hxx = u(rng), hxy = u(rng), hyy = u(rng);
    const PrincipalCurvatures<double> pc = principal_curvatures(hxx, hxy, hyy);
    const PrincipalCurvatures<double> ref = reference_curvatures(hxx, hxy, hyy);
    EXPECT_NEAR(pc.kx, ref.kx, 1e-12) << "trial " << trial;
    EXPECT_NEAR(pc.ky, ref.ky, 1e-12) << "trial " << trial;
    EXPECT_LE(std::abs(pc.kx), std::abs(pc.ky));
    EXPECT_NEAR(pc.x_direction.norm(), 1.0, 1e-14);
    EXPECT_LE((pc.x_direction - ref.x_direction).norm(), 1e-9) << "trial " << trial;
    // The direction is an eigenvector of kx.
    Eigen::Matrix2d H;
    H << hxx, hxy, hxy, hyy;
    EXPECT_LE((H * pc.x_direction - pc.kx * pc.x_direction).norm(), 1e-12 * 30);
  }
}

TEST(PrincipalCurvatures, DegenerateHessians) {
  // Umbilic: every direction is principal; the choice is the start frame's x.
  PrincipalCurvatures<double> pc = principal_curvatures(10.0, 0.0, 10.0);
  EXPECT_EQ(pc.kx, 10.0);
  EXPECT_EQ(pc.ky, 10.0);
  EXPECT_EQ(pc.x_direction, Eigen::Vector2d::UnitX());
  // Flat.
  pc = principal_curvatures(0.0, 0.0, 0.0);
  EXPECT_EQ(pc.kx, 0.0);
  EXPECT_EQ(pc.ky, 0.0);
  EXPECT_EQ(pc.x_direction, Eigen::Vector2d::UnitX());
  // Already diagonal, larger |k| on x: the axes swap.
  pc = principal_curvatures(20.0, 0.0, 8.0);
  EXPECT_EQ(pc.kx, 8.0);
  EXPECT_EQ(pc.ky, 20.0);
  EXPECT_NEAR(pc.x_direction.y(), 1.0, 1e-15);
  // A saddle with equal magnitudes keeps the negative one on x (ties keep
  // the smaller), as Eigen's ascending order did.
  pc = principal_curvatures(0.0, 5.0, 0.0);
  EXPECT_NEAR(pc.kx, -5.0, 1e-15);
  EXPECT_NEAR(pc.ky, 5.0, 1e-15);
  // Non-finite input gives non-finite curvatures (the fit reports it), never a crash.
  pc = principal_curvatures(std::numeric_limits<double>::quiet_NaN(), 0.0, 1.0);
  EXPECT_FALSE(std::isfinite(pc.kx) && std::isfinite(pc.ky));
  EXPECT_TRUE(pc.x_direction.allFinite());
}

}  // namespace
}  // namespace cpatch
