#pragma once
/// \file
/// RANSAC over a model concept, and the four models Method I fits to a
/// cluster: 3D circle, plane, sphere, cylinder.
///
/// A model type M provides
///
///     using Shape = ...;                                   // e.g. Circle3d
///     static constexpr int kSampleSize = s;                // minimal sample
///     std::size_t size() const;                            // points available
///     Vec3d p(std::size_t i) const;                        // point i (for local sampling)
///     bool hypothesis(const std::uint32_t* sample, Shape*) const;  // false: degenerate
///     double distance(const Shape&, std::size_t i) const;  // point i to the shape [m]
///
/// and optionally `bool inlier(const Shape&, std::size_t i, double
/// threshold) const`, the test distance <= threshold done more cheaply (a
/// model whose distance ends in a square root compares squares), and
/// `std::size_t count_inliers(const Shape&, const std::uint32_t* idx,
/// std::size_t n, double threshold) const`, the inliers among points
/// idx[0..n) as `inlier` counts them, several points at a time.
///
/// Speed: each hypothesis first meets a T(d, d) pretest (Chum and Matas):
/// `pretest_points` random points, of which at least `pretest_min_fraction`
/// must be inliers, before it is scored on a fixed random subset of
/// `score_points` points. The iteration count adapts to the best inlier
/// fraction so far. Deterministic for a given seed; no allocation per
/// hypothesis.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "cpatch/cloud/detail/random.hpp"
#include "cpatch/core/span.hpp"
#include "cpatch/detect/minimal_samples.hpp"
#include "cpatch/detect/shapes.hpp"

namespace cpatch {

struct RansacOptions {
  double threshold = 0.01;            ///< inlier distance [m] (> 0)
  int max_iterations = 200;           ///< hypotheses drawn at most (>= 1)
  double confidence = 0.99;           ///< stop when a better model is this unlikely, in (0, 1)
  std::size_t score_points = 400;     ///< hypotheses are scored on this many random points; 0 = all points
  int pretest_points = 10;            ///< pretest sample size; 0 = no pretest
  double pretest_min_fraction = 0.3;  ///< pretest inlier fraction needed to be scored, in [0, 1]
  double max_sample_span = 0;         ///< > 0: a sample's other points lie within this of its first [m] (local sampling)
  std::uint64_t seed = 1;

