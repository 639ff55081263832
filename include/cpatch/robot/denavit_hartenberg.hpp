#pragma once
/// \file
/// Joint origins from Denavit-Hartenberg parameters, for building chains
/// from a robot's published DH table. Lengths in metres, angles in radians.
///
/// Both conventions put each revolute joint's axis on the z axis of its
/// joint frame, so the joints built from these origins use axis (0, 0, 1).
///
/// - Modified DH (Craig; Franka publishes Panda's this way): the frame of
///   joint i in the frame of link i-1 is Rx(alpha_{i-1}) Tx(a_{i-1})
///   Rz(theta_i) Tz(d_i). Rz(theta_i) is the motion, and Rz commutes with Tz,
///   so the fixed origin is Rx(alpha_{i-1}) Tx(a_{i-1}) Tz(d_i).
/// - Classic DH: frame i in frame i-1 is Rz(theta_i) Tz(d_i) Tx(a_i)
///   Rx(alpha_i); joint i turns about z_{i-1}, so the fixed part after its
///   motion, Tz(d_i) Tx(a_i) Rx(alpha_i), is the origin of joint i + 1 (or of
///   the flange after the last joint) in link i's frame.

#include <cmath>

#include "cpatch/core/rigid_transform.hpp"

namespace cpatch {
namespace dh {

/// Rotation about x as a transform.
inline RigidTransformd rot_x(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  Mat3d R;
  R << 1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c;
  return {R, Vec3d::Zero()};
}

/// Rotation about z as a transform.
inline RigidTransformd rot_z(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  Mat3d R;
  R << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  return {R, Vec3d::Zero()};
}

/// Pure translation as a transform.
inline RigidTransformd trans(double x, double y, double z) { return {Mat3d::Identity(), Vec3d(x, y, z)}; }

}  // namespace dh

/// Modified DH: origin of joint i from (alpha_{i-1}, a_{i-1}, d_i).
inline RigidTransformd dh_modified_origin(double alpha_prev, double a_prev, double d) {
  return dh::rot_x(alpha_prev) * dh::trans(a_prev, 0.0, d);
}

/// Classic DH: the fixed part Tz(d_i) Tx(a_i) Rx(alpha_i) after joint i.
inline RigidTransformd dh_classic_link(double d, double a, double alpha) {
  return dh::trans(a, 0.0, d) * dh::rot_x(alpha);
}

}  // namespace cpatch
