#pragma once
/// \file
/// Franka Emika Panda, 7 DoF, with the Franka Hand's tool centre point.
///
/// Source: Franka Control Interface documentation, "Robot and interface
/// specifications" (frankaemika.github.io/docs/control_parameters.html):
/// the modified (Craig) DH table and the joint position limits below, and
/// the Franka Hand mount (rotated -pi/4 about the flange z, TCP 0.1034 m
/// along it). The same numbers are in franka_description's URDF.
///
///   joint  a_{i-1} [m]  d_i [m]  alpha_{i-1}   limits [rad]
///   1      0            0.333     0            [-2.8973, 2.8973]
///   2      0            0        -pi/2         [-1.7628, 1.7628]
///   3      0            0.316     pi/2         [-2.8973, 2.8973]
///   4      0.0825       0         pi/2         [-3.0718, -0.0698]
///   5     -0.0825       0.384    -pi/2         [-2.8973, 2.8973]
///   6      0            0         pi/2         [-0.0175, 3.7525]
///   7      0.088        0         pi/2         [-2.8973, 2.8973]
///   flange 0            0.107     0            (fixed)
///
/// Base link `panda_link0`, tip link `panda_hand_tcp` (the tool frame;
/// T_tip_tool is the identity). src/robot/models/franka_panda.urdf is the
/// same chain as a URDF file; a test checks that the two agree.

#include <vector>

#include "cpatch/robot/chain.hpp"
#include "cpatch/robot/denavit_hartenberg.hpp"

namespace cpatch {

inline KinematicChain make_franka_panda(const RigidTransformd& T_sensor_base = {}) {
  struct Row { double alpha_prev, a_prev, d, lower, upper; };
  const double h = kPi<double> / 2;
  const Row rows[7] = {{0.0, 0.0, 0.333, -2.8973, 2.8973},  {-h, 0.0, 0.0, -1.7628, 1.7628},
                       {h, 0.0, 0.316, -2.8973, 2.8973},    {h, 0.0825, 0.0, -3.0718, -0.0698},
                       {-h, -0.0825, 0.384, -2.8973, 2.8973}, {h, 0.0, 0.0, -0.0175, 3.7525},
                       {h, 0.088, 0.0, -2.8973, 2.8973}};
  std::vector<Joint> joints;
  for (int i = 0; i < 7; ++i) {
    const Row& r = rows[i];
    const std::string n = std::to_string(i + 1);
    joints.push_back(Joint::revolute("panda_joint" + n, dh_modified_origin(r.alpha_prev, r.a_prev, r.d),
                                     Vec3d::UnitZ(), r.lower, r.upper, "panda_link" + n));
  }
  joints.push_back(Joint::fixed("panda_joint8", dh_modified_origin(0.0, 0.0, 0.107), "panda_link8"));
  joints.push_back(Joint::fixed("panda_hand_joint", dh::rot_z(-kPi<double> / 4), "panda_hand"));
  joints.push_back(Joint::fixed("panda_hand_tcp_joint", dh::trans(0.0, 0.0, 0.1034), "panda_hand_tcp"));
  return KinematicChain("panda_link0", std::move(joints), RigidTransformd::identity(), T_sensor_base);
}

}  // namespace cpatch