  bool validate(std::string* why = nullptr) const {
    auto fail = [&](const std::string& m) {
      if (why) *why = "RansacOptions." + m;
      return false;
    };
    if (!(std::isfinite(threshold) && threshold > 0)) return fail("threshold = " + std::to_string(threshold) + ", expected > 0");
    if (max_iterations < 1) return fail("max_iterations = " + std::to_string(max_iterations) + ", expected >= 1");
    if (!(confidence > 0 && confidence < 1)) return fail("confidence = " + std::to_string(confidence) + ", expected in (0, 1)");
    if (pretest_points < 0) return fail("pretest_points = " + std::to_string(pretest_points) + ", expected >= 0");
    if (!(pretest_min_fraction >= 0 && pretest_min_fraction <= 1))
      return fail("pretest_min_fraction = " + std::to_string(pretest_min_fraction) + ", expected in [0, 1]");
    if (!(max_sample_span >= 0)) return fail("max_sample_span = " + std::to_string(max_sample_span) + ", expected >= 0");
    return true;
  }
};

enum class RansacStatus { kOk, kInvalidOptions, kTooFewPoints, kNoModel };

inline const char* to_string(RansacStatus s) {
  switch (s) {
    case RansacStatus::kOk: return "ok";
    case RansacStatus::kInvalidOptions: return "invalid_options";
    case RansacStatus::kTooFewPoints: return "too_few_points";
    case RansacStatus::kNoModel: return "no_model";
  }
  return "unknown";
}

namespace detail {

template <typename Model, typename = void>
struct has_inlier_test : std::false_type {};
template <typename Model>
struct has_inlier_test<Model, std::void_t<decltype(std::declval<const Model&>().inlier(
                                  std::declval<const typename Model::Shape&>(), std::size_t(0), 0.0))>>
    : std::true_type {};

/// Whether point i of `model` lies within `threshold` of `shape`.
template <typename Model>
bool is_inlier(const Model& model, const typename Model::Shape& shape, std::size_t i, double threshold) {
  if constexpr (has_inlier_test<Model>::value) {
    return model.inlier(shape, i, threshold);
  } else {
    return model.distance(shape, i) <= threshold;
  }
}

template <typename Model, typename = void>
struct has_inlier_count : std::false_type {};
template <typename Model>
struct has_inlier_count<Model, std::void_t<decltype(std::declval<const Model&>().count_inliers(
                                   std::declval<const typename Model::Shape&>(), static_cast<const std::uint32_t*>(nullptr),
                                   std::size_t(0), 0.0))>> : std::true_type {};

/// The inliers of `shape` among points idx[0..n) of `model`.
template <typename Model>
std::size_t count_inliers(const Model& model, const typename Model::Shape& shape, const std::uint32_t* idx,
                          std::size_t n, double threshold) {
  if constexpr (has_inlier_count<Model>::value) {
    return model.count_inliers(shape, idx, n, threshold);
  } else {
    std::size_t c = 0;
    for (std::size_t k = 0; k < n; ++k) c += is_inlier(model, shape, idx[k], threshold) ? 1 : 0;
    return c;
  }
}

template <typename Model, typename = void>
struct has_inlier_selection : std::false_type {};
template <typename Model>
struct has_inlier_selection<Model, std::void_t<decltype(std::declval<const Model&>().select_inliers(
                                       std::declval<const typename Model::Shape&>(), 0.0,
                                       static_cast<std::vector<std::uint32_t>*>(nullptr)))>> : std::true_type {};

}  // namespace detail

template <typename Shape>
struct RansacResult {
  RansacStatus status = RansacStatus::kNoModel;
  Shape shape{};
  std::size_t score_inliers = 0;  ///< inliers among the scored points
  std::size_t scored = 0;         ///< points scored per hypothesis
  int iterations = 0;             ///< hypotheses drawn
  bool ok() const { return status == RansacStatus::kOk; }
  double inlier_fraction() const { return scored ? double(score_inliers) / double(scored) : 0.0; }
};

/// Runs RANSAC on `model`. kTooFewPoints below kSampleSize points; kNoModel
/// when every sample was degenerate or failed the pretest.
template <typename Model>
RansacResult<typename Model::Shape> ransac(const Model& model, const RansacOptions& o) {
  using Shape = typename Model::Shape;
  constexpr int s = Model::kSampleSize;
  RansacResult<Shape> r;
  if (!o.validate()) {
    r.status = RansacStatus::kInvalidOptions;
    return r;
  }
  const std::size_t n = model.size();
  if (n < std::size_t(s)) {
    r.status = RansacStatus::kTooFewPoints;
    return r;
  }
  detail::SplitMix64 rng(o.seed);
  const auto n32 = static_cast<std::uint32_t>(n);
  // Fixed score subset: all points when few, else a random draw.
  std::vector<std::uint32_t> score;
  if (o.score_points == 0 || n <= o.score_points) {
    score.resize(n);
    for (std::uint32_t i = 0; i < n32; ++i) score[i] = i;
  } else {
    score.resize(o.score_points);
    for (auto& i : score) i = rng.below(n32);
  }
  r.scored = score.size();
  const int pretest_need = int(std::ceil(o.pretest_min_fraction * o.pretest_points));
  double needed = o.max_iterations;
  std::uint32_t sample[s];
  for (r.iterations = 0; r.iterations < o.max_iterations && r.iterations < needed; ++r.iterations) {
    for (int k = 0; k < s; ++k) {
      bool fresh;
      int tries = 0;
      do {
        sample[k] = rng.below(n32);
        fresh = std::find(sample, sample + k, sample[k]) == sample + k;
        // Local sampling: in a cluster that holds much else besides the
        // shape, points near each other are far likelier to share it.
        if (fresh && k > 0 && o.max_sample_span > 0 && ++tries < 32) {
          fresh = (model.p(sample[k]) - model.p(sample[0])).squaredNorm() <= o.max_sample_span * o.max_sample_span;
        }
      } while (!fresh);
    }
    Shape h;
    if (!model.hypothesis(sample, &h)) continue;
    if (o.pretest_points > 0) {
      int hits = 0;
      for (int k = 0; k < o.pretest_points; ++k) hits += detail::is_inlier(model, h, rng.below(n32), o.threshold) ? 1 : 0;
      if (hits < pretest_need) continue;
    }
    const std::size_t c = detail::count_inliers(model, h, score.data(), score.size(), o.threshold);
    if (c <= r.score_inliers) continue;
    r.score_inliers = c;
    r.shape = h;
    r.status = RansacStatus::kOk;
    const double w = double(c) / double(score.size());
    const double miss = 1.0 - std::pow(w, s);
    needed = miss <= 0 ? 0 : std::log(1.0 - o.confidence) / std::log(std::max(miss, 1e-12));
  }
  return r;
}

/// Indices of the points within `threshold` of `shape`, ascending. A model
/// may select them itself (`select_inliers`), the same points faster.
template <typename Model>
void ransac_inliers(const Model& model, const typename Model::Shape& shape, double threshold,
                    std::vector<std::uint32_t>* out) {
  if constexpr (detail::has_inlier_selection<Model>::value) {
    model.select_inliers(shape, threshold, out);
    return;
  }
  out->clear();
  for (std::size_t i = 0; i < model.size(); ++i) {
    if (detail::is_inlier(model, shape, i, threshold)) out->push_back(static_cast<std::uint32_t>(i));
  }
}

// ---- models ---------------------------------------------------------------

/// Base of the point-only models: a span of float points.
struct PointModelBase {
  Span<const Vec3f> points;
  std::size_t size() const { return points.size(); }
  Vec3d p(std::size_t i) const { return points[i].cast<double>(); }
};

/// 3D circle through 3 points, radius limited to [min_radius, max_radius].
struct CircleModel : PointModelBase {
  using Shape = Circle3d;
  static constexpr int kSampleSize = 3;
  double min_radius = 0.0, max_radius = 1e9;
  double min_quality = 0.05;  ///< triangle_quality of a sample (scale-invariant)
  bool hypothesis(const std::uint32_t* s, Shape* out) const {
    return circle_through(p(s[0]), p(s[1]), p(s[2]), out, min_quality) && out->radius >= min_radius &&
           out->radius <= max_radius;
  }
  double distance(const Shape& c, std::size_t i) const { return c.distance(p(i)); }
};

struct PlaneModel : PointModelBase {
  using Shape = Plane3d;
  static constexpr int kSampleSize = 3;
  bool hypothesis(const std::uint32_t* s, Shape* out) const { return plane_through(p(s[0]), p(s[1]), p(s[2]), out); }
  double distance(const Shape& pl, std::size_t i) const { return pl.distance(p(i)); }
};

struct SphereModel : PointModelBase {
  using Shape = Sphere3d;
  static constexpr int kSampleSize = 4;
  double min_radius = 0.0, max_radius = 1e9;
  bool hypothesis(const std::uint32_t* s, Shape* out) const {
    return sphere_through(p(s[0]), p(s[1]), p(s[2]), p(s[3]), out) && out->radius >= min_radius &&
           out->radius <= max_radius;
  }
  double distance(const Shape& sp, std::size_t i) const { return sp.distance(p(i)); }
};

/// Cylinder through 2 points with normals (`normals[i]` unit, or NaN when
/// unknown: such samples are skipped).
struct CylinderModel : PointModelBase {
  using Shape = Cylinder3d;
  static constexpr int kSampleSize = 2;
  Span<const Vec3f> normals;
  double min_radius = 0.0, max_radius = 1e9;
  bool hypothesis(const std::uint32_t* s, Shape* out) const {
    const Vec3d n0 = normals[s[0]].cast<double>(), n1 = normals[s[1]].cast<double>();
    if (!n0.allFinite() || !n1.allFinite()) return false;
    return cylinder_through(p(s[0]), n0, p(s[1]), n1, out) && out->radius >= min_radius && out->radius <= max_radius;
  }
  double distance(const Shape& c, std::size_t i) const { return c.distance(p(i)); }
};

}  // namespace cpatch
