#pragma once
/// \file
/// The patch pose as one Ceres parameter block whose manifold steps exactly
/// as the fast solver does (detail::ParaboloidProblem::retract), so that both
/// solvers linearise the same cost in the same coordinates.
///
///     ambient  x = (qw, qx, qy, qz, cx, cy, cz): the unit quaternion of the
///              frame R (Ceres's w-first order) and the apex c [m]
///     tangent  the free entries of (dx, dy, dz, e0, e1, e2), i.e. of the
///              SurfaceModel slots 2..7 in that order:
///              R <- R exp([d]x)          rotation about the patch's own axes
///              c <- c + e0 n0            apex on the normal line (e1, e2 unused), or
///              c <- c + R (e0, e1, e2)   free apex, offsets in the patch frame
///
/// Why one block for rotation and apex: the gauge freedoms a SurfaceModel
/// holds fixed are directions of the *patch* frame (spin about the patch
/// normal, sliding along a cylinder's axis) and move with R. A
/// SubsetManifold on a separate apex block can only fix sensor-frame
/// directions, and ceres::QuaternionManifold multiplies increments on the
/// left (sensor-frame axes), so neither can say "no spin about the patch's
/// own normal".

#include <array>
#include <cmath>

#include <Eigen/Geometry>
#include <ceres/manifold.h>

#include "cpatch/core/types.hpp"
#include "cpatch/fit/fit_options.hpp"
#include "cpatch/fit/surface_model.hpp"

namespace cpatch {

namespace detail {

inline Eigen::Quaterniond quaternion_from_block(const double* x) { return {x[0], x[1], x[2], x[3]}; }

/// exp of a rotation vector as a unit quaternion (series below 1e-8 rad).
inline Eigen::Quaterniond quaternion_exp(const Vec3d& d) {
  const double theta = d.norm();
  const double s = theta > 1e-8 ? std::sin(0.5 * theta) / theta : 0.5 - theta * theta / 48.0;
  return {std::cos(0.5 * theta), s * d.x(), s * d.y(), s * d.z()};
}

/// The rotation vector of a unit quaternion (the shorter way round).
inline Vec3d quaternion_log(Eigen::Quaterniond q) {
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Vec3d v = q.vec();
  const double n = v.norm();
  return n > 1e-12 ? Vec3d(2.0 * std::atan2(n, q.w()) / n * v) : Vec3d(2.0 / q.w() * v);
}

/// L(q) with L(q) p = q * p, in (w, x, y, z) order.
inline Eigen::Matrix4d quaternion_left_matrix(const Eigen::Quaterniond& q) {
  Eigen::Matrix4d L;
  L << q.w(), -q.x(), -q.y(), -q.z(),  //
      q.x(), q.w(), -q.z(), q.y(),     //
      q.y(), q.z(), q.w(), -q.x(),     //
      q.z(), -q.y(), q.x(), q.w();
  return L;
}

}  // namespace detail

/// See the file comment. Preconditions: the quaternion part of every x is
/// unit length (Plus keeps it so); `n0` is a unit vector.
class PatchPoseManifold final : public ceres::Manifold {
 public:
  static constexpr int kAmbientSize = 7;
  /// The full tangent (dx, dy, dz, e0, e1, e2) before the free entries are picked.
  using FullTangent = Eigen::Matrix<double, 6, 1>;

  /// `free` as in SurfaceModel::free (only slots 2..7 are read); `centre`
  /// chooses what e0..e2 mean; `n0` is the normal line's direction.
  PatchPoseManifold(const std::array<bool, 8>& free, CentreMode centre, const Vec3d& n0)
      : normal_line_(centre == CentreMode::kOnNormalLine), n0_(n0) {
    for (int j = 0; j < 6; ++j) {
      const bool used = normal_line_ && j > 3 ? false : free[static_cast<std::size_t>(j + 2)];
      if (used) slots_[static_cast<std::size_t>(tangent_size_++)] = j;
    }
  }

