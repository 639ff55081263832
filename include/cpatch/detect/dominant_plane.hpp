#pragma once
/// \file
/// The dominant plane of an organized cloud (table, wall, floor): RANSAC on
/// a subsampled grid, then least-squares refinement, then one pass at full
/// resolution to count inliers (paper, Method III, after Rusu et al.).
///
/// Robust and fast because
/// - hypotheses are scored on a fixed random subset of `score_points`
///   sampled points (a 1000-point score estimates the inlier fraction to a
///   few percent, which is all the comparison between hypotheses needs);
/// - the inlier band grows with depth like the sensor's noise:
///   band(z) = distance_threshold + distance_per_metre2 * z^2;
/// - the winner is refined by repeated inlier selection and PCA on every
///   `sample_step`-th pixel, so outliers of the first guess do not bias it;
/// - the iteration count adapts to the inlier fraction found so far.
///
/// The returned normal points toward the sensor (the origin).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cpatch/cloud/detail/random.hpp"
#include "cpatch/cloud/organized_view.hpp"
#include "cpatch/cloud/point_moments.hpp"
#include "cpatch/core/span.hpp"
#include "cpatch/detect/minimal_samples.hpp"
#include "cpatch/detect/shapes.hpp"

namespace cpatch {

struct DominantPlaneOptions {
  float distance_threshold = 0.008f;   ///< inlier band at z = 0 [m] (> 0)
  float distance_per_metre2 = 0.004f;  ///< growth of the band with z^2 [1/m] (>= 0)
  int sample_step = 4;                 ///< RANSAC and refinement use every sample_step-th pixel in u and v (>= 1)
  int score_points = 1000;             ///< hypotheses are scored on this many sampled points (>= 10)
  int max_iterations = 500;            ///< RANSAC hypotheses at most (>= 1)
  double confidence = 0.999;           ///< stop when a better plane is this unlikely to exist, in (0, 1)
  int refine_iterations = 3;           ///< inlier re-selection + PCA rounds (>= 0)
  std::size_t min_inliers = 1000;      ///< fewer full-resolution inliers: kNoPlane (>= 3)
  std::uint64_t seed = 1;              ///< RANSAC random seed (results are deterministic)

  bool validate(std::string* why = nullptr) const {
    auto fail = [&](const std::string& m) {
      if (why) *why = "DominantPlaneOptions." + m;
      return false;
    };
    if (!(std::isfinite(distance_threshold) && distance_threshold > 0))
      return fail("distance_threshold = " + std::to_string(distance_threshold) + ", expected > 0");
    if (!(std::isfinite(distance_per_metre2) && distance_per_metre2 >= 0))
      return fail("distance_per_metre2 = " + std::to_string(distance_per_metre2) + ", expected >= 0");
    if (sample_step < 1) return fail("sample_step = " + std::to_string(sample_step) + ", expected >= 1");
    if (score_points < 10) return fail("score_points = " + std::to_string(score_points) + ", expected >= 10");
    if (max_iterations < 1) return fail("max_iterations = " + std::to_string(max_iterations) + ", expected >= 1");
    if (!(confidence > 0 && confidence < 1)) return fail("confidence = " + std::to_string(confidence) + ", expected in (0, 1)");
    if (refine_iterations < 0) return fail("refine_iterations = " + std::to_string(refine_iterations) + ", expected >= 0");
    if (min_inliers < 3) return fail("min_inliers = " + std::to_string(min_inliers) + ", expected >= 3");
    return true;
  }

