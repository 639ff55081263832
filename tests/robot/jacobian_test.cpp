#include "cpatch/robot/jacobian.hpp"

#include <random>

#include <gtest/gtest.h>

#include "robot_test_util.hpp"

namespace cpatch {
namespace {

/// Central differences of FK: linear velocity of the tool origin and the
/// angular velocity from log(R(q + h e_i) R(q - h e_i)^T) / 2h.
Jacobian numeric_jacobian(const KinematicChain& c, const JointVector& q, ReferenceFrame frame, double h) {
  Jacobian J(6, c.dof());
  for (int i = 0; i < c.dof(); ++i) {
    JointVector qp = q, qm = q;
    qp[i] += h;
    qm[i] -= h;
    const RigidTransformd Tp = tool_pose(c, qp, frame), Tm = tool_pose(c, qm, frame);
    J.col(i).head<3>() = (Tp.translation - Tm.translation) / (2 * h);
    J.col(i).tail<3>() = so3_log(Mat3d(Tp.rotation * Tm.rotation.transpose())) / (2 * h);
  }
  return J;
}

KinematicChain oblique_prismatic_chain() {
  const auto at = [](double x, double y, double z) { return RigidTransformd{Mat3d::Identity(), Vec3d(x, y, z)}; };
  return KinematicChain("b",
                        {Joint::revolute("a", at(0, 0, 0.1), Vec3d(0.2, 0.3, 1), -3, 3),
                         Joint::prismatic("p", at(0.2, 0, 0), Vec3d(1, -1, 0.5), -0.5, 0.5),
                         Joint::fixed("f", {so3_exp(Vec3d(0.3, -0.2, 0.1)), Vec3d(0, 0.1, 0)}),
                         Joint::revolute("c", at(0, 0.15, 0.05), Vec3d(-1, 0.4, 0.2), -3, 3),
                         Joint::continuous("d", at(0.1, 0, 0), Vec3d::UnitX())},
                        {so3_exp(Vec3d(0.1, 0.2, 0.3)), Vec3d(0.05, 0.02, 0.1)});
}

TEST(Jacobian, MatchesFiniteDifferencesOnEveryModel) {
  std::mt19937 rng(17);
  auto models = test::all_models();
  models.push_back({"oblique_prismatic", oblique_prismatic_chain()});
  for (const auto& m : models) {
    for (const ReferenceFrame frame : {ReferenceFrame::kSensor, ReferenceFrame::kBase}) {
      for (int k = 0; k < 30; ++k) {
        const JointVector q = test::random_configuration(m.chain, rng);
        const Jacobian J = geometric_jacobian(m.chain, q, frame);
        ASSERT_EQ(J.cols(), m.chain.dof());
        // h = 1e-6: central-difference truncation ~h^2 * |FK'''| ~ 1e-12 and
        // rounding ~eps / h ~ 1e-10 per entry for O(1 m) chains.
        const Jacobian Jn = numeric_jacobian(m.chain, q, frame, 1e-6);
        EXPECT_LT((J - Jn).cwiseAbs().maxCoeff(), 1e-8) << m.name << " k=" << k;
      }
    }
  }
}

TEST(Jacobian, SensorFrameIsTheBaseFrameRotated) {
  std::mt19937 rng(4);
  KinematicChain c = make_coman_like_upper_body(coman_like_head_sensor_pose(0.4));
  for (int k = 0; k < 20; ++k) {
    const JointVector q = test::random_configuration(c, rng);
    const Jacobian Js = geometric_jacobian(c, q), Jb = geometric_jacobian(c, q, ReferenceFrame::kBase);
    const Mat3d& R = c.T_sensor_base().rotation;
    Jacobian rotated(6, c.dof());
    rotated << R * Jb.topRows<3>(), R * Jb.bottomRows<3>();
    EXPECT_LT((Js - rotated).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Jacobian, PoseFromTheCombinedPassEqualsToolPose) {
  std::mt19937 rng(6);
  const KinematicChain c = make_franka_panda();
  const JointVector q = test::random_configuration(c, rng);
  RigidTransformd T;
  Jacobian J;
  tool_pose_and_jacobian(c, q, &T, &J);
  const RigidTransformd T2 = tool_pose(c, q);
  EXPECT_EQ(T.translation, T2.translation);
  EXPECT_EQ(T.rotation, T2.rotation);
  EXPECT_THROW(geometric_jacobian(c, JointVector::Zero(3)), std::invalid_argument);
}

}  // namespace
}  // namespace cpatch
