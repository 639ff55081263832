#include "cpatch/robot/chain.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>

#include "robot_test_support.hpp"

namespace cpatch {
namespace {

using test::at;

const double kInf = std::numeric_limits<double>::infinity();

std::vector<Joint> two_link(double l1) {
  return {Joint::revolute("j1", at(0, 0, 0), Vec3d::UnitZ(), -2.0, 2.0, "l1"),
          Joint::revolute("j2", at(l1, 0, 0), Vec3d::UnitZ(), -1.0, 3.0, "l2")};
}

TEST(KinematicChain, BasicAccessors) {
  const KinematicChain c("base", two_link(0.5), at(0.3, 0, 0));
  EXPECT_EQ(c.dof(), 2);
  EXPECT_EQ(c.base_link(), "base");
  EXPECT_EQ(c.tip_link(), "l2");
  EXPECT_EQ(c.moving_joint(1).name, "j2");
  EXPECT_DOUBLE_EQ(c.lower_limits()[1], -1.0);
  EXPECT_DOUBLE_EQ(c.upper_limits()[1], 3.0);
  EXPECT_DOUBLE_EQ(c.mid_configuration()[1], 1.0);
  // Reach: both link offsets after the first joint (0.5 + 0.3).
  EXPECT_DOUBLE_EQ(c.reach_bound(), 0.8);
  EXPECT_TRUE(c.reach_centre_base().isZero());
}

TEST(KinematicChain, FixedJointsAndPrismaticTravelCountTowardReach) {
  std::vector<Joint> j = {Joint::fixed("mount", at(0, 0, 1.0), "m"),
                          Joint::prismatic("slide", at(0, 0, 0), Vec3d::UnitX(), -0.2, 0.4, "s"),
                          Joint::fixed("f", at(0, 0.1, 0), "f"),
                          Joint::revolute("r", at(0, 0.2, 0), Vec3d::UnitZ(), -1, 1, "r")};
  const KinematicChain c("base", j, at(0, 0, 0.05));
  EXPECT_EQ(c.dof(), 2);
  EXPECT_TRUE(c.reach_centre_base().isApprox(Vec3d(0, 0, 1.0)));
  EXPECT_NEAR(c.reach_bound(), 0.4 + 0.3 + 0.05, 1e-15);
}

TEST(KinematicChain, AxesAreNormalised) {
  std::vector<Joint> j = {Joint::revolute("a", {}, Vec3d(0, 0, 5), -1, 1)};
  const KinematicChain c("b", j);
  EXPECT_DOUBLE_EQ(c.joints()[0].axis.norm(), 1.0);
}

TEST(KinematicChain, ContinuousJointsMidAtZeroAndClampNothing) {
  std::vector<Joint> j = {Joint::continuous("c", {}, Vec3d::UnitZ()),
                          Joint::revolute("r", {}, Vec3d::UnitX(), 0.5, 1.5)};
  const KinematicChain c("b", j);
  EXPECT_DOUBLE_EQ(c.mid_configuration()[0], 0.0);
  EXPECT_DOUBLE_EQ(c.mid_configuration()[1], 1.0);
  JointVector q(2);
  q << 100.0, 7.0;
  const JointVector k = c.clamped(q);
  EXPECT_DOUBLE_EQ(k[0], 100.0);
  EXPECT_DOUBLE_EQ(k[1], 1.5);
}

TEST(KinematicChain, WithinLimits) {
  const KinematicChain c("base", two_link(0.5));
  JointVector q(2);
  q << 0.0, 3.0;
  EXPECT_TRUE(c.within_limits(q));
  q[1] = 3.0 + 1e-9;
  EXPECT_FALSE(c.within_limits(q));
  EXPECT_TRUE(c.within_limits(q, 1e-8));
  q[1] = std::nan("");
  EXPECT_FALSE(c.within_limits(q));
  EXPECT_FALSE(c.within_limits(JointVector::Zero(3)));
}

TEST(KinematicChain, RejectsBrokenInvariants) {
  EXPECT_THROW(KinematicChain("b", {}), std::invalid_argument);
  EXPECT_THROW(KinematicChain("b", {Joint::fixed("f", {})}), std::invalid_argument);
  std::vector<Joint> many(kMaxChainJoints + 1, Joint::revolute("r", {}, Vec3d::UnitZ(), -1, 1));
  EXPECT_THROW(KinematicChain("b", many), std::invalid_argument);
  many.pop_back();
  EXPECT_NO_THROW(KinematicChain("b", many));

  EXPECT_THROW(KinematicChain("b", {Joint::revolute("r", {}, Vec3d::Zero(), -1, 1)}), std::invalid_argument);
  EXPECT_THROW(KinematicChain("b", {Joint::revolute("r", {}, Vec3d(std::nan(""), 0, 1), -1, 1)}),
               std::invalid_argument);
  EXPECT_THROW(KinematicChain("b", {Joint::revolute("r", {}, Vec3d::UnitZ(), 1, -1)}), std::invalid_argument);
  EXPECT_THROW(KinematicChain("b", {Joint::revolute("r", {}, Vec3d::UnitZ(), std::nan(""), 1)}),
               std::invalid_argument);
  EXPECT_NO_THROW(KinematicChain("b", {Joint::revolute("r", {}, Vec3d::UnitZ(), -kInf, kInf)}));

  RigidTransformd bad;
  bad.rotation(0, 0) = 2.0;  // not orthonormal
  EXPECT_THROW(KinematicChain("b", {Joint::revolute("r", bad, Vec3d::UnitZ(), -1, 1)}), std::invalid_argument);
  RigidTransformd mirror;
  mirror.rotation(2, 2) = -1.0;  // orthonormal but a reflection
  EXPECT_THROW(KinematicChain("b", two_link(0.5), mirror), std::invalid_argument);
  RigidTransformd nan_t;
  nan_t.translation.x() = std::nan("");
  EXPECT_THROW(KinematicChain("b", two_link(0.5), {}, nan_t), std::invalid_argument);
}

TEST(KinematicChain, SettersValidate) {
  KinematicChain c("base", two_link(0.5));
  RigidTransformd mirror;
  mirror.rotation(0, 0) = -1.0;
  EXPECT_THROW(c.set_T_sensor_base(mirror), std::invalid_argument);
  EXPECT_THROW(c.set_T_tip_tool(mirror), std::invalid_argument);
  c.set_T_tip_tool(at(0.1, 0, 0));
  EXPECT_DOUBLE_EQ(c.reach_bound(), 0.6);
}

TEST(KinematicChain, ErrorMessageNamesTheJoint) {
  try {
    KinematicChain("b", {Joint::revolute("elbow", {}, Vec3d::UnitZ(), 2, 1)});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("elbow"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cpatch
