// Kinematics benchmarks on the COMAN-like upper body (10 DoF, seen from its
// head sensor) and the Franka Panda (7 DoF).
//
// Cold IK: targets are FK poses of 256 random in-limit configurations,
// solved from the middle of the joint ranges. Warm IK: targets are
// valve-turning candidates, hand poses on the rim of a valve of radius
// 0.15 m in front of the hand, every 5 degrees over +-60 degrees (about
// 1.3 cm apart) and back, the way Step 12 sees neighbouring patches; each
// is solved from the previous candidate's solution. Counters: `ok` =
// fraction converged within the default tolerances (1e-4 m, 1e-3 rad) and
// the joint limits, `iters` = mean steps per solve.
//
// With CPATCH_HAVE_KDL, KDL's ChainIkSolverPos_LMA (no joint limits, one
// attempt; counted ok only when the result is within tolerance *and*
// limits), ChainFkSolverPos_recursive and ChainJntToJacSolver run on the
// same chains and targets as peers.

#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "cpatch/robot/inverse_kinematics.hpp"
#include "cpatch/robot/manipulability.hpp"
#include "cpatch/robot/models.hpp"

#ifdef CPATCH_HAVE_KDL
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#endif

namespace cpatch {
namespace {

struct Scenario {
  KinematicChain chain;
  std::vector<JointVector> configurations;  ///< random, in limits
  std::vector<RigidTransformd> random_targets;  ///< FK of the configurations
  std::vector<RigidTransformd> candidates;  ///< valve rim poses, ping-pong order
  RigidTransformd turn;                     ///< 20 degrees about the valve axis (Step 12's phi)
};

JointVector random_configuration(const KinematicChain& c, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  JointVector q(c.dof());
  for (int i = 0; i < c.dof(); ++i) q[i] = c.lower_limits()[i] + u(rng) * (c.upper_limits()[i] - c.lower_limits()[i]);
  return q;
}

/// Rotation by `angle` about the axis through `centre` along `axis`.
RigidTransformd about_axis(const Vec3d& centre, const Vec3d& axis, double angle) {
  const Mat3d R = so3_exp(Vec3d(angle * axis));
  return {R, centre - R * centre};
}

Scenario make_scenario(KinematicChain chain, const JointVector& q0) {
  Scenario s{std::move(chain), {}, {}, {}, {}};
  std::mt19937 rng(99);
  for (int k = 0; k < 256; ++k) {
    s.configurations.push_back(random_configuration(s.chain, rng));
    s.random_targets.push_back(tool_pose(s.chain, s.configurations.back()));
  }
  const RigidTransformd T0 = tool_pose(s.chain, q0);
  const Vec3d axis = T0.rotation.col(2);                               // patch normal
  const Vec3d centre = T0.translation + 0.15 * T0.rotation.col(1);     // grasp y toward the centre
  std::vector<RigidTransformd> rim;
  for (int deg = -60; deg <= 60; deg += 5) rim.push_back(about_axis(centre, axis, deg * kPi<double> / 180) * T0);
  s.candidates = rim;
  s.candidates.insert(s.candidates.end(), rim.rbegin(), rim.rend());  // and back: neighbours throughout
  s.turn = about_axis(centre, axis, 20 * kPi<double> / 180);
  return s;
}

const Scenario& scenario(int model) {
  static const Scenario coman = [] {
    JointVector reach(10);  // leaning in a little, hand forward at chest height
    reach << 0.2, 0.0, 0.1, -1.3, -0.3, 0.3, -1.2, 0.2, 0.3, 0.1;
    return make_scenario(make_coman_like_upper_body(coman_like_head_sensor_pose()), reach);
  }();
  static const Scenario panda = [] {
    JointVector ready(7);
    ready << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
    return make_scenario(make_franka_panda(), ready);
  }();
  return model == 0 ? coman : panda;
}

void label(benchmark::State& state) { state.SetLabel(state.range(0) == 0 ? "coman_like_10dof" : "panda_7dof"); }

void BM_Fk(benchmark::State& state) {
  const Scenario& s = scenario(int(state.range(0)));
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tool_pose(s.chain, s.configurations[i++ & 255]));
  }
  label(state);
}
BENCHMARK(BM_Fk)->Arg(0)->Arg(1);

void BM_Jacobian(benchmark::State& state) {
  const Scenario& s = scenario(int(state.range(0)));
  std::size_t i = 0;
  RigidTransformd T;
  Jacobian J;
  for (auto _ : state) {
    tool_pose_and_jacobian(s.chain, s.configurations[i++ & 255], &T, &J);
    benchmark::DoNotOptimize(J.data());
    benchmark::DoNotOptimize(T);
  }
  label(state);
}
BENCHMARK(BM_Jacobian)->Arg(0)->Arg(1);

void report(benchmark::State& state, long solved, long iterations, long calls) {
  state.counters["ok"] = double(solved) / double(std::max(calls, 1L));
  state.counters["iters"] = double(iterations) / double(std::max(calls, 1L));
  label(state);
}