  int AmbientSize() const override { return kAmbientSize; }
  int TangentSize() const override { return tangent_size_; }

  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    const FullTangent e = expand(delta);
    const Eigen::Quaterniond q = detail::quaternion_from_block(x);
    const Eigen::Quaterniond qn = (q * detail::quaternion_exp(e.head<3>())).normalized();
    const Vec3d c(x[4], x[5], x[6]);
    const Vec3d cn = c + (normal_line_ ? Vec3d(e[3] * n0_) : Vec3d(q.toRotationMatrix() * e.tail<3>()));
    x_plus_delta[0] = qn.w();
    x_plus_delta[1] = qn.x();
    x_plus_delta[2] = qn.y();
    x_plus_delta[3] = qn.z();
    for (int i = 0; i < 3; ++i) x_plus_delta[4 + i] = cn[i];
    return true;
  }

  /// Row-major 7 x TangentSize().
  bool PlusJacobian(const double* x, double* jacobian) const override {
    const Eigen::Matrix<double, 7, 6> J = full_plus_jacobian(x);
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> out(jacobian, 7, tangent_size_);
    for (int k = 0; k < tangent_size_; ++k) out.col(k) = J.col(slots_[static_cast<std::size_t>(k)]);
    return true;
  }

  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    const Eigen::Quaterniond qx = detail::quaternion_from_block(x), qy = detail::quaternion_from_block(y);
    FullTangent e = FullTangent::Zero();
    e.head<3>() = detail::quaternion_log(qx.conjugate() * qy);
    const Vec3d dc(y[4] - x[4], y[5] - x[5], y[6] - x[6]);
    if (normal_line_) {
      e[3] = n0_.dot(dc);
    } else {
      e.tail<3>() = qx.toRotationMatrix().transpose() * dc;
    }
    for (int k = 0; k < tangent_size_; ++k) y_minus_x[k] = e[slots_[static_cast<std::size_t>(k)]];
    return true;
  }

  /// Row-major TangentSize() x 7.
  bool MinusJacobian(const double* x, double* jacobian) const override {
    const Eigen::Quaterniond q = detail::quaternion_from_block(x);
    Eigen::Matrix<double, 6, 7> J = Eigen::Matrix<double, 6, 7>::Zero();
    // log(q^-1 y) ~ 2 vec(q^-1 y) near y = q, linear in y.
    J.block<3, 4>(0, 0) = 2.0 * detail::quaternion_left_matrix(q.conjugate()).bottomRows<3>();
    if (normal_line_) {
      J.block<1, 3>(3, 4) = n0_.transpose();
    } else {
      J.block<3, 3>(3, 4) = q.toRotationMatrix().transpose();
    }
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> out(jacobian, tangent_size_, 7);
    for (int k = 0; k < tangent_size_; ++k) out.row(k) = J.row(slots_[static_cast<std::size_t>(k)]);
    return true;
  }

  /// d Plus(x, e) / d e at e = 0 for the full tangent (all six entries, the
  /// masked ones included; e1, e2 have zero columns on the normal line).
  Eigen::Matrix<double, 7, 6> full_plus_jacobian(const double* x) const {
    const Eigen::Quaterniond q = detail::quaternion_from_block(x);
    Eigen::Matrix<double, 7, 6> J = Eigen::Matrix<double, 7, 6>::Zero();
    J.block<4, 3>(0, 0) = 0.5 * detail::quaternion_left_matrix(q).rightCols<3>();  // q * (0, d/2)
    if (normal_line_) {
      J.block<3, 1>(4, 3) = n0_;
    } else {
      J.block<3, 3>(4, 3) = q.toRotationMatrix();
    }
    return J;
  }

 private:
  FullTangent expand(const double* delta) const {
    FullTangent e = FullTangent::Zero();
    for (int k = 0; k < tangent_size_; ++k) e[slots_[static_cast<std::size_t>(k)]] = delta[k];
    return e;
  }

  bool normal_line_;
  Vec3d n0_;
  std::array<int, 6> slots_{};
  int tangent_size_ = 0;
};

/// The pose block of a state (apex relative to the point set's origin).
inline void pose_block_from_state(const Mat3d& R, const Vec3d& apex, double* pose) {
  const Eigen::Quaterniond q = Eigen::Quaterniond(R).normalized();
  pose[0] = q.w();
  pose[1] = q.x();
  pose[2] = q.y();
  pose[3] = q.z();
  for (int i = 0; i < 3; ++i) pose[4 + i] = apex[i];
}

inline void state_from_pose_block(const double* pose, Mat3d& R, Vec3d& apex) {
  R = detail::quaternion_from_block(pose).normalized().toRotationMatrix();
  apex = Vec3d(pose[4], pose[5], pose[6]);
}

}  // namespace cpatch
