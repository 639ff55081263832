#pragma once
/// \file
/// Weighted plane initialisation (step 2 of the fit): the weighted centroid
/// and the eigenvector with the smallest eigenvalue of the weighted scatter
/// matrix (less the anisotropic part of the points' mean covariance where
/// that is large), oriented toward the viewpoint.

#include <algorithm>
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
  // One pass over SIMD blocks for the weighted first and second moments
  // about the current origin (a point of the set, so the second moments
  // about the mean lose no precision to cancellation).
  constexpr int L = detail::simd_lanes<S>();
  using V = Eigen::Array<S, L, 1>;
  V acc[10];
  for (auto& a : acc) a.setZero();
  for (int b = 0; b < set.padded_size(); b += L) {
    const V w = V::Map(set.valid.data() + b) /
                (V::Map(set.sxx.data() + b) + V::Map(set.syy.data() + b) + V::Map(set.szz.data() + b));
    const V x = V::Map(set.x.data() + b), y = V::Map(set.y.data() + b), z = V::Map(set.z.data() + b);
    const V wx = w * x, wy = w * y, wz = w * z;
    acc[0] += w;
    acc[1] += wx;
    acc[2] += wy;
    acc[3] += wz;
    acc[4] += wx * x;
    acc[5] += wy * y;
    acc[6] += wz * z;
    acc[7] += wx * y;
    acc[8] += wx * z;
    acc[9] += wy * z;
  }
  // The weighted mean covariance, from at most 16 points spread through
  // the set: a sensor's covariances change slowly over a hand-sized patch,
  // and a full pass cost 6 % of a 200-point fit.
  Mat3<S> noise = Mat3<S>::Zero();
  S noise_w = S(0);
  const int stride = std::max(1, set.size / 16);
  for (int k = 0; k < set.size; k += stride) {
    const Mat3<S> c = set.covariance(k);
    const S w = set.valid[k] / c.trace();
    noise += w * c;
    noise_w += w;
  }
  S sum[10];
  for (int k = 0; k < 10; ++k) sum[k] = acc[k].sum();
  const S wsum = sum[0];
  const Vec3<S> mean(sum[1] / wsum, sum[2] / wsum, sum[3] / wsum);
  Mat3<S> scatter;
  scatter(0, 0) = sum[4] / wsum - mean.x() * mean.x();
  scatter(1, 1) = sum[5] / wsum - mean.y() * mean.y();
  scatter(2, 2) = sum[6] / wsum - mean.z() * mean.z();
  scatter(0, 1) = scatter(1, 0) = sum[7] / wsum - mean.x() * mean.y();
  scatter(0, 2) = scatter(2, 0) = sum[8] / wsum - mean.x() * mean.z();
  scatter(1, 2) = scatter(2, 1) = sum[9] / wsum - mean.y() * mean.z();
  recentre(set, Vec3<S>(set.origin + mean));

  Eigen::SelfAdjointEigenSolver<Mat3<S>> eig;
  eig.computeDirect(scatter);
  const Vec3<S> ev = eig.eigenvalues().cwiseMax(S(0));  // ascending
  plane.centroid = set.origin;
  Vec3<S> normal = eig.eigenvectors().col(0).normalized();
  Vec3<S> major = eig.eigenvectors().col(2).normalized();
  plane.variances = Vec3<S>(ev[2], ev[1], ev[0]);
  // The scatter is the surface's spread plus the noise's, and a range
  // sensor's noise runs along its rays. Where that noise rivals the patch's
  // width, the scatter's least direction lies across the patch, in the
  // image plane, and LM starts from a patch seen edge-on. The axes then
  // come from the scatter less the mean covariance's anisotropic part (the
  // isotropic part moves no axis). On a 3.6 cm wide tube under 1.5 cm of
  // depth noise, 19 of 40 fits ended with the normal within 25 deg from the
  // scatter's own axes, 39 from these (tests/fit/patch_fitter_test.cpp).
  // Below a twentieth of the middle spread the correction could turn a
  // well-separated normal by about that many radians, which LM takes out:
  // the second eigensolve is then skipped (done always, it cost 6 % of a
  // 50-point fit). The variances and the degeneracy tests stay on the
  // scatter: they are about the points.
  noise /= noise_w;
  noise.diagonal().array() -= noise.trace() / S(3);
  const bool corrected = noise.norm() > S(0.05) * ev[1];
  if (corrected) {
    Eigen::SelfAdjointEigenSolver<Mat3<S>> axes;
    axes.computeDirect(Mat3<S>(scatter - noise));
    normal = axes.eigenvectors().col(0).normalized();
    major = axes.eigenvectors().col(2).normalized();
  }
  if (normal.dot(viewpoint - plane.centroid) < S(0)) normal = -normal;
  major = (major - major.dot(normal) * normal).normalized();
  plane.frame.col(0) = major;
  plane.frame.col(1) = normal.cross(major);
  plane.frame.col(2) = normal;
  if (corrected) plane.variances = (plane.frame.transpose() * scatter * plane.frame).diagonal().cwiseMax(S(0));

  const S scale = set.origin.norm() + S(1);
  const S tiny = S(100) * Eigen::NumTraits<S>::epsilon() * scale;
  if (!(std::sqrt(ev[2]) > tiny)) return PlaneDegeneracy::kCoincident;
  if (!(std::sqrt(ev[1]) > min_spread_ratio * std::sqrt(ev[2]) && std::sqrt(ev[1]) > tiny)) {
    return PlaneDegeneracy::kCollinear;
  }
  return PlaneDegeneracy::kNone;
}

}  // namespace cpatch
