#pragma once
/// \file
/// Small pose constructors for building scenes: frames with a given z axis
/// and the sensor's look-at pose (sensor frame: x right, y down, z forward,
/// as in sensor/pinhole_intrinsics.hpp).

#include <cmath>

#include <Eigen/LU>

#include "cpatch/core/rigid_transform.hpp"
#include "cpatch/core/so3.hpp"
#include "cpatch/core/types.hpp"

namespace cpatch::sim {

/// A rotation whose third column is `z_axis` (normalised) and whose first
/// column is `x_hint` made orthogonal to it (any perpendicular direction when
/// the hint is parallel to the axis). Preconditions: z_axis != 0.
inline Mat3d frame_with_z(const Vec3d& z_axis, const Vec3d& x_hint = Vec3d::UnitX()) {
  const Vec3d z = z_axis.normalized();
  Vec3d x = x_hint - x_hint.dot(z) * z;
  if (x.squaredNorm() < 1e-12) {
    const Vec3d other = std::abs(z.x()) < 0.9 ? Vec3d::UnitX() : Vec3d::UnitY();
    x = other - other.dot(z) * z;
  }
  x.normalize();
  Mat3d R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return R;
}

/// The pose with origin `origin` and local z along `z_axis`.
inline RigidTransformd pose_z_along(const Vec3d& origin, const Vec3d& z_axis, const Vec3d& x_hint = Vec3d::UnitX()) {
  return {frame_with_z(z_axis, x_hint), origin};
}

/// A pose from a translation only.
inline RigidTransformd translation(const Vec3d& origin) { return {Mat3d::Identity(), origin}; }

/// Rotation by `angle_rad` about the unit `axis`.
inline Mat3d rotation_about(const Vec3d& axis, double angle_rad) { return so3_exp<double>(axis.normalized() * angle_rad); }

/// T_world_sensor of a sensor at `eye` looking at `target`, with the image's
/// "up" (-y of the sensor) as close to `up` as possible.
/// Preconditions: eye != target and (target - eye) not parallel to up.
inline RigidTransformd look_at(const Vec3d& eye, const Vec3d& target, const Vec3d& up = Vec3d::UnitZ()) {
  const Vec3d z = (target - eye).normalized();
  Vec3d x = z.cross(up);
  if (x.squaredNorm() < 1e-12) x = z.cross(std::abs(z.x()) < 0.9 ? Vec3d::UnitX() : Vec3d::UnitY());
  x.normalize();
  Mat3d R;
  R.col(0) = x;
  R.col(1) = z.cross(x);  // image down
  R.col(2) = z;
  return {R, eye};
}

/// True when T holds finite numbers and an orthonormal, right-handed rotation.
inline bool is_rigid(const RigidTransformd& T, double tol = 1e-6) {
  if (!T.rotation.allFinite() || !T.translation.allFinite()) return false;
  if ((T.rotation.transpose() * T.rotation - Mat3d::Identity()).cwiseAbs().maxCoeff() > tol) return false;
  return T.rotation.determinant() > 0.0;
}

}  // namespace cpatch::sim
