#pragma once
/// \file
/// Fixed-size Eigen aliases used across cpatch. Every algorithm is a template
/// over the scalar type `S` (float or double); fits run in double by default,
/// storage and transport may use float.

#include <Eigen/Core>

namespace cpatch {

template <typename S> using Vec2 = Eigen::Matrix<S, 2, 1>;
template <typename S> using Vec3 = Eigen::Matrix<S, 3, 1>;
template <typename S> using Mat2 = Eigen::Matrix<S, 2, 2>;
template <typename S> using Mat3 = Eigen::Matrix<S, 3, 3>;

using Vec3f = Vec3<float>;
using Vec3d = Vec3<double>;
using Mat3f = Mat3<float>;
using Mat3d = Mat3<double>;

/// Scalar constants that do not depend on `<cmath>` macros.
template <typename S> constexpr S kPi = S(3.14159265358979323846264338327950288);

/// True when every coefficient of an Eigen expression is finite.
template <typename Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}

}  // namespace cpatch
