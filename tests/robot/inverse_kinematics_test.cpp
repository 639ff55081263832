#include "cpatch/robot/inverse_kinematics.hpp"

#include <cstdio>
#include <functional>
#include <random>

#include <gtest/gtest.h>

#include "robot_test_util.hpp"
#include "robot_test_support.hpp"

namespace cpatch {
namespace {

using test::at;

/// Independent check of a result: FK of the returned q, the limits, and the
/// reported errors.
void expect_consistent(const KinematicChain& c, const RigidTransformd& target, const IkResult& r,
                       const IkOptions& o = {}) {
  ASSERT_EQ(r.q.size(), c.dof()) << r.message;
  EXPECT_TRUE(c.within_limits(r.q)) << r.q.transpose();
  const RigidTransformd T = tool_pose(c, r.q);
  const double ep = (T.translation - target.translation).norm();
  const double eo = test::rotation_distance(target.rotation, T.rotation);
  EXPECT_NEAR(ep, r.position_error, 1e-12);
  EXPECT_NEAR(eo, r.orientation_error, 1e-9);
  if (r.ok()) {
    EXPECT_LE(ep, o.position_tolerance);
    EXPECT_LE(eo, o.orientation_tolerance);
    EXPECT_TRUE(r.message.empty());
  } else {
    EXPECT_FALSE(r.message.empty());
  }
}

// Round trip: FK of random in-limit configurations (5 % away from the
// limits, where the target is reachable with some margin), then IK from
// the cold seed and from another random configuration.
TEST(InverseKinematics, RoundTripOnEveryModel) {
  std::mt19937 rng(2024);
  for (const auto& m : test::all_models()) {
    const int n = 200;
    int cold_ok = 0, random_ok = 0, cold_iterations = 0;
    for (int k = 0; k < n; ++k) {
      const JointVector q_true = test::random_configuration(m.chain, rng, 0.05);
      const RigidTransformd target = tool_pose(m.chain, q_true);
      const IkResult cold = solve_ik(m.chain, target);
      expect_consistent(m.chain, target, cold);
      cold_ok += cold.ok();
      cold_iterations += cold.iterations;
      const IkResult other = solve_ik(m.chain, target, test::random_configuration(m.chain, rng));
      expect_consistent(m.chain, target, other);
      random_ok += other.ok();
    }
    std::printf("[ info     ] %-22s round trip: cold %d/%d, random seed %d/%d, mean cold iterations %.1f\n",
                m.name.c_str(), cold_ok, n, random_ok, n, double(cold_iterations) / n);
    // Six attempts of 100 iterations solve essentially everything on these
    // well-conditioned arms; 97 % leaves room for the odd target whose only
    // solutions sit in a narrow pocket of the joint space.
    EXPECT_GE(cold_ok, 0.97 * n) << m.name;
    EXPECT_GE(random_ok, 0.97 * n) << m.name;
  }
}

// Neighbouring patches on one valve: a warm start from the previous
// candidate's solution converges in a few Gauss-Newton steps.
TEST(InverseKinematics, WarmStartFromANeighbourConvergesFast) {
  const KinematicChain c = make_coman_like_upper_body();
  std::mt19937 rng(9);
  int total = 0, max_it = 0, count = 0;
  for (int k = 0; k < 50; ++k) {
    const JointVector q0 = test::random_configuration(c, rng, 0.1);
    const RigidTransformd T0 = tool_pose(c, q0);
    // 2 cm and 5 degrees away: the spacing of candidate patches.
    const RigidTransformd T1{so3_exp(Vec3d(0.05, -0.06, 0.04)) * T0.rotation, T0.translation + Vec3d(0.012, -0.01, 0.012)};
    const IkResult r = solve_ik(c, T1, q0);
    expect_consistent(c, T1, r);
    if (!r.ok()) continue;
    ++count;
    total += r.iterations;
    max_it = std::max(max_it, r.iterations);
  }
  EXPECT_GE(count, 48);
  std::printf("[ info     ] warm start: %d/50 converged, mean %.1f, max %d iterations\n", count,
              double(total) / std::max(count, 1), max_it);
  EXPECT_LE(double(total) / count, 8.0);
}

TEST(InverseKinematics, FarTargetIsRejectedWithoutIterating) {
  for (const auto& m : test::all_models()) {
    const Vec3d centre = m.chain.T_sensor_base() * m.chain.reach_centre_base();
    const RigidTransformd target = {Mat3d::Identity(), centre + Vec3d(3.0, 1.0, -0.5)};
    const IkResult r = solve_ik(m.chain, target);
    EXPECT_EQ(r.status, IkStatus::kNotReachable) << m.name;
    EXPECT_EQ(r.iterations, 0);
    EXPECT_NE(r.message.find("reach"), std::string::npos) << r.message;
    expect_consistent(m.chain, target, r);
  }
}

// Inside the reach sphere but not reachable (behind the body, or just past
// the arm's real reach): every attempt stalls, within the iteration budget.
TEST(InverseKinematics, UnreachableInsideTheReachBoundEndsBounded) {
  const KinematicChain c = make_coman_like_upper_body();
  const IkOptions o;
  // Just beyond what the arm can do: straight ahead of the shoulder, 0.9 of
  // the reach bound from the waist.
  const Vec3d centre = c.reach_centre_base();
  const RigidTransformd ahead{Mat3d::Identity(), centre + Vec3d(0.9 * c.reach_bound(), 0, 0)};
  // Behind the pelvis, in reach of nothing.
  const RigidTransformd behind{Mat3d::Identity(), Vec3d(-0.25, 0.1, -0.05)};
  for (const RigidTransformd& target : {ahead, behind}) {
    const IkResult r = solve_ik(c, target);
    EXPECT_FALSE(r.ok());
    EXPECT_TRUE(r.status == IkStatus::kNotReachable || r.status == IkStatus::kJointLimit) << to_string(r.status);
    EXPECT_LE(r.attempts, o.max_attempts);
    EXPECT_LE(r.iterations, o.max_attempts * o.max_iterations);
    expect_consistent(c, target, r);
  }
}

// Restarts stop once enough attempts agree on the same non-zero residual.
TEST(InverseKinematics, RepeatedMinimumEndsTheRestarts) {
  const KinematicChain c = make_coman_like_upper_body();
  const RigidTransformd target{Mat3d::Identity(), c.reach_centre_base() + Vec3d(0.9 * c.reach_bound(), 0, 0)};
  IkOptions every;
  every.repeated_minimum_attempts = 0;
  IkOptions two;
  two.repeated_minimum_attempts = 2;
  const IkResult all = solve_ik(c, target, every), early = solve_ik(c, target, two);
  EXPECT_EQ(all.attempts, every.max_attempts);
  EXPECT_LT(early.attempts, all.attempts);
  EXPECT_LT(early.iterations, all.iterations);
  EXPECT_FALSE(early.ok());
  // Same residual (to the 1 % of the rule), so the verdict is the same.
  EXPECT_NEAR(early.position_error, all.position_error, 0.01 * all.position_error + 1e-9);
}

// A planar arm whose first joint cannot reach the angle the target needs:
// the solver holds it at the limit and reports it.
TEST(InverseKinematics, TargetOutsideTheJointLimitsReportsJointLimit) {
  const KinematicChain c("base",
                         {Joint::revolute("j1", {}, Vec3d::UnitZ(), -0.5, 0.5, "a"),
                          Joint::revolute("j2", at(0.5, 0, 0), Vec3d::UnitZ(), -0.2, 0.2, "b")},
                         at(0.3, 0, 0));
  JointVector q(2);
  q << 1.2, 0.1;  // j1 beyond its upper limit
  const RigidTransformd target = tool_pose(c, q);
  const IkResult r = solve_ik(c, target);
  EXPECT_EQ(r.status, IkStatus::kJointLimit) << r.message;
  expect_consistent(c, target, r);
  EXPECT_DOUBLE_EQ(r.q[0], 0.5);
}

TEST(InverseKinematics, MaxIterationsIsReportedWhenTheBudgetIsTooSmall) {
  const KinematicChain c = make_franka_panda();
  IkOptions o;
  o.max_iterations = 2;
  o.max_attempts = 1;
  JointVector q(7);
  q << 1.0, 0.5, -0.5, -1.5, 0.7, 2.0, 0.3;
  const RigidTransformd target = tool_pose(c, q);
  const IkResult r = solve_ik(c, target, o);
  EXPECT_EQ(r.status, IkStatus::kMaxIterations);
  EXPECT_EQ(r.iterations, 2);
  expect_consistent(c, target, r, o);
}

TEST(InverseKinematics, NearSingularStretchedArmConverges) {
  const KinematicChain c = make_coman_like_upper_body();
  JointVector q = JointVector::Zero(10);
  q[3] = -1.4;   // arm raised forward
  q[6] = -0.02;  // elbow almost straight: J_v nearly rank 2
  const RigidTransformd target = tool_pose(c, q);
  const IkResult r = solve_ik(c, target);
  EXPECT_TRUE(r.ok()) << r.message;
  expect_consistent(c, target, r);
}

TEST(InverseKinematics, IsDeterministic) {
  const KinematicChain c = make_kuka_iiwa14();
  const RigidTransformd target{so3_exp(Vec3d(2.0, 0.4, -0.3)), Vec3d(0.45, -0.2, 0.6)};
  const IkResult a = solve_ik(c, target), b = solve_ik(c, target);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.q, b.q);
}

TEST(InverseKinematics, InvalidInputIsRejected) {
  const KinematicChain c = make_franka_panda();
  const RigidTransformd good = tool_pose(c, c.mid_configuration());
  RigidTransformd nan_target = good;
  nan_target.translation.y() = std::nan("");
  RigidTransformd mirrored = good;
  mirrored.rotation.col(0) *= -1.0;
  for (const RigidTransformd& t : {nan_target, mirrored}) {
    const IkResult r = solve_ik(c, t);
    EXPECT_EQ(r.status, IkStatus::kInvalidInput);
    EXPECT_NE(r.message.find("target"), std::string::npos) << r.message;
  }
  JointVector nan_seed = c.mid_configuration();
  nan_seed[2] = std::nan("");
  for (const JointVector& s : {JointVector(JointVector::Zero(6)), nan_seed}) {
    const IkResult r = solve_ik(c, good, s);
    EXPECT_EQ(r.status, IkStatus::kInvalidInput);
    EXPECT_NE(r.message.find("seed"), std::string::npos) << r.message;
  }
}

TEST(InverseKinematics, OutOfLimitSeedIsProjected) {
  const KinematicChain c = make_franka_panda();
  JointVector q(7);
  q << 0.3, 0.2, -0.4, -1.8, 0.5, 1.6, 0.2;
  const RigidTransformd target = tool_pose(c, q);
  JointVector seed = q;
  seed[3] = 1.0;  // q4 must be negative
  const IkResult r = solve_ik(c, target, seed);
  EXPECT_TRUE(r.ok()) << r.message;
  expect_consistent(c, target, r);
}

// With the error term off, only the singular term limits the step along a
// near-singular direction: to max_step, instead of |e| / sigma.
TEST(InverseKinematicsDetail, SingularDampingBoundsTheStepAlongTheSingularDirection) {
  IkOptions o;
  o.error_damping_gain = 0.0;
  o.max_singular_damping = 1.0;
  const double sigma = 1e-2;
  detail::Vec6d singular_values;
  singular_values << 1.0, 0.8, 0.6, 0.5, 0.4, sigma;
  const detail::Mat6d A = singular_values.cwiseAbs2().asDiagonal();
  const detail::Vec6d e = 0.1 * detail::Vec6d::Unit(5);
  const auto step_along_v = [&](const IkOptions& opt) {
    const double c = opt.min_damping * opt.min_damping;  // error term off
    const detail::Mat6d C = c * detail::Mat6d::Identity();
    detail::Vec6d v = detail::Vec6d::Constant(1.0 / std::sqrt(6.0));
    const double ls2 = detail::singular_damping(A, Eigen::LLT<detail::Mat6d>(A + C), e, opt, &v);
    // J = diag(singular values): the joint step is J^T (A + D)^-1 e.
    const detail::Mat6d D = C + ls2 * v * v.transpose();
    return (singular_values.asDiagonal() * (A + D).ldlt().solve(e))[5];
  };
  // min_damping (not counted by the singular term) shortens it by < 1 %.
  EXPECT_LE(step_along_v(o), o.max_step);
  EXPECT_GE(step_along_v(o), 0.99 * o.max_step);
  // Without it the step is sigma e / (sigma^2 + min_damping^2), about 10 rad.
  const double undamped = 0.1 * sigma / (sigma * sigma + o.min_damping * o.min_damping);
  IkOptions off = o;
  off.max_singular_damping = 0.0;
  EXPECT_NEAR(step_along_v(off), undamped, 1e-9);
  // Above the threshold the singular term does nothing.
  IkOptions wide = o;
  wide.singular_value_threshold = 1e-3;
  EXPECT_NEAR(step_along_v(wide), undamped, 1e-9);
}

struct BadOption {
  const char* field;
  std::function<void(IkOptions&)> spoil;
};

TEST(IkOptions, EveryInvalidFieldIsNamed) {
  const double nan = std::nan("");
  const std::vector<BadOption> cases = {
      {"position_tolerance", [](IkOptions& o) { o.position_tolerance = 0.0; }},
      {"position_tolerance", [nan](IkOptions& o) { o.position_tolerance = nan; }},
      {"orientation_tolerance", [](IkOptions& o) { o.orientation_tolerance = -1e-3; }},
      {"max_iterations", [](IkOptions& o) { o.max_iterations = 0; }},
      {"max_attempts", [](IkOptions& o) { o.max_attempts = -2; }},
      {"orientation_weight", [](IkOptions& o) { o.orientation_weight = 0.0; }},
      {"min_damping", [](IkOptions& o) { o.min_damping = 0.0; }},
      {"error_damping_gain", [](IkOptions& o) { o.error_damping_gain = -1.0; }},
      {"singular_value_threshold", [nan](IkOptions& o) { o.singular_value_threshold = nan; }},
      {"max_singular_damping", [](IkOptions& o) { o.max_singular_damping = -0.1; }},
      {"max_step", [](IkOptions& o) { o.max_step = 0.0; }},
      {"limit_avoidance_gain", [](IkOptions& o) { o.limit_avoidance_gain = 1.5; }},
      {"stall_iterations", [](IkOptions& o) { o.stall_iterations = 0; }},
      {"repeated_minimum_attempts", [](IkOptions& o) { o.repeated_minimum_attempts = -1; }},
  };
  EXPECT_TRUE(IkOptions{}.validate());
  const KinematicChain c = make_franka_panda();
  for (const BadOption& b : cases) {
    IkOptions o;
    b.spoil(o);
    std::string why;
    EXPECT_FALSE(o.validate(&why)) << b.field;
    EXPECT_NE(why.find(std::string("IkOptions.") + b.field), std::string::npos) << why;
    const IkResult r = solve_ik(c, RigidTransformd::identity(), o);
    EXPECT_EQ(r.status, IkStatus::kInvalidOptions);
    EXPECT_EQ(r.message, why);
  }
}

TEST(IkStatus, HasNames) {
  for (const IkStatus s : {IkStatus::kConverged, IkStatus::kNotReachable, IkStatus::kJointLimit,
                           IkStatus::kMaxIterations, IkStatus::kInvalidOptions, IkStatus::kInvalidInput}) {
    EXPECT_STRNE(to_string(s), "unknown");
  }
}

}  // namespace
}  // namespace cpatch
