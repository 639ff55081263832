#pragma once
/// \file
/// Seed points for patch fitting (paper, Stage III step 5):
///
/// - uniform_seeds: a uniformly random subset of an object's points,
///   deterministic from a seed (the paper's "uniformly random set of seed
///   points on an object cloud");
/// - valve_seed_count: the paper's eq. (2), n_s = p_s 2 pi R_c / 2 r, the
///   number of patches of size 2r that cover a ring of radius R_c p_s times;
/// - saliency_seeds: the ICRA 2014 rough-terrain seeds, points where the
///   surface is smooth at the hand's scale: the difference of normals (DoN)
///   at two scales is at most max_don_deg (15.3 deg), optionally the normal
///   is within max_gravity_deg (35 deg) of "up", and optionally non-maximum
///   suppression keeps the smoothest seed within nms_radius.
///
/// Seeds are grid indices of the view. Invalid points are never seeds.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include "cpatch/cloud/detail/random.hpp"
#include "cpatch/cloud/local_normal.hpp"
#include "cpatch/cloud/organized_view.hpp"
#include "cpatch/core/span.hpp"

namespace cpatch {

/// Paper eq. (2): ceil(oversampling * 2 pi ring_radius / (2 patch_radius)).
/// Returns 0 for non-positive or non-finite arguments.
inline std::size_t valve_seed_count(double ring_radius, double patch_radius, double oversampling = 1.2) {
  if (!(std::isfinite(ring_radius) && std::isfinite(patch_radius) && std::isfinite(oversampling)) ||
      !(ring_radius > 0 && patch_radius > 0 && oversampling > 0)) {
    return 0;
  }
  return static_cast<std::size_t>(std::ceil(oversampling * 2.0 * kPi<double> * ring_radius / (2.0 * patch_radius)));
}

/// Up to `count` distinct valid points of `candidates` (grid indices of
/// `view`), uniformly at random and deterministic from `seed`; all valid
/// candidates when there are fewer. Out-of-range indices are ignored.
inline std::vector<std::uint32_t> uniform_seeds(const OrganizedView& view, Span<const std::uint32_t> candidates,
                                                std::size_t count, std::uint64_t seed) {
  std::vector<std::uint32_t> pool;
  pool.reserve(candidates.size());
  for (std::uint32_t i : candidates) {
    if (i < view.size() && view.is_valid(i)) pool.push_back(i);
  }
  std::sort(pool.begin(), pool.end());  // the draw must not depend on the candidates' order ...
  pool.erase(std::unique(pool.begin(), pool.end()), pool.end());  // ... or on duplicates
  const std::size_t k = std::min(count, pool.size());
  detail::SplitMix64 rng(seed);
  for (std::size_t j = 0; j < k; ++j) {  // partial Fisher-Yates
    const std::size_t r = j + rng.below(static_cast<std::uint32_t>(pool.size() - j));
    std::swap(pool[j], pool[r]);
  }
  pool.resize(k);
  return pool;
}

struct SaliencySeedOptions {
  float small_radius = 0.01f;            ///< r-ball of the fine normal [m] (> 0)
  float large_radius = 0.03f;            ///< r-ball of the coarse normal [m] (> small_radius)
  double max_don_deg = 15.3;             ///< keep when the two normals differ by at most this, (0, 180]
  std::optional<Vec3f> gravity;          ///< unit "down" in the sensor frame; nullopt: no gravity test
  double max_gravity_deg = 35.0;         ///< keep when the normal is within this of -gravity, (0, 180]
  float nms_radius = 0.0f;               ///< keep the smoothest seed within this distance [m]; 0 = no suppression
  int stride = 4;                        ///< test every stride-th candidate (>= 1)
  std::size_t max_seeds = 0;             ///< smoothest first; 0 = no limit
  std::size_t min_neighbours = 8;        ///< fewer points in the small ball: no normal (>= 3)

