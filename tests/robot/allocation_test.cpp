// Counts heap allocations made by the kinematics once warm: forward
// kinematics, the Jacobian, manipulability and a converged IK solve must
// make none (fixed-capacity Eigen types, everything on the stack).

#include <gtest/gtest.h>

#include "cpatch/robot/inverse_kinematics.hpp"
#include "cpatch/robot/manipulability.hpp"
#include "cpatch/robot/models.hpp"
#include "support/allocation_counter.hpp"

namespace cpatch {
namespace {

using testing::allocations_in;

TEST(Allocation, KinematicsAndAConvergedSolveAllocateNothing) {
  const KinematicChain c = make_coman_like_upper_body(coman_like_head_sensor_pose());
  JointVector q = c.mid_configuration();
  q[4] -= 0.3;
  q[6] += 0.4;
  const RigidTransformd target = tool_pose(c, q);
  const JointVector seed = c.mid_configuration();
  IkResult r;
  Manipulability m;
  EXPECT_EQ(allocations_in([&] {
              const Jacobian J = geometric_jacobian(c, q);
              m = manipulability(J);
              m = manipulability(J, JacobianPart::kFull);
            }),
            0);
  EXPECT_EQ(allocations_in([&] { r = solve_ik(c, target, seed); }), 0);
  EXPECT_TRUE(r.ok()) << r.message;
  EXPECT_GT(m.yoshikawa, 0.0);
  // The counter works: a failed solve allocates its message.
  RigidTransformd far = target;
  far.translation.x() += 10.0;
  EXPECT_GT(allocations_in([&] { r = solve_ik(c, far, seed); }), 0);
  EXPECT_EQ(r.status, IkStatus::kNotReachable);
}

}  // namespace
}  // namespace cpatch
