#pragma once
// Samples of known patches for tests and benchmarks: points drawn uniformly
// inside the bound, lifted to the surface, optionally perturbed with noise
// drawn from a sensor model's covariance. Deterministic from the seed on
// every platform (own normal variates, not std::normal_distribution).

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Cholesky>

#include "cpatch/core/patch.hpp"
#include "cpatch/sensor/range_error_model.hpp"

namespace cpatch::testing {

/// Standard normal variates by Box-Muller on a 64-bit Mersenne twister.
class NormalSource {
 public:
  explicit NormalSource(std::uint64_t seed) : rng_(seed) {}
  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = 0;
    while (u1 <= 1e-300) u1 = uniform();
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * M_PI * u2);
  }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }

 private:
  std::mt19937_64 rng_;
  double spare_ = 0;
  bool has_spare_ = false;
};

struct PatchSamples {
  std::vector<Vec3d> points;
  std::vector<Mat3d> covariances;
};

/// Points on a (2m+1)^2 grid over the bound's extent box, clipped to the
/// bound: symmetric about the apex, so the centroid lies on the patch axis
/// and the normal-line fit can recover the patch exactly.
inline std::vector<Vec3d> grid_samples(const Patchd& patch, int m) {
  Vec2<double> lo = Vec2<double>::Zero(), hi = Vec2<double>::Zero();
  patch.bound().extent(lo, hi);
  std::vector<Vec3d> out;
  for (int i = -m; i <= m; ++i) {
    for (int j = -m; j <= m; ++j) {
      const double x = hi.x() * i / m, y = hi.y() * j / m;
      if (patch.bound().contains(x, y)) out.push_back(patch.point_at(x, y));
    }
  }
  return out;
}

/// n points uniform over the bound (by rejection in its extent box), on the
/// surface, in the sensor frame; with `noise`, each point is moved by a draw
/// from N(0, Sigma(p)) of the sensor model, and its covariance recorded.
inline PatchSamples sample_patch(const Patchd& patch, int n, std::uint64_t seed, const SensorModel* noise = nullptr) {
  NormalSource normal(seed);
  Vec2<double> lo = Vec2<double>::Zero(), hi = Vec2<double>::Zero();
  patch.bound().extent(lo, hi);
  PatchSamples s;
  while (static_cast<int>(s.points.size()) < n) {
    const double x = lo.x() + (hi.x() - lo.x()) * normal.uniform();
    const double y = lo.y() + (hi.y() - lo.y()) * normal.uniform();
    if (!patch.bound().contains(x, y)) continue;
    const Vec3d p = patch.point_at(x, y);
    if (!p.allFinite()) continue;
    if (noise) {
      const Mat3d c = covariance<double>(*noise, p);
      const Mat3d L = c.llt().matrixL();
      s.points.push_back(p + L * Vec3d(normal(), normal(), normal()));
      s.covariances.push_back(c);
    } else {
      s.points.push_back(p);
      s.covariances.push_back(Mat3d::Identity() * 1e-6);
    }
  }
  return s;
}

/// The benchmark and accuracy reference of the issue: an ellipse-bounded
/// elliptic paraboloid of radius 4 cm, k = (8, 20) 1/m, about 1 m in front
/// of the sensor and tilted toward it.
inline Patchd reference_patch() {
  // A half turn about y puts the normal toward the sensor; then a moderate tilt.
  const Mat3d R = so3_exp(Vec3d(0.35, -0.25, 0.6)) * Mat3d(Vec3d(-1, 1, -1).asDiagonal());
  return Patchd(Surface<double>::elliptic_paraboloid(8, 20), Bound<double>::ellipse(0.04, 0.04),
                RigidTransformd{R, Vec3d(0.05, -0.03, 1.0)});
}

/// The fit benchmarks' data (BM_Fit, BM_FitValidate and every peer): `count`
/// neighbourhoods of n points on reference_patch() with Kinect noise and
/// covariances at about 1 m, seeds 100, 101, ..., so that all of them fit the
/// same points, cycled so that the branch predictor cannot learn one.
inline std::vector<PatchSamples> reference_neighbourhoods(int n, int count = 64) {
  const SensorModel kinect = DisparityRangeError::kinect();
  std::vector<PatchSamples> v;
  v.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) v.push_back(sample_patch(reference_patch(), n, 100 + static_cast<std::uint64_t>(i), &kinect));
  return v;
}

}  // namespace cpatch::testing
