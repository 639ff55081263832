#pragma once
/// \file
/// First and second moments of a point set, accumulated in double, and the
/// least-squares plane they give (centroid + eigenvector of the smallest
/// eigenvalue of the scatter matrix). Used for normals, plane refinement
/// and the circle's plane.

#include <cstddef>

#include <Eigen/Eigenvalues>

#include "cpatch/core/types.hpp"

namespace cpatch {

struct PointMoments {
  double count = 0;
  Vec3d sum = Vec3d::Zero();
  /// The six distinct entries of sum of p p^T (xx, xy, xz, yy, yz, zz):
  /// the matrix is symmetric, so accumulating the other three would only
  /// repeat the same products.
  double xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;

  template <typename S>
  void add(const Vec3<S>& p) {
    const double x = double(p.x()), y = double(p.y()), z = double(p.z());
    count += 1;
    sum += Vec3d(x, y, z);
    xx += x * x;
    xy += x * y;
    xz += x * z;
    yy += y * y;
    yz += y * z;
    zz += z * z;
  }
  Vec3d centroid() const { return sum / count; }
  /// Sum of p p^T.
  Mat3d outer() const {
    Mat3d m;
    m << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    return m;
  }
  /// Scatter about the centroid divided by the count (requires count > 0).
  Mat3d covariance() const {
    const Vec3d c = centroid();
    return outer() / count - c * c.transpose();
  }
};

/// Eigen-decomposition of a point set's covariance: eigenvalues ascending.
struct PrincipalAxes {
  Vec3d centroid = Vec3d::Zero();
  Vec3d eigenvalues = Vec3d::Zero();  ///< ascending [m^2]
  Mat3d axes = Mat3d::Identity();     ///< column k = eigenvector of eigenvalues[k]

  /// The least-squares plane normal (smallest eigenvalue), unit, sign arbitrary.
  Vec3d normal() const { return axes.col(0); }
  /// Surface variation lambda0 / (lambda0 + lambda1 + lambda2) in [0, 1/3].
  double curvature() const {
    const double t = eigenvalues.sum();
    return t > 0 ? eigenvalues[0] / t : 0.0;
  }
};

/// Preconditions: m.count >= 1.
inline PrincipalAxes principal_axes(const PointMoments& m) {
  PrincipalAxes pa;
  pa.centroid = m.centroid();
  // Shift-free covariance is fine at sensor scales (metres) in double.
  Eigen::SelfAdjointEigenSolver<Mat3d> es;
  es.computeDirect(m.covariance());
  pa.eigenvalues = es.eigenvalues();
  pa.axes = es.eigenvectors();
  return pa;
}

}  // namespace cpatch