void BM_IkCold(benchmark::State& state) {
  const Scenario& s = scenario(int(state.range(0)));
  const JointVector seed = s.chain.mid_configuration();
  std::size_t i = 0;
  long solved = 0, iterations = 0, calls = 0;
  for (auto _ : state) {
    const IkResult r = solve_ik(s.chain, s.random_targets[i++ & 255], seed);
    benchmark::DoNotOptimize(r.q.data());
    solved += r.ok();
    iterations += r.iterations;
    ++calls;
  }
  report(state, solved, iterations, calls);
}
BENCHMARK(BM_IkCold)->Arg(0)->Arg(1);

void BM_IkWarm(benchmark::State& state) {
  const Scenario& s = scenario(int(state.range(0)));
  JointVector seed = s.chain.mid_configuration();
  std::size_t i = 0;
  long solved = 0, iterations = 0, calls = 0;
  for (auto _ : state) {
    const IkResult r = solve_ik(s.chain, s.candidates[i++ % s.candidates.size()], seed);
    benchmark::DoNotOptimize(r.q.data());
    if (r.ok()) seed = r.q;
    solved += r.ok();
    iterations += r.iterations;
    ++calls;
  }
  report(state, solved, iterations, calls);
}
BENCHMARK(BM_IkWarm)->Arg(0)->Arg(1);

// A target inside the reach sphere that no configuration reaches: 0.97 of
// the (triangle-inequality) reach bound straight ahead of the first joint.
// Every attempt runs until it stalls: the cost of a rejected candidate.
void BM_IkUnreachable(benchmark::State& state) {
  const Scenario& s = scenario(int(state.range(0)));
  const Vec3d centre = s.chain.T_sensor_base() * s.chain.reach_centre_base();
  const Vec3d ahead = s.chain.T_sensor_base().rotation * Vec3d::UnitX();
  const RigidTransformd target{s.chain.T_sensor_base().rotation, centre + 0.97 * s.chain.reach_bound() * ahead};
  long solved = 0, iterations = 0, calls = 0;
  for (auto _ : state) {
    const IkResult r = solve_ik(s.chain, target);
    benchmark::DoNotOptimize(r.q.data());
    solved += r.ok();
    iterations += r.iterations;
    ++calls;
  }
  report(state, solved, iterations, calls);
}
BENCHMARK(BM_IkUnreachable)->Arg(0)->Arg(1);

// One candidate pose of Step 12-13: warm IK, then the Jacobian at the
// solution and the force-ellipsoid volume.
void BM_IkPlusManipulability(benchmark::State& state) {
  const Scenario& s = scenario(int(state.range(0)));
  JointVector seed = s.chain.mid_configuration();
  std::size_t i = 0;
  long solved = 0, iterations = 0, calls = 0;
  for (auto _ : state) {
    const IkResult r = solve_ik(s.chain, s.candidates[i++ % s.candidates.size()], seed);
    if (r.ok()) {
      seed = r.q;
      const Manipulability m = manipulability(geometric_jacobian(s.chain, r.q));
      benchmark::DoNotOptimize(m);
    }
    solved += r.ok();
    iterations += r.iterations;
    ++calls;
  }
  report(state, solved, iterations, calls);
}
BENCHMARK(BM_IkPlusManipulability)->Arg(0)->Arg(1);

// The whole per-patch test: the grasp pose and the pose after the
// phi = 20 degree turn both solved (the second seeded by the first), then
// manipulability at the grasp.
void BM_ValveCandidate(benchmark::State& state) {
  const Scenario& s = scenario(int(state.range(0)));
  JointVector seed = s.chain.mid_configuration();
  std::size_t i = 0;
  long solved = 0, iterations = 0, calls = 0;
  for (auto _ : state) {
    const RigidTransformd& grasp = s.candidates[i++ % s.candidates.size()];
    const IkResult a = solve_ik(s.chain, grasp, seed);
    iterations += a.iterations;
    if (a.ok()) {
      seed = a.q;
      const IkResult b = solve_ik(s.chain, s.turn * grasp, a.q);
      iterations += b.iterations;
      if (b.ok()) {
        benchmark::DoNotOptimize(manipulability(geometric_jacobian(s.chain, a.q)));
        ++solved;
      }
    }
    ++calls;
  }
  report(state, solved, iterations, calls);
}
BENCHMARK(BM_ValveCandidate)->Arg(0)->Arg(1);

#ifdef CPATCH_HAVE_KDL

KDL::Frame to_kdl(const RigidTransformd& T) {
  const Mat3d& R = T.rotation;
  return KDL::Frame(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
                    KDL::Vector(T.translation.x(), T.translation.y(), T.translation.z()));
}

RigidTransformd from_kdl(const KDL::Frame& F) {
  RigidTransformd T;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.rotation(r, c) = F.M(r, c);
    T.translation[r] = F.p[r];
  }
  return T;
}

