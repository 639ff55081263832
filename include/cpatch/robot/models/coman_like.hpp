#pragma once
/// \file
/// A humanoid upper body shaped like IIT's COMAN, the robot of the
/// valve-turning paper: a 3-DoF waist and a 7-DoF right arm ending in a hand
/// frame, 10 moving joints.
///
/// APPROXIMATE MODEL: the dimensions and joint limits below are plausible
/// values for a half-size humanoid (arm reach about 0.52 m from the shoulder,
/// shoulder 0.20 m to the side of the torso centre line), chosen for this
/// library's tests and demos. They are NOT COMAN's real kinematic
/// parameters; load the robot's own URDF for real use.
///
/// Frames (pelvis = base link): x forward, y left, z up. At q = 0 the arm
/// hangs straight down. The hand frame `r_hand` (the tool; T_tip_tool is
/// the identity) sits at the palm centre with z out of the back of the hand
/// (so it coincides with a patch's outward normal when the palm lies on the
/// patch), y from the wrist toward the fingertips, x = y cross z.
///
///   joint             axis  origin in parent [m]     limits [rad]
///   waist_pitch       y     (0, 0, 0.12)             [-0.35, 0.80]
///   waist_roll        x     (0, 0, 0)                [-0.40, 0.40]
///   waist_yaw         z     (0, 0, 0.06)             [-0.80, 0.80]
///   r_shoulder_pitch  y     (0, -0.20, 0.25)         [-3.00, 1.00]
///   r_shoulder_roll   x     (0, 0, 0)                [-1.80, 0.30]
///   r_shoulder_yaw    z     (0, 0, -0.10)            [-1.50, 1.50]
///   r_elbow           y     (0, 0, -0.12)            [-2.30, 0.00]
///   r_forearm_yaw     z     (0, 0, -0.10)            [-1.60, 1.60]
///   r_wrist_pitch     y     (0, 0, -0.12)            [-1.00, 1.00]
///   r_wrist_roll      x     (0, 0, 0)                [-0.80, 0.80]
///   r_hand (fixed)    -     (0, 0, -0.08), rpy (-pi/2, 0, pi)
///
/// src/robot/models/coman_like_upper_body.urdf is the same chain as a URDF
/// file; a test checks that the two agree.

#include <cmath>
#include <vector>

#include "cpatch/robot/chain.hpp"

namespace cpatch {

inline KinematicChain make_coman_like_upper_body(const RigidTransformd& T_sensor_base = {}) {
  struct Row { const char* joint; const char* link; Vec3d axis; Vec3d origin; double lower, upper; };
  const Vec3d X = Vec3d::UnitX(), Y = Vec3d::UnitY(), Z = Vec3d::UnitZ();
  const Row rows[10] = {
      {"waist_pitch", "waist_pitch_link", Y, {0, 0, 0.12}, -0.35, 0.80},
      {"waist_roll", "waist_roll_link", X, {0, 0, 0}, -0.40, 0.40},
      {"waist_yaw", "torso", Z, {0, 0, 0.06}, -0.80, 0.80},
      {"r_shoulder_pitch", "r_shoulder_pitch_link", Y, {0, -0.20, 0.25}, -3.00, 1.00},
      {"r_shoulder_roll", "r_shoulder_roll_link", X, {0, 0, 0}, -1.80, 0.30},
      {"r_shoulder_yaw", "r_upper_arm", Z, {0, 0, -0.10}, -1.50, 1.50},
      {"r_elbow", "r_elbow_link", Y, {0, 0, -0.12}, -2.30, 0.00},
      {"r_forearm_yaw", "r_forearm", Z, {0, 0, -0.10}, -1.60, 1.60},
      {"r_wrist_pitch", "r_wrist_pitch_link", Y, {0, 0, -0.12}, -1.00, 1.00},
      {"r_wrist_roll", "r_wrist", X, {0, 0, 0}, -0.80, 0.80},
  };
  std::vector<Joint> joints;
  for (const Row& r : rows) {
    joints.push_back(Joint::revolute(r.joint, {Mat3d::Identity(), r.origin}, r.axis, r.lower, r.upper, r.link));
  }
  Mat3d R_wrist_hand;  // columns: hand x, y, z in the wrist frame (arm down: fingers -z, back of hand -y)
  R_wrist_hand << -1, 0, 0, 0, 0, -1, 0, -1, 0;
  joints.push_back(Joint::fixed("r_hand_joint", {R_wrist_hand, Vec3d(0, 0, -0.08)}, "r_hand"));
  return KinematicChain("pelvis", std::move(joints), RigidTransformd::identity(), T_sensor_base);
}

/// T_sensor_base for a range sensor on the head of the COMAN-like body
/// (also approximate): 0.62 m above the pelvis and 0.08 m forward, looking
/// forward and tilted down by `tilt_down` [rad], in the camera convention
/// x right, y down, z forward.
inline RigidTransformd coman_like_head_sensor_pose(double tilt_down = 0.5) {
  const double c = std::cos(tilt_down), s = std::sin(tilt_down);
  Mat3d R_base_sensor;  // columns: sensor x (right), y (down), z (forward, tilted) in the pelvis frame
  R_base_sensor << 0, -s, c, -1, 0, 0, 0, -c, -s;
  const RigidTransformd T_base_sensor{R_base_sensor, Vec3d(0.08, 0.0, 0.62)};
  return T_base_sensor.inverse();
}

}  // namespace cpatch
