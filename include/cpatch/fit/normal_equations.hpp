#pragma once
/// \file
/// The Gauss-Newton normal equations a residual evaluation accumulates.

#include <Eigen/Core>

namespace cpatch {

template <typename S, int P>
struct NormalEquations {
  Eigen::Matrix<S, P, P> jtj = Eigen::Matrix<S, P, P>::Zero();
  Eigen::Matrix<S, P, 1> jtr = Eigen::Matrix<S, P, 1>::Zero();
  S cost = S(0);  ///< sum of rho(r_i^2)
};

}  // namespace cpatch