  bool validate(std::string* why = nullptr) const {
    auto fail = [&](const std::string& m) {
      if (why) *why = "SaliencySeedOptions." + m;
      return false;
    };
    if (!(std::isfinite(small_radius) && small_radius > 0)) return fail("small_radius = " + std::to_string(small_radius) + ", expected > 0");
    if (!(std::isfinite(large_radius) && large_radius > small_radius))
      return fail("large_radius = " + std::to_string(large_radius) + ", expected > small_radius");
    if (!(max_don_deg > 0 && max_don_deg <= 180)) return fail("max_don_deg = " + std::to_string(max_don_deg) + ", expected in (0, 180]");
    if (gravity && !(gravity->allFinite() && std::abs(gravity->norm() - 1.0f) < 1e-3f))
      return fail("gravity must be a finite unit vector");
    if (!(max_gravity_deg > 0 && max_gravity_deg <= 180))
      return fail("max_gravity_deg = " + std::to_string(max_gravity_deg) + ", expected in (0, 180]");
    if (!(std::isfinite(nms_radius) && nms_radius >= 0)) return fail("nms_radius = " + std::to_string(nms_radius) + ", expected >= 0");
    if (stride < 1) return fail("stride = " + std::to_string(stride) + ", expected >= 1");
    if (min_neighbours < 3) return fail("min_neighbours = " + std::to_string(min_neighbours) + ", expected >= 3");
    return true;
  }
};

enum class SeedStatus { kOk, kInvalidOptions, kNoIntrinsics };

struct SaliencySeeds {
  SeedStatus status = SeedStatus::kOk;
  std::string message;
  std::vector<std::uint32_t> seeds;  ///< grid indices, smoothest (smallest DoN) first
  std::vector<float> don_deg;        ///< per seed: angle between the two normals [deg]
  std::vector<Vec3f> normals;        ///< per seed: the coarse normal, toward the sensor
  std::size_t tested = 0;            ///< candidates whose normals were computed
  bool ok() const { return status == SeedStatus::kOk; }
};

namespace detail {
inline float angle_deg(const Vec3f& a, const Vec3f& b) {
  return std::acos(std::clamp(a.dot(b), -1.0f, 1.0f)) * 180.0f / kPi<float>;
}

/// Greedy non-maximum suppression over `order` (smoothest first).
inline std::vector<std::size_t> suppress(const OrganizedView& view, const std::vector<std::uint32_t>& idx,
                                         const std::vector<std::size_t>& order, float radius) {
  std::vector<std::size_t> kept;
  const float r2 = radius * radius;
  for (std::size_t k : order) {
    const Vec3f p = view.point(idx[k]);
    bool free = true;
    for (std::size_t j : kept) {
      if ((Vec3f(view.point(idx[j])) - p).squaredNorm() < r2) {
        free = false;
        break;
      }
    }
    if (free) kept.push_back(k);
  }
  return kept;
}
}  // namespace detail

/// Saliency seeds among `candidates` (grid indices; e.g. an object's points).
/// Needs the view's intrinsics (kNoIntrinsics otherwise).
inline SaliencySeeds saliency_seeds(const OrganizedView& view, Span<const std::uint32_t> candidates,
                                    const SaliencySeedOptions& o = {}) {
  SaliencySeeds r;
  std::string why;
  if (!o.validate(&why)) {
    r.status = SeedStatus::kInvalidOptions;
    r.message = why;
    return r;
  }
  if (!view.has_intrinsics()) {
    r.status = SeedStatus::kNoIntrinsics;
    r.message = "saliency seeds need the view's intrinsics (set or estimate them)";
    return r;
  }
  Neighbourhood nb;
  std::vector<std::uint32_t> idx;
  std::vector<float> don;
  std::vector<Vec3f> normals;
  const Vec3f up = o.gravity ? Vec3f(-*o.gravity) : Vec3f::Zero();
  for (std::size_t k = 0; k < candidates.size(); k += std::size_t(o.stride)) {
    const std::uint32_t i = candidates[k];
    if (i >= view.size() || !view.is_valid(i)) continue;
    LocalNormal fine, coarse;
    ++r.tested;
    if (!local_normal(view, i, o.small_radius, o.min_neighbours, &nb, &fine)) continue;
    if (!local_normal(view, i, o.large_radius, o.min_neighbours, &nb, &coarse)) continue;
    const float d = detail::angle_deg(fine.normal, coarse.normal);
    if (d > o.max_don_deg) continue;
    if (o.gravity && detail::angle_deg(coarse.normal, up) > o.max_gravity_deg) continue;
    idx.push_back(i);
    don.push_back(d);
    normals.push_back(coarse.normal);
  }
  std::vector<std::size_t> order(idx.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return don[a] < don[b]; });
  if (o.nms_radius > 0) order = detail::suppress(view, idx, order, o.nms_radius);
  if (o.max_seeds > 0 && order.size() > o.max_seeds) order.resize(o.max_seeds);
  for (std::size_t k : order) {
    r.seeds.push_back(idx[k]);
    r.don_deg.push_back(don[k]);
    r.normals.push_back(normals[k]);
  }
  return r;
}

}  // namespace cpatch
