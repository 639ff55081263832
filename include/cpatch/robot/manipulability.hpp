#pragma once
/// \file
/// Manipulability measures of a Jacobian: the volume of the force
/// manipulability ellipsoid (the paper's Step 13, Eq. 3) and Yoshikawa's
/// measure.
///
/// Derivation. A wrench f at the tool origin is balanced by the joint
/// torques tau = J^T f. The forces that cost at most unit torque norm,
/// ||tau||^2 = f^T (J J^T) f <= 1 (Eq. 3), form an ellipsoid. With
/// J J^T = U diag(sigma_i^2) U^T (sigma_i the singular values of J) its
/// principal axes are the u_i and its semi-axes 1 / sigma_i, so its volume is
///   V_force = V_k prod_i (1 / sigma_i) = V_k / sqrt(det(J J^T)),
/// with V_k the volume of the unit k-ball (4 pi / 3 for k = 3). The velocity
/// ellipsoid {J qdot : ||qdot|| <= 1} has semi-axes sigma_i and volume
/// V_k w, where w = sqrt(det(J J^T)) is Yoshikawa's measure: the two
/// rank configurations in opposite orders (V_force = V_k^2 / V_velocity).
/// A large force ellipsoid means small joint torques produce large forces.
///
/// Which rows. For the valve-turning hand the natural choice is the
/// translational 3 x n block J_v (JacobianPart::kTranslational, the default):
/// - the task is a force at the hand, tangential to the rim (the valve torque
///   is the rim radius times that force); a soft hand transmits moments poorly;
/// - the 6-D ellipsoid multiplies force axes [N] with moment axes [N m], so a
///   large moment capability of the wrist can hide a poor force capability,
///   at an exchange rate set by the choice of units; J_v's ellipsoid has one unit;
/// - J_v depends on the reference point, which is the tool origin: put the tool
///   frame at the contact (palm centre) and J_v measures force exactly there
///   (the full 6-D determinant does not depend on the reference point at all).
/// The measures do not depend on the frame the Jacobian is expressed in
/// (det(R G R^T) = det G), so sensor- or base-frame Jacobians give the same
/// numbers.
///
/// Caveat: V_force grows without bound as J_v loses rank (an outstretched
/// arm holds any force along itself but cannot move along it). Selecting the
/// patch with the largest V_force therefore favours poses near the workspace
/// boundary; `inverse_condition` or `force_transmission_ratio` along the rim
/// tangent are the tools to guard against that.

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "cpatch/core/types.hpp"
#include "cpatch/robot/jacobian.hpp"

namespace cpatch {

enum class JacobianPart {
  kTranslational,  ///< rows 0-2: forces at the tool origin (default)
  kRotational,     ///< rows 3-5: moments
  kFull,           ///< all 6 rows: wrenches
};

struct Manipulability {
  double yoshikawa = 0.0;               ///< w = sqrt(det(J J^T)); 0 when rank-deficient
  double force_ellipsoid_volume = 0.0;  ///< V_k / w; +inf when rank-deficient
  double inverse_condition = 0.0;       ///< sigma_min / sigma_max in [0, 1]; 0 when rank-deficient
};

namespace detail {

/// Volume of the unit k-ball, pi^(k/2) / Gamma(k/2 + 1).
inline double unit_ball_volume(int k) {
  return std::pow(kPi<double>, 0.5 * k) / std::tgamma(0.5 * k + 1.0);
}

/// The measures from the eigenvalues sigma_i^2 of the Gram matrix J J^T.
/// Eigenvalues below 64 eps lambda_max are rounding noise of the eigen
/// solver (its absolute accuracy is ~eps lambda_max) and count as zero: the
/// matrix is rank-deficient.
template <typename Vec>
Manipulability manipulability_from_eigenvalues(const Vec& gram_eigenvalues) {
  const int k = static_cast<int>(gram_eigenvalues.size());
  const double lmax = std::max(gram_eigenvalues.maxCoeff(), 0.0);
  const double lmin = gram_eigenvalues.minCoeff();
  Manipulability m;
  if (!(lmax > 0.0) || lmin <= 64.0 * std::numeric_limits<double>::epsilon() * lmax) {
    m.force_ellipsoid_volume = std::numeric_limits<double>::infinity();
    return m;
  }
  m.yoshikawa = std::sqrt(gram_eigenvalues.prod());
  m.force_ellipsoid_volume = unit_ball_volume(k) / m.yoshikawa;
  m.inverse_condition = std::sqrt(lmin / lmax);
  return m;
}

}  // namespace detail

/// The measures of any k x n matrix with 1 <= k <= 6 (e.g. J.topRows(2) for a
/// planar arm; std::invalid_argument otherwise). Rank below k gives
/// yoshikawa 0 and an infinite force volume.
template <typename Derived>
Manipulability manipulability_of(const Eigen::MatrixBase<Derived>& J_rows) {
  static_assert(Derived::RowsAtCompileTime == Eigen::Dynamic || Derived::RowsAtCompileTime <= 6,
                "at most 6 rows");
  if (J_rows.rows() < 1 || J_rows.rows() > 6) {
    throw std::invalid_argument("manipulability_of needs 1 to 6 rows, got " + std::to_string(J_rows.rows()));
  }
  if constexpr (Derived::RowsAtCompileTime == 3) {
    const Mat3d G = J_rows * J_rows.transpose();
    Eigen::SelfAdjointEigenSolver<Mat3d> es;
    es.computeDirect(G, Eigen::EigenvaluesOnly);
    return detail::manipulability_from_eigenvalues(es.eigenvalues());
  } else {
    using Gram = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, 6, 6>;
    const Gram G = J_rows * J_rows.transpose();
    Eigen::SelfAdjointEigenSolver<Gram> es(G, Eigen::EigenvaluesOnly);
    return detail::manipulability_from_eigenvalues(es.eigenvalues());
  }
}

/// The measures of one part of a geometric Jacobian (see the file comment).
inline Manipulability manipulability(const Jacobian& J, JacobianPart part = JacobianPart::kTranslational) {
  switch (part) {
    case JacobianPart::kTranslational: return manipulability_of(J.topRows<3>());
    case JacobianPart::kRotational: return manipulability_of(J.bottomRows<3>());
    case JacobianPart::kFull: break;
  }
  return manipulability_of(J);
}

/// Radius of the translational force ellipsoid along the unit direction u
/// (in the Jacobian's frame): the force per unit joint-torque norm the hand
/// can push with along u, 1 / ||J_v^T u|| [N / (N m)]; +inf when no joint
/// torque is needed (u in the null space of J_v^T). For valve turning, u is
/// the rim tangent at the grasp.
inline double force_transmission_ratio(const Jacobian& J, const Vec3d& u) {
  const Mat3d G = J.topRows<3>() * J.topRows<3>().transpose();
  const double n2 = u.dot(G * u);  // ||J_v^T u||^2
  return n2 > 0.0 ? 1.0 / std::sqrt(n2) : std::numeric_limits<double>::infinity();
}

}  // namespace cpatch
