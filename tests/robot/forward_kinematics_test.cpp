#include "cpatch/robot/forward_kinematics.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "robot_test_util.hpp"
#include "robot_test_support.hpp"

namespace cpatch {
namespace {

using test::at;

Mat3d rot(double angle, const Vec3d& axis) { return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix(); }

// Exact to rounding: a few products of O(1) numbers.
constexpr double kTight = 1e-12;

TEST(ForwardKinematics, PlanarTwoLinkMatchesClosedForm) {
  const double l1 = 0.5, l2 = 0.3;
  const KinematicChain c("base",
                         {Joint::revolute("j1", {}, Vec3d::UnitZ(), -3, 3, "a"),
                          Joint::revolute("j2", at(l1, 0, 0), Vec3d::UnitZ(), -3, 3, "b")},
                         at(l2, 0, 0));
  for (const auto& [q1, q2] : {std::pair{0.0, 0.0}, {0.3, -1.1}, {2.0, 2.5}, {-1.0, 0.7}}) {
    JointVector q(2);
    q << q1, q2;
    const RigidTransformd T = tool_pose(c, q);
    const Vec3d p(l1 * std::cos(q1) + l2 * std::cos(q1 + q2), l1 * std::sin(q1) + l2 * std::sin(q1 + q2), 0.0);
    EXPECT_LT((T.translation - p).norm(), kTight);
    EXPECT_LT((T.rotation - rot(q1 + q2, Vec3d::UnitZ())).norm(), kTight);
  }
}

TEST(ForwardKinematics, PrismaticThenObliqueRevolute) {
  const Vec3d axis = Vec3d(1, 1, 0).normalized();
  const KinematicChain c("base",
                         {Joint::prismatic("slide", at(0, 0, 0.2), Vec3d::UnitX(), -1, 1, "s"),
                          Joint::fixed("bracket", {rot(0.4, Vec3d::UnitY()), Vec3d(0, 0.1, 0)}, "k"),
                          Joint::revolute("turn", at(0, 0, 0.3), axis, -3, 3, "t")},
                         at(0, 0, 0.25));
  JointVector q(2);
  q << 0.35, -0.8;
  // By hand: T = Tz(0.2) Tx(q0) [R_y(0.4), (0, 0.1, 0)] Tz(0.3) R_axis(q1) Tz(0.25).
  const Mat3d Ry = rot(0.4, Vec3d::UnitY());
  const Vec3d joint_origin = Vec3d(q[0], 0.1, 0.2) + Ry * Vec3d(0, 0, 0.3);
  const Mat3d R = Ry * rot(q[1], axis);
  const Vec3d p = joint_origin + R * Vec3d(0, 0, 0.25);
  const RigidTransformd T = tool_pose(c, q);
  EXPECT_LT((T.translation - p).norm(), kTight);
  EXPECT_LT((T.rotation - R).norm(), kTight);
}

TEST(ForwardKinematics, ModelsAtZeroMatchTheirPublishedGeometry) {
  // Panda at q = 0: flange at (0.088, 0, 0.926) pointing down; the TCP is
  // 0.1034 m further down.
  const RigidTransformd panda = tool_pose(make_franka_panda(), JointVector::Zero(7));
  EXPECT_LT((panda.translation - Vec3d(0.088, 0, 0.926 - 0.1034)).norm(), kTight);
  EXPECT_LT((panda.rotation.col(2) - Vec3d(0, 0, -1)).norm(), kTight);
  // iiwa 14 at q = 0: straight up, flange at 0.36 + 0.42 + 0.40 + 0.126 m.
  const RigidTransformd iiwa = tool_pose(make_kuka_iiwa14(), JointVector::Zero(7));
  EXPECT_LT((iiwa.translation - Vec3d(0, 0, 1.306)).norm(), kTight);
  EXPECT_LT((iiwa.rotation - Mat3d::Identity()).norm(), kTight);
  // COMAN-like at q = 0: arm hanging, palm centre below the right shoulder,
  // back of the hand facing outward (-y), fingers down.
  const RigidTransformd coman = tool_pose(make_coman_like_upper_body(), JointVector::Zero(10));
  EXPECT_LT((coman.translation - Vec3d(0, -0.20, 0.43 - 0.52)).norm(), kTight);
  EXPECT_LT((coman.rotation.col(2) - Vec3d(0, -1, 0)).norm(), kTight);
  EXPECT_LT((coman.rotation.col(1) - Vec3d(0, 0, -1)).norm(), kTight);
}

TEST(ForwardKinematics, SensorFrameIsBasePoseTimesBaseFrame) {
  std::mt19937 rng(3);
  for (const auto& m : test::all_models()) {
    KinematicChain c = m.chain;
    c.set_T_sensor_base({rot(0.7, Vec3d(1, 2, 3)), Vec3d(0.1, -0.4, 1.2)});
    for (int k = 0; k < 20; ++k) {
      const JointVector q = test::random_configuration(c, rng);
      const RigidTransformd Ts = tool_pose(c, q), Tb = tool_pose(c, q, ReferenceFrame::kBase);
      const RigidTransformd expected = c.T_sensor_base() * Tb;
      EXPECT_LT((Ts.translation - expected.translation).norm(), kTight) << m.name;
      EXPECT_LT((Ts.rotation - expected.rotation).norm(), kTight) << m.name;
    }
  }
}

// The compact z-aligned pass and the joint-by-joint pass over the joint
// list as given must agree for every model: this checks the folding of fixed
// joints and the axis alignment.
TEST(ForwardKinematics, CompactPassAgreesWithLinkPoses) {
  std::mt19937 rng(5);
  std::vector<RigidTransformd> links;
  for (const auto& m : test::all_models()) {
    for (int k = 0; k < 50; ++k) {
      const JointVector q = test::random_configuration(m.chain, rng);
      link_poses(m.chain, q, &links);
      ASSERT_EQ(links.size(), m.chain.joints().size() + 1);
      EXPECT_LT((links.front().translation - m.chain.T_sensor_base().translation).norm(), kTight);
      const RigidTransformd via_links = links.back() * m.chain.T_tip_tool();
      const RigidTransformd T = tool_pose(m.chain, q);
      EXPECT_LT((T.translation - via_links.translation).norm(), kTight) << m.name;
      EXPECT_LT((T.rotation - via_links.rotation).norm(), kTight) << m.name;
    }
  }
}

TEST(ForwardKinematics, ReachBoundHoldsForRandomConfigurations) {
  std::mt19937 rng(8);
  for (const auto& m : test::all_models()) {
    const Vec3d centre = m.chain.T_sensor_base() * m.chain.reach_centre_base();
    for (int k = 0; k < 200; ++k) {
      const JointVector q = test::random_configuration(m.chain, rng);
      EXPECT_LE((tool_pose(m.chain, q).translation - centre).norm(), m.chain.reach_bound() + 1e-12) << m.name;
    }
  }
}

TEST(ForwardKinematics, WrongSizeThrowsAndNanPropagates) {
  const KinematicChain c = make_franka_panda();
  EXPECT_THROW(tool_pose(c, JointVector::Zero(6)), std::invalid_argument);
  std::vector<RigidTransformd> links;
  EXPECT_THROW(link_poses(c, JointVector::Zero(8), &links), std::invalid_argument);
  JointVector q = JointVector::Zero(7);
  q[3] = std::nan("");
  EXPECT_FALSE(tool_pose(c, q).translation.allFinite());
}

}  // namespace
}  // namespace cpatch
