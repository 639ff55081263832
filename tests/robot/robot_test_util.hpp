#pragma once
// Helpers shared by the robot tests: random in-limit configurations and
// pose comparisons.

#include <random>
#include <string>
#include <vector>

#include "cpatch/robot/chain.hpp"
#include "cpatch/robot/models.hpp"

namespace cpatch::test {

struct NamedChain {
  std::string name;
  KinematicChain chain;
};

/// The built-in models, plus the COMAN-like body seen from its head sensor
/// (a non-identity T_sensor_base).
inline std::vector<NamedChain> all_models() {
  return {{"coman_like", make_coman_like_upper_body()},
          {"coman_like_from_head", make_coman_like_upper_body(coman_like_head_sensor_pose())},
          {"franka_panda", make_franka_panda()},
          {"kuka_iiwa14", make_kuka_iiwa14()}};
}

/// Uniform inside the limits, shrunk by `margin` of each range on both
/// sides; unbounded joints in [-pi, pi].
inline JointVector random_configuration(const KinematicChain& chain, std::mt19937& rng, double margin = 0.0) {
  JointVector q(chain.dof());
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < chain.dof(); ++i) {
    double lo = chain.lower_limits()[i], hi = chain.upper_limits()[i];
    if (!std::isfinite(lo) || !std::isfinite(hi)) {
      lo = -kPi<double>;
      hi = kPi<double>;
    }
    const double m = margin * (hi - lo);
    q[i] = lo + m + u(rng) * (hi - lo - 2 * m);
  }
  return q;
}

inline double rotation_distance(const Mat3d& A, const Mat3d& B) {
  return so3_log(Mat3d(A * B.transpose())).norm();
}

}  // namespace cpatch::test
