#pragma once
/// \file
/// Rotation-vector (axis * angle) parameterisation of SO(3): the exponential
/// and logarithm maps used by the patch pose and by the fitter.

#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cpatch/core/types.hpp"

namespace cpatch {

/// The skew-symmetric matrix [v]x with [v]x w = v x w.
template <typename S>
Mat3<S> skew(const Vec3<S>& v) {
  Mat3<S> m;
  m << S(0), -v.z(), v.y(), v.z(), S(0), -v.x(), -v.y(), v.x(), S(0);
  return m;
}

/// Rodrigues' formula R = exp([r]x). Uses the Taylor series below a small
/// angle so that the result stays exact (to rounding) for |r| -> 0.
template <typename S>
Mat3<S> so3_exp(const Vec3<S>& r) {
  const S theta2 = r.squaredNorm();
  S a, b;  // R = I + a [r]x + b [r]x^2
  if (theta2 < S(1e-8)) {
    a = S(1) - theta2 / S(6);
    b = S(0.5) - theta2 / S(24);
  } else {
    const S theta = std::sqrt(theta2);
    a = std::sin(theta) / theta;
    b = (S(1) - std::cos(theta)) / theta2;
  }
  const Mat3<S> k = skew(r);
  return Mat3<S>::Identity() + a * k + b * (k * k);
}

/// Rotation vector of a rotation matrix, with |r| in [0, pi]. Goes through
/// the unit quaternion (Shepperd's method in Eigen), which stays accurate near
/// the identity and near a half turn, where acos/asin of the trace do not.
template <typename S>
Vec3<S> so3_log(const Mat3<S>& R) {
  Eigen::Quaternion<S> q(R);
  if (q.w() < S(0)) q.coeffs() = -q.coeffs();  // the shorter way round: theta <= pi
  const S n = q.vec().norm();
  if (n == S(0)) return Vec3<S>::Zero();
  // theta = 2 atan2(|v|, w); atan2(n, w) / n has no cancellation for small n.
  return (S(2) * std::atan2(n, q.w()) / n) * q.vec();
}

/// The equivalent rotation vector with |r| <= pi (the reference
/// implementations let it grow without bound during optimisation).
template <typename S>
Vec3<S> wrap_rotation_vector(const Vec3<S>& r) {
  const S theta = r.norm();
  if (theta <= kPi<S>) return r;
  return so3_log(so3_exp(r));
}

}  // namespace cpatch