  /// Inlier band at depth z [m].
  float band(float z) const { return distance_threshold + distance_per_metre2 * z * z; }
};

enum class PlaneStatus { kOk, kInvalidOptions, kNotOrganized, kMaskSizeMismatch, kTooFewPoints, kNoPlane };

inline const char* to_string(PlaneStatus s) {
  switch (s) {
    case PlaneStatus::kOk: return "ok";
    case PlaneStatus::kInvalidOptions: return "invalid_options";
    case PlaneStatus::kNotOrganized: return "not_organized";
    case PlaneStatus::kMaskSizeMismatch: return "mask_size_mismatch";
    case PlaneStatus::kTooFewPoints: return "too_few_points";
    case PlaneStatus::kNoPlane: return "no_plane";
  }
  return "unknown";
}

struct DominantPlaneResult {
  PlaneStatus status = PlaneStatus::kOk;
  std::string message;           ///< one line; empty on success
  Plane3d plane{};               ///< normal toward the sensor
  std::size_t inliers = 0;       ///< full-resolution points within the band
  std::size_t valid_points = 0;  ///< full-resolution valid (and unmasked) points
  double rms_distance = 0;       ///< RMS distance of the inliers to the plane [m]
  int iterations = 0;            ///< RANSAC hypotheses drawn
  bool ok() const { return status == PlaneStatus::kOk; }
};

namespace detail {

/// Least-squares plane of the points of `pts` within the band of `plane`.
inline bool refine_plane(const std::vector<Vec3f>& pts, const DominantPlaneOptions& o, Plane3d* plane) {
  PointMoments m;
  for (const Vec3f& p : pts) {
    if (std::abs(plane->signed_distance(p.cast<double>())) <= o.band(p.z())) m.add(p);
  }
  if (m.count < 3) return false;
  const PrincipalAxes pa = principal_axes(m);
  plane->normal = pa.normal();
  plane->offset = -plane->normal.dot(pa.centroid);
  return true;
}

inline std::size_t count_in_band(const std::vector<Vec3f>& pts, const DominantPlaneOptions& o, const Plane3d& plane) {
  const Vec3f n = plane.normal.cast<float>();
  const float d = float(plane.offset);
  std::size_t k = 0;
  for (const Vec3f& p : pts) k += std::abs(n.dot(p) + d) <= o.band(p.z()) ? 1 : 0;
  return k;
}

/// RANSAC over `samples` scored on `score`; returns false when no hypothesis exists.
inline bool ransac_plane(const std::vector<Vec3f>& samples, const std::vector<Vec3f>& score,
                         const DominantPlaneOptions& o, Plane3d* best, int* iterations) {
  SplitMix64 rng(o.seed);
  const auto n = static_cast<std::uint32_t>(samples.size());
  std::size_t best_count = 0;
  double needed = o.max_iterations;
  int it = 0;
  for (; it < o.max_iterations && it < needed; ++it) {
    Plane3d h;
    const Vec3d p0 = samples[rng.below(n)].cast<double>(), p1 = samples[rng.below(n)].cast<double>(),
                p2 = samples[rng.below(n)].cast<double>();
    if (!plane_through(p0, p1, p2, &h)) continue;
    const std::size_t c = count_in_band(score, o, h);
    if (c <= best_count) continue;
    best_count = c;
    *best = h;
    const double w = double(c) / double(score.size());
    const double miss = 1.0 - w * w * w;  // P(a sample is not all inliers)
    needed = miss <= 0 ? 0 : std::log(1.0 - o.confidence) / std::log(std::max(miss, 1e-12));
  }
  *iterations = it;
  return best_count > 0;
}

/// The usable pixels (valid, and unmasked when a mask is given) of the
/// sample grid (every `step`-th pixel in u and v), in grid order.
inline void grid_samples(const OrganizedView& view, int step, Span<const std::uint8_t> mask, std::vector<Vec3f>* out) {
  out->clear();
  out->reserve(view.size() / std::size_t(step * step) + 1);
  for (int v = step / 2; v < view.height(); v += step) {
    for (int u = step / 2; u < view.width(); u += step) {
      const std::size_t i = view.index(u, v);
      if (view.is_valid(i) && (mask.empty() || mask[i])) out->emplace_back(view.point(i));
    }
  }
}

/// The plane of find_dominant_plane from its grid samples alone: RANSAC
/// scored on a random subset (`score` is its buffer), then refinement; the
/// normal faces the sensor. kTooFewPoints for fewer than 3 samples, kNoPlane
/// when every sampled triple is collinear. Everything at full resolution
/// (the inlier count) is left to the caller.
inline PlaneStatus plane_of_samples(const std::vector<Vec3f>& samples, const DominantPlaneOptions& o,
                                    std::vector<Vec3f>* score, Plane3d* plane, int* iterations) {
  *iterations = 0;
  if (samples.size() < 3) return PlaneStatus::kTooFewPoints;
  SplitMix64 pick(o.seed ^ 0x5bd1e995u);
  score->resize(std::min<std::size_t>(std::size_t(o.score_points), samples.size()));
  for (auto& p : *score) p = samples[pick.below(std::uint32_t(samples.size()))];
  Plane3d h;
  if (!ransac_plane(samples, *score, o, &h, iterations)) return PlaneStatus::kNoPlane;
  for (int k = 0; k < o.refine_iterations; ++k) {
    if (!refine_plane(samples, o, &h)) break;
  }
  *plane = h.facing(Vec3d::Zero());
  return PlaneStatus::kOk;
}

}  // namespace detail

/// The plane with the most points of `view` (only pixels with a nonzero
/// `mask` entry when a mask of width*height entries is given).
inline DominantPlaneResult find_dominant_plane(const OrganizedView& view, const DominantPlaneOptions& options = {},
                                               Span<const std::uint8_t> mask = {}) {
  DominantPlaneResult r;
  auto fail = [&](PlaneStatus s, const std::string& m) {
    r.status = s;
    r.message = m;
    return r;
  };
  std::string why;
  if (!options.validate(&why)) return fail(PlaneStatus::kInvalidOptions, why);
  if (!view.is_organized()) {
    return fail(PlaneStatus::kNotOrganized, "plane detection needs an organized cloud, got " +
                                                std::to_string(view.width()) + "x" + std::to_string(view.height()));
  }
  if (!mask.empty() && mask.size() != view.size()) {
    return fail(PlaneStatus::kMaskSizeMismatch, "mask has " + std::to_string(mask.size()) + " entries, the cloud " +
                                                    std::to_string(view.size()));
  }
  auto usable = [&](std::size_t i) { return view.is_valid(i) && (mask.empty() || mask[i]); };
  std::vector<Vec3f> samples, score;
  detail::grid_samples(view, options.sample_step, mask, &samples);
  const PlaneStatus found = detail::plane_of_samples(samples, options, &score, &r.plane, &r.iterations);
  if (found == PlaneStatus::kTooFewPoints) {
    return fail(found, "only " + std::to_string(samples.size()) + " valid sampled points");
  }
  if (found != PlaneStatus::kOk) return fail(found, "all sampled point triples are collinear");
  const Vec3f n = r.plane.normal.cast<float>();
  const float d = float(r.plane.offset);
  double sum2 = 0;
  for (std::size_t i = 0; i < view.size(); ++i) {
    if (!usable(i)) continue;
    ++r.valid_points;
    const Vec3f p = view.point(i);
    const float s = n.dot(p) + d;
    if (std::abs(s) <= options.band(p.z())) {
      ++r.inliers;
      sum2 += double(s) * s;
    }
  }
  r.rms_distance = r.inliers ? std::sqrt(sum2 / double(r.inliers)) : 0.0;
  if (r.inliers < options.min_inliers) {
    return fail(PlaneStatus::kNoPlane, "best plane has " + std::to_string(r.inliers) + " inliers, need " +
                                           std::to_string(options.min_inliers));
  }
  return r;
}

}  // namespace cpatch
