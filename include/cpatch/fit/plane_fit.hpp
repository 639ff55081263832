#pragma once
/// \file
/// Weighted plane initialisation (step 2 of the fit): the weighted centroid
/// and the eigenvector of the weighted scatter matrix with the smallest
/// eigenvalue, oriented toward the viewpoint.

#include <cmath>

#include <Eigen/Eigenvalues>

#include "cpatch/fit/point_set.hpp"

namespace cpatch {

template <typename S>
struct PlaneEstimate {
  Vec3<S> centroid = Vec3<S>::Zero();  ///< weighted centroid, sensor frame [m]
  /// Columns: major in-plane axis, minor in-plane axis, normal (toward the
  /// viewpoint). Right-handed.
  Mat3<S> frame = Mat3<S>::Identity();
  Vec3<S> variances = Vec3<S>::Zero();  ///< weighted variances along the columns of frame, [m^2]
  Vec3<S> normal() const { return frame.col(2); }
};

enum class PlaneDegeneracy { kNone, kCoincident, kCollinear };

/// Fits the plane to `set` with weights 1 / trace(Sigma_i) and re-centres
/// the set on the weighted centroid. Returns the degeneracy it found:
/// coincident points (all spread below ~100 ulps of the coordinates) or
/// collinear ones (second spread below `min_spread_ratio` times the first).
template <typename S>
PlaneDegeneracy fit_weighted_plane(PointSet<S>& set, const Vec3<S>& viewpoint, S min_spread_ratio,
                                   PlaneEstimate<S>& plane) {
  const int n = set.size;
  const auto w = (S(1) / (set.sxx.head(n) + set.syy.head(n) + set.szz.head(n))).eval();
  const S wsum = w.sum();
  const Vec3<S> mean((w * set.x.head(n)).sum() / wsum, (w * set.y.head(n)).sum() / wsum,
                     (w * set.z.head(n)).sum() / wsum);
  recentre(set, Vec3<S>(set.origin + mean));
  const auto x = set.x.head(n), y = set.y.head(n), z = set.z.head(n);
  Mat3<S> scatter;
  scatter(0, 0) = (w * x * x).sum();
  scatter(1, 1) = (w * y * y).sum();
  scatter(2, 2) = (w * z * z).sum();
  scatter(0, 1) = scatter(1, 0) = (w * x * y).sum();
  scatter(0, 2) = scatter(2, 0) = (w * x * z).sum();
  scatter(1, 2) = scatter(2, 1) = (w * y * z).sum();
  scatter /= wsum;

  Eigen::SelfAdjointEigenSolver<Mat3<S>> eig;
  eig.computeDirect(scatter);
  const Vec3<S> ev = eig.eigenvalues().cwiseMax(S(0));  // ascending
  plane.centroid = set.origin;
  Vec3<S> normal = eig.eigenvectors().col(0).normalized();
  Vec3<S> major = eig.eigenvectors().col(2).normalized();
  if (normal.dot(viewpoint - plane.centroid) < S(0)) normal = -normal;
  major = (major - major.dot(normal) * normal).normalized();
  plane.frame.col(0) = major;
  plane.frame.col(1) = normal.cross(major);
  plane.frame.col(2) = normal;
  plane.variances = Vec3<S>(ev[2], ev[1], ev[0]);

  const S scale = set.origin.norm() + S(1);
  const S tiny = S(100) * Eigen::NumTraits<S>::epsilon() * scale;
  if (!(std::sqrt(ev[2]) > tiny)) return PlaneDegeneracy::kCoincident;
  if (!(std::sqrt(ev[1]) > min_spread_ratio * std::sqrt(ev[2]) && std::sqrt(ev[1]) > tiny)) {
    return PlaneDegeneracy::kCollinear;
  }
  return PlaneDegeneracy::kNone;
}

}  // namespace cpatch
