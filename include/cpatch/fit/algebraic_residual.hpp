#pragma once
/// \file
/// The weighted algebraic residual of one point, generic over the scalar so
/// that Ceres autodiff (Jets) and the tests evaluate exactly what the fast
/// solver minimises.
///
/// For a point q with covariance Sigma, a frame R, an apex c and K = diag(k):
///
///     q_l = R^T (q - c)                         point in the patch frame
///     f   = q_l^T K q_l - 2 z_l                 implicit surface value (eq. 1 of the paper)
///     g   = R (2 (K q_l - e_z))                 gradient of f w.r.t. q, sensor frame
///     r   = f / sqrt(g^T Sigma g)               first-order standardisation
///
/// r is dimensionless (a Sampson distance in sigmas), so the cost sum r^2 is
/// a chi-square and (J^T J)^-1 is the parameter covariance.

#include <cmath>

#include <Eigen/Core>

namespace cpatch {

/// r for one point. `k` = (kx, ky, kz), `R` the frame, `c` the apex, all in
/// the same frame as `q` and `sigma`. T may be a Ceres Jet; P is plain.
template <typename T, typename P>
T weighted_algebraic_residual(const Eigen::Matrix<T, 3, 1>& k, const Eigen::Matrix<T, 3, 3>& R,
                              const Eigen::Matrix<T, 3, 1>& c, const Eigen::Matrix<P, 3, 1>& q,
                              const Eigen::Matrix<P, 3, 3>& sigma) {
  using std::sqrt;
  const Eigen::Matrix<T, 3, 1> d = q.template cast<T>() - c;
  const Eigen::Matrix<T, 3, 1> ql = R.transpose() * d;
  const T f = k(0) * ql(0) * ql(0) + k(1) * ql(1) * ql(1) + k(2) * ql(2) * ql(2) - T(2) * ql(2);
  const Eigen::Matrix<T, 3, 1> gl(T(2) * k(0) * ql(0), T(2) * k(1) * ql(1), T(2) * k(2) * ql(2) - T(2));
  const Eigen::Matrix<T, 3, 1> gs = R * gl;
  const T var = gs.dot(sigma.template cast<T>() * gs);
  return f / sqrt(var);
}

}  // namespace cpatch