/// Our chain as a KDL chain in the sensor frame: a fixed segment per joint
/// origin, then a moving segment per revolute / prismatic joint.
KDL::Chain to_kdl(const KinematicChain& c) {
  KDL::Chain k;
  k.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::Fixed), to_kdl(c.T_sensor_base())));
  for (const Joint& j : c.joints()) {
    k.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::Fixed), to_kdl(j.T_parent_joint)));
    if (!j.is_moving()) continue;
    const KDL::Joint::JointType type = j.type == JointType::kRevolute ? KDL::Joint::RotAxis : KDL::Joint::TransAxis;
    k.addSegment(KDL::Segment(KDL::Joint(KDL::Vector::Zero(), KDL::Vector(j.axis.x(), j.axis.y(), j.axis.z()), type),
                              KDL::Frame::Identity()));
  }
  k.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::Fixed), to_kdl(c.T_tip_tool())));
  return k;
}

KDL::JntArray to_kdl(const JointVector& q) {
  KDL::JntArray a(static_cast<unsigned>(q.size()));
  a.data = q;
  return a;
}

void BM_KdlFk(benchmark::State& state) {
  const Scenario& s = scenario(int(state.range(0)));
  const KDL::Chain chain = to_kdl(s.chain);
  KDL::ChainFkSolverPos_recursive fk(chain);
  std::vector<KDL::JntArray> qs;
  for (const JointVector& q : s.configurations) qs.push_back(to_kdl(q));
  // Same chain: check once that KDL and we agree before timing.
  KDL::Frame F;
  fk.JntToCart(qs[0], F);
  const RigidTransformd ours = tool_pose(s.chain, s.configurations[0]);
  if ((from_kdl(F).translation - ours.translation).norm() > 1e-9) state.SkipWithError("KDL chain differs");
  std::size_t i = 0;
  for (auto _ : state) {
    fk.JntToCart(qs[i++ & 255], F);
    benchmark::DoNotOptimize(F);
  }
  label(state);
}
BENCHMARK(BM_KdlFk)->Arg(0)->Arg(1);

void BM_KdlJacobian(benchmark::State& state) {
  const Scenario& s = scenario(int(state.range(0)));
  const KDL::Chain chain = to_kdl(s.chain);
  KDL::ChainJntToJacSolver jac(chain);
  std::vector<KDL::JntArray> qs;
  for (const JointVector& q : s.configurations) qs.push_back(to_kdl(q));
  KDL::Jacobian J(chain.getNrOfJoints());
  std::size_t i = 0;
  for (auto _ : state) {
    jac.JntToJac(qs[i++ & 255], J);
    benchmark::DoNotOptimize(J.data.data());
  }
  label(state);
}
BENCHMARK(BM_KdlJacobian)->Arg(0)->Arg(1);

/// KDL LMA with our orientation weight; eps = 1e-4 on the weighted error
/// norm guarantees our 1e-4 m / 1e-3 rad tolerances.
void kdl_ik(benchmark::State& state, bool warm) {
  const Scenario& s = scenario(int(state.range(0)));
  const KDL::Chain chain = to_kdl(s.chain);
  Eigen::Matrix<double, 6, 1> L;
  L << 1, 1, 1, 0.3, 0.3, 0.3;
  KDL::ChainIkSolverPos_LMA ik(chain, L, 1e-4, 500);
  const std::vector<RigidTransformd>& ours = warm ? s.candidates : s.random_targets;
  std::vector<KDL::Frame> targets;
  for (const RigidTransformd& T : ours) targets.push_back(to_kdl(T));
  const KDL::JntArray mid = to_kdl(s.chain.mid_configuration());
  KDL::JntArray seed = mid, out = mid;
  const IkOptions o;
  std::size_t i = 0;
  long solved = 0, calls = 0;
  for (auto _ : state) {
    const std::size_t k = i++ % targets.size();
    const int rc = ik.CartToJnt(warm ? seed : mid, targets[k], out);
    benchmark::DoNotOptimize(out.data.data());
    state.PauseTiming();
    const JointVector q = out.data;
    const RigidTransformd T = tool_pose(s.chain, q);
    const bool ok = rc >= 0 && s.chain.within_limits(q) &&
                    (T.translation - ours[k].translation).norm() <= o.position_tolerance &&
                    so3_log(Mat3d(ours[k].rotation * T.rotation.transpose())).norm() <= o.orientation_tolerance;
    if (ok) seed = out;
    solved += ok;
    ++calls;
    state.ResumeTiming();
  }
  state.counters["ok"] = double(solved) / double(std::max(calls, 1L));
  label(state);
}

void BM_KdlLmaIkCold(benchmark::State& state) { kdl_ik(state, false); }
void BM_KdlLmaIkWarm(benchmark::State& state) { kdl_ik(state, true); }
BENCHMARK(BM_KdlLmaIkCold)->Arg(0)->Arg(1);
BENCHMARK(BM_KdlLmaIkWarm)->Arg(0)->Arg(1);

#endif  // CPATCH_HAVE_KDL

}  // namespace
}  // namespace cpatch
