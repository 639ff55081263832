#pragma once
/// \file
/// KUKA LBR iiwa 14 R820, 7 DoF, to the media-flange-less output flange.
///
/// Source: KUKA's LBR iiwa specification (axis data and dimensions: base to
/// shoulder 0.36 m, shoulder to elbow 0.42 m, elbow to wrist 0.40 m, wrist
/// to flange 0.126 m; axis ranges A1/A3/A5 +-170 deg, A2/A4/A6 +-120 deg,
/// A7 +-175 deg), written as the classic DH table used throughout the iiwa
/// literature (all a_i = 0):
///
///   joint  d_i [m]  alpha_i   limits [deg]
///   1      0.36     -pi/2     +-170
///   2      0         pi/2     +-120
///   3      0.42      pi/2     +-170
///   4      0        -pi/2     +-120
///   5      0.40     -pi/2     +-170
///   6      0         pi/2     +-120
///   7      0.126     0        +-175
///
/// The signs of alpha fix which way each axis turns; they may differ from
/// KUKA's controller for some axes, which changes nothing about reachability
/// or manipulability because every range is symmetric about zero.
///
/// Base link `iiwa_link_0`, tip link `iiwa_link_ee` (the flange; T_tip_tool
/// is the identity: set the hand with set_T_tip_tool).
/// src/robot/models/kuka_iiwa14.urdf is the same chain as a URDF file.

#include <vector>

#include "cpatch/robot/chain.hpp"
#include "cpatch/robot/denavit_hartenberg.hpp"

namespace cpatch {

inline KinematicChain make_kuka_iiwa14(const RigidTransformd& T_sensor_base = {}) {
  const double h = kPi<double> / 2, deg = kPi<double> / 180;
  const double d[7] = {0.36, 0.0, 0.42, 0.0, 0.40, 0.0, 0.126};
  const double alpha[7] = {-h, h, h, -h, -h, h, 0.0};
  const double limit_deg[7] = {170, 120, 170, 120, 170, 120, 175};
  std::vector<Joint> joints;
  RigidTransformd origin;  // the first axis is the base z
  for (int i = 0; i < 7; ++i) {
    const std::string n = std::to_string(i + 1);
    joints.push_back(Joint::revolute("iiwa_joint_" + n, origin, Vec3d::UnitZ(), -limit_deg[i] * deg,
                                     limit_deg[i] * deg, "iiwa_link_" + n));
    origin = dh_classic_link(d[i], 0.0, alpha[i]);
  }
  joints.push_back(Joint::fixed("iiwa_joint_ee", origin, "iiwa_link_ee"));
  return KinematicChain("iiwa_link_0", std::move(joints), RigidTransformd::identity(), T_sensor_base);
}

}  // namespace cpatch
