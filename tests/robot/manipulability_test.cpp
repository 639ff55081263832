#include "cpatch/robot/manipulability.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "robot_test_util.hpp"

namespace cpatch {
namespace {

KinematicChain planar_two_link(double l1, double l2) {
  return KinematicChain("base",
                        {Joint::revolute("j1", {}, Vec3d::UnitZ(), -3, 3),
                         Joint::revolute("j2", {Mat3d::Identity(), Vec3d(l1, 0, 0)}, Vec3d::UnitZ(), -3, 3)},
                        {Mat3d::Identity(), Vec3d(l2, 0, 0)});
}

// Planar 2-link arm: the xy block of J_v is
//   [-l1 s1 - l2 s12, -l2 s12; l1 c1 + l2 c12, l2 c12],  det = l1 l2 sin q2,
// so w = |l1 l2 sin q2| and the force ellipse has area pi / w.
TEST(Manipulability, PlanarTwoLinkMatchesClosedForm) {
  const double l1 = 0.45, l2 = 0.35;
  const KinematicChain c = planar_two_link(l1, l2);
  for (const auto& [q1, q2] : {std::pair{0.0, 0.5}, {1.0, -1.2}, {-2.0, 2.9}, {0.3, 1.5707963267948966}}) {
    JointVector q(2);
    q << q1, q2;
    const Jacobian J = geometric_jacobian(c, q);
    const Manipulability m = manipulability_of(J.topRows(2));
    const double w = std::abs(l1 * l2 * std::sin(q2));
    EXPECT_NEAR(m.yoshikawa, w, 1e-12);
    EXPECT_NEAR(m.force_ellipsoid_volume, kPi<double> / w, 1e-9 * kPi<double> / w);
    // Singular values of the 2x2 block from its trace and determinant.
    const Eigen::Matrix2d G = J.topRows(2) * J.topRows(2).transpose();
    const double tr = G.trace(), det = G.determinant();
    const double lmax = 0.5 * (tr + std::sqrt(tr * tr - 4 * det)), lmin = det / lmax;
    EXPECT_NEAR(m.inverse_condition, std::sqrt(lmin / lmax), 1e-9);
  }
}

TEST(Manipulability, PlanarArmIsRankDeficientInThreeD) {
  // J_v of a planar arm has a zero z row: w = 0 and the force ellipsoid is
  // unbounded (any force along z costs no torque).
  const Jacobian J = geometric_jacobian(planar_two_link(0.4, 0.3), JointVector::Constant(2, 0.7));
  const Manipulability m = manipulability(J);
  EXPECT_EQ(m.yoshikawa, 0.0);
  EXPECT_TRUE(std::isinf(m.force_ellipsoid_volume));
  EXPECT_EQ(m.inverse_condition, 0.0);
  EXPECT_TRUE(std::isinf(force_transmission_ratio(J, Vec3d::UnitZ())));
}

TEST(Manipulability, StretchedArmIsSingular) {
  JointVector q(2);
  q << 0.4, 0.0;
  const Jacobian J = geometric_jacobian(planar_two_link(0.4, 0.3), q);
  const Manipulability m = manipulability_of(J.topRows(2));
  EXPECT_LT(m.yoshikawa, 1e-12);
  EXPECT_GT(m.force_ellipsoid_volume, 1e10);
}

TEST(Manipulability, RejectsMoreThanSixRowsOrNone) {
  const Eigen::MatrixXd seven = Eigen::MatrixXd::Identity(7, 7);
  EXPECT_THROW(manipulability_of(seven), std::invalid_argument);
  EXPECT_THROW(manipulability_of(Eigen::MatrixXd(0, 3)), std::invalid_argument);
  // No columns: rank 0.
  EXPECT_TRUE(std::isinf(manipulability_of(Eigen::MatrixXd(3, 0)).force_ellipsoid_volume));
}

TEST(Manipulability, DiagonalJacobianGivesTheProductOfGains) {
  Jacobian J = Jacobian::Zero(6, 6);
  J.diagonal() << 0.5, 0.2, 0.8, 1.0, 2.0, 0.25;
  const Manipulability t = manipulability(J);
  EXPECT_NEAR(t.yoshikawa, 0.5 * 0.2 * 0.8, 1e-15);
  EXPECT_NEAR(t.force_ellipsoid_volume, 4.0 / 3.0 * kPi<double> / (0.5 * 0.2 * 0.8), 1e-12);
  EXPECT_NEAR(t.inverse_condition, 0.2 / 0.8, 1e-15);
  EXPECT_NEAR(force_transmission_ratio(J, Vec3d::UnitY()), 1.0 / 0.2, 1e-12);
  const Manipulability r = manipulability(J, JacobianPart::kRotational);
  EXPECT_NEAR(r.yoshikawa, 0.5, 1e-15);
  const Manipulability f = manipulability(J, JacobianPart::kFull);
  EXPECT_NEAR(f.yoshikawa, 0.5 * 0.2 * 0.8 * 0.5, 1e-15);
  // 6-ball volume pi^3 / 6.
  EXPECT_NEAR(f.force_ellipsoid_volume, std::pow(kPi<double>, 3) / 6.0 / f.yoshikawa, 1e-9);
}

TEST(Manipulability, DoesNotDependOnTheExpressedFrame) {
  std::mt19937 rng(12);
  const KinematicChain c = make_coman_like_upper_body(coman_like_head_sensor_pose());
  for (int k = 0; k < 20; ++k) {
    const JointVector q = test::random_configuration(c, rng);
    const Jacobian Js = geometric_jacobian(c, q), Jb = geometric_jacobian(c, q, ReferenceFrame::kBase);
    for (const JacobianPart part : {JacobianPart::kTranslational, JacobianPart::kRotational, JacobianPart::kFull}) {
      const Manipulability a = manipulability(Js, part), b = manipulability(Jb, part);
      EXPECT_NEAR(a.yoshikawa, b.yoshikawa, 1e-9 * (1 + b.yoshikawa));
      EXPECT_NEAR(a.inverse_condition, b.inverse_condition, 1e-9);
    }
  }
}

// The force ellipsoid radius along u is 1 / ||J_v^T u||: check it against
// the definition f^T J J^T f = 1 (Eq. 3) for random directions.
TEST(Manipulability, TransmissionRatioLiesOnTheEllipsoid) {
  std::mt19937 rng(13);
  std::normal_distribution<double> g;
  const KinematicChain c = make_franka_panda();
  for (int k = 0; k < 20; ++k) {
    const Jacobian J = geometric_jacobian(c, test::random_configuration(c, rng));
    const Vec3d u = Vec3d(g(rng), g(rng), g(rng)).normalized();
    const Vec3d f = force_transmission_ratio(J, u) * u;
    EXPECT_NEAR(f.dot(J.topRows<3>() * J.topRows<3>().transpose() * f), 1.0, 1e-12);
  }
}

}  // namespace
}  // namespace cpatch
