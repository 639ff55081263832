#pragma once
/// \file
/// Method I (paper, Stage II steps 2-4): fast Euclidean clustering of the
/// organized cloud, then RANSAC model fitting per cluster, valve rings
/// first, with validation and a least-squares refinement of the winner.
///
/// 1. Planes: up to max_planes dominant planes (walls, floor) holding at
///    least min_plane_fraction of the valid points are removed, so that
///    what stands on them falls apart into clusters ("clusters supported by
///    planar surfaces" in the paper). A point within the plane's band stays
///    when most of its 5x5 window lies clearly in front of the plane (the
///    back of a ring 10 cm off a wall at 2.5-3 m, where the band is 10 cm).
/// 2. Clusters: grid_clusters of the rest (depth-dependent step). Clusters
///    larger than max_search_points are searched on a random subset (the
///    counts of the ring tests scaled back); the final ring test and fit see
///    every point of the ring's slab.
/// 3. Rings, per cluster, repeatedly (several valves may share a cluster
///    through a pipe): RANSAC of a 3D circle through 3 points, scored with
///    a sensor-aware distance (the residual split along and across the
///    viewing ray, each against the tube radius plus its noise); an
///    algebraic circle of its inliers; a torus fit (model_refinement.hpp)
///    that moves the circle from the tube's visible front to its centre
///    circle; the ring tests of ring_validation.hpp (paper step 4,
///    localised). The first guess (algebraic circle of the RANSAC inliers)
///    must already see through its hole (early_see_through_fraction of
///    min_see_through) before any torus fit: spheres, boxes, gauges and
///    pipe arcs stop there, which took most of the time before. The torus
///    is fitted to the tube's sensor-facing half (visible_tube_half). An arc that passes all tests but coverage is completed
///    with the points of nearby clusters inside its slab (a bar in front of
///    a ring cuts it into several clusters), refitted and tested again. A
///    ring that passes is a valve; its slab is claimed and the search goes on.
///    A valve whose outer band shows points of its own layer may be a part
///    of a larger wheel (a circle through half a wheel and its hub): a
///    larger ring around it that passes and holds more points replaces it,
///    and at the end no valve is kept inside the hole of a larger one.
///    A cluster the searches leave without a valve that is wider than a
///    wheel gets searches local to balls of its points (local_searches):
///    a wheel in one cluster with its pipe draws the global circles along
///    the pipe.
/// 4. Other models, for clusters without a ring: plane, sphere and
///    cylinder RANSAC; the best inlier fraction wins if it reaches
///    min_model_fraction, and is refined.
///
/// The valve normal points toward the sensor; the centre is the centre of
/// the ring tube's centre circle, the radius that circle's radius R.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <variant>
#include <vector>

#include "cpatch/cloud/detail/random.hpp"
#include "cpatch/cloud/intrinsics_estimation.hpp"
#include "cpatch/cloud/neighbourhood.hpp"
#include "cpatch/cloud/organized_view.hpp"
#include "cpatch/cloud/point_moments.hpp"
#include "cpatch/detect/detail/ray_circle_lanes.hpp"
#include "cpatch/detect/detect_status.hpp"
#include "cpatch/detect/dominant_plane.hpp"
#include "cpatch/detect/grid_clustering.hpp"
#include "cpatch/detect/model_refinement.hpp"
#include "cpatch/detect/ransac.hpp"
#include "cpatch/detect/ring_validation.hpp"

namespace cpatch {

struct ClusterModelOptions {
  int max_planes = 4;                   ///< dominant planes removed before clustering, [0, 8]
  double min_plane_fraction = 0.01;     ///< a plane must hold this fraction of the valid points, (0, 1]
  DominantPlaneOptions plane{0.01f, 0.012f, 4, 1000, 300, 0.999, 3, 1000, 1};  ///< band: 3 sigma of Kinect depth noise
  double plane_keep_sigmas = 1.5;       ///< a band point is "in front" beyond this many depth sigmas (remove_planes), >= 0
  double plane_keep_fraction = 0.5;     ///< band points whose window is mostly "in front" stay; 1 = off, [0, 1]
  int plane_keep_window = 2;            ///< half size of that window [px], [0, 8]; 0 = off
  GridClusteringOptions clustering{0.01f, 0.012f, 4, 40, 0};

  double min_radius = 0.03;             ///< ring radius R range [m]
  double max_radius = 0.30;
  double min_tube_radius = 0.004;       ///< tube radius a range [m]
  double max_tube_radius = 0.035;
  double noise_sigmas = 2.5;            ///< inlier tolerances in sensor standard deviations (> 0)
  /// LM settings and the sensor noise constants. Stops at a relative cost
  /// decrease of 1e-4: on a few hundred points that moves the parameters by
  /// about a hundredth of a noise sigma, and 1e-6 took twice the iterations.
  RefinementOptions refinement{20, RobustLoss::kHuber, 2.0, 0.004, 0.0006, 1e-4, true};
  RansacOptions circle_ransac{1.0, 300, 0.99, 250, 10, 0.3, 0.0, 1};  ///< threshold in units of the tolerance; span set from max_radius
  double min_inlier_fraction = 0.65;    ///< ring tests (ring_validation.hpp)
  double max_hole_ratio = 1.0;          ///< a ring's hole is emptier than its ring band (ring_validation.hpp) ...
  double min_see_through = 0.06;        ///< ... and shows this fraction of pixels behind the ring (the wall through the spokes; a 7 cm ring at 3 m whose hub fills half its hole shows 0.09)
  double see_through_sigmas = 1.5;      ///< "behind" is more than a + this many depth sigmas behind the ring's plane
  /// A first guess must show this fraction of min_see_through to be
  /// fitted, [0, 1]. The first guesses of small wheels whose hub fills the
  /// hole show 0.02-0.03 (0.5 lost one on walls 11-80), and the density
  /// test after it stops the extra guesses: no slower at 0.3.
  double early_see_through_fraction = 0.3;
  /// The hub route of the hole test. A small wheel's hub fills its hole's
  /// test region (R - a - margin is 1.5 cm for a 4.8 cm ring with a 2.3 cm
  /// tube, the hub's own radius), and its hole ratio reaches 1.1-1.7. A
  /// whole ring (whole_ring_coverage) whose hole still shows the wall
  /// around the hub (min_see_through) may have a hole ratio up to this,
  /// >= 0 (at or below max_hole_ratio: off). A pipe U-bend that shows the
  /// wall with a ratio of 1.45 is kept out by its coverage, 0.77.
  double max_hub_hole_ratio = 2.0;
  /// Split arcs. A bar or pipe across a ring cuts it into clusters of their
  /// own, and an arc's density (over a whole ring's pixels) falls with its
  /// coverage: arcs of 0.33 and 0.44 coverage had 0.32 and 0.39. With this
  /// on, an arc below min_ring_density goes on to completion (from every
  /// cluster) when its density reaches min_ring_density x coverage /
  /// min_coverage, and the completed ring must then be whole.
  bool complete_split_arcs = true;
  /// The coverage at which a ring counts as whole, for the two routes that
  /// relax a test (the hub route, split arcs), [0, 1].
  double whole_ring_coverage = 0.9;
  double min_coverage = 0.65;           ///< of the sectors not hidden; a half-torus elbow with its stubs covers about 0.56
  double min_partial_coverage = 0.25;   ///< arcs with this coverage are completed from nearby clusters (occluded rings)
  std::size_t min_ring_points = 40;
  double min_ring_density = 0.4;        ///< ring points over those a whole visible ring of its size would give, [0, 1]
  double max_plane_contact = 1.0;       ///< ring points next to removed-plane pixels, at most, [0, 1]
  double larger_ring_evidence = 0.03;   ///< a valve is checked against a larger ring around it when this fraction of its outer band shows its layer, >= 0 (above 1: never)
  int max_circles_per_cluster = 4;      ///< ring searches per cluster, [1, 32]
  /// Local ring searches, for a wheel that shares its cluster with its pipe
  /// or the wall: there the global searches' circles run along the pipe,
  /// and each failed search takes part of the wheel with it. In a cluster
  /// left without a valve whose box is wider than 2 local_search_radius,
  /// up to local_searches seed points are drawn (at random, each at least
  /// local_search_radius from the seeds kept); each kept seed gets a
  /// circle RANSAC on the cluster's points within local_search_radius of
  /// it, and the ring grows and is tested on all the cluster's points. Its
  /// first guess must cover min_coverage there, and the completed ring
  /// local_ring_coverage: arcs of elbows and pipe bends in such a cluster
  /// pass the usual 0.65 (a first version that asked only that made 3
  /// more false detections on the 50 plant-wall experiment views).
  /// Measured: on those views Method I finds 47 wheels, not 39; on the
  /// clean experiment views and plant walls 1-220 (both noises) no score
  /// changes; clustering and circle fits on the benchmark's plant wall
  /// take 9.1 ms, not 7.7. The ball's radius matters: 0.15, 0.25 and 0.3 m
  /// find 45, 45 and 42 wheels there (no score changes elsewhere).
  int local_searches = 24;              ///< seed draws per cluster, [0, 64]; 0 = off
  double local_search_radius = 0.20;    ///< [m], > 0
  double local_ring_coverage = 0.95;    ///< [0, 1]
  std::size_t max_fit_points = 600;     ///< the torus fit uses at most this many points (>= 50)
  std::size_t max_search_points = 2000; ///< ring searches and other models see a random subset of about this many of a cluster's points (0 = all, else >= 200); the final ring test sees all

  bool fit_other_models = true;         ///< plane / sphere / cylinder for clusters without a ring
  double min_model_fraction = 0.7;      ///< inlier fraction a plane, sphere or cylinder needs, (0, 1]

  bool validate(std::string* why = nullptr) const {
    auto fail = [&](const std::string& m) {
      if (why) *why = "ClusterModelOptions." + m;
      return false;
    };
    std::string inner;
    if (max_planes < 0 || max_planes > 8) return fail("max_planes = " + std::to_string(max_planes) + ", expected in [0, 8]");
    if (!(min_plane_fraction > 0 && min_plane_fraction <= 1))
      return fail("min_plane_fraction = " + std::to_string(min_plane_fraction) + ", expected in (0, 1]");
    if (!plane.validate(&inner)) return fail("plane: " + inner);
    if (!(plane_keep_sigmas >= 0)) return fail("plane_keep_sigmas = " + std::to_string(plane_keep_sigmas) + ", expected >= 0");
    if (!(plane_keep_fraction >= 0 && plane_keep_fraction <= 1))
      return fail("plane_keep_fraction = " + std::to_string(plane_keep_fraction) + ", expected in [0, 1]");
    if (plane_keep_window < 0 || plane_keep_window > 8)
      return fail("plane_keep_window = " + std::to_string(plane_keep_window) + ", expected in [0, 8]");
    if (!clustering.validate(&inner)) return fail("clustering: " + inner);
    if (!(min_radius > 0 && max_radius > min_radius))
      return fail("min_radius = " + std::to_string(min_radius) + ", max_radius = " + std::to_string(max_radius) +
                  ", expected 0 < min < max");
    if (!(min_tube_radius > 0 && max_tube_radius > min_tube_radius && max_tube_radius < max_radius))
      return fail("tube radius range [" + std::to_string(min_tube_radius) + ", " + std::to_string(max_tube_radius) +
                  "], expected 0 < min < max < max_radius");
    if (!(noise_sigmas > 0)) return fail("noise_sigmas = " + std::to_string(noise_sigmas) + ", expected > 0");
    if (!refinement.validate(&inner)) return fail("refinement: " + inner);
    if (!circle_ransac.validate(&inner)) return fail("circle_ransac: " + inner);
    if (!(min_inlier_fraction >= 0 && min_inlier_fraction <= 1))
      return fail("min_inlier_fraction = " + std::to_string(min_inlier_fraction) + ", expected in [0, 1]");
    if (!(max_hole_ratio >= 0)) return fail("max_hole_ratio = " + std::to_string(max_hole_ratio) + ", expected >= 0");
    if (!(min_see_through >= 0 && min_see_through <= 1))
      return fail("min_see_through = " + std::to_string(min_see_through) + ", expected in [0, 1]");
    if (!(early_see_through_fraction >= 0 && early_see_through_fraction <= 1))
      return fail("early_see_through_fraction = " + std::to_string(early_see_through_fraction) + ", expected in [0, 1]");
    if (!(max_hub_hole_ratio >= 0))
      return fail("max_hub_hole_ratio = " + std::to_string(max_hub_hole_ratio) + ", expected >= 0");
    if (!(whole_ring_coverage >= 0 && whole_ring_coverage <= 1))
      return fail("whole_ring_coverage = " + std::to_string(whole_ring_coverage) + ", expected in [0, 1]");
    if (!(see_through_sigmas >= 0)) return fail("see_through_sigmas = " + std::to_string(see_through_sigmas) + ", expected >= 0");
    if (!(min_coverage >= 0 && min_coverage <= 1))
      return fail("min_coverage = " + std::to_string(min_coverage) + ", expected in [0, 1]");
    if (!(min_partial_coverage >= 0 && min_partial_coverage <= min_coverage))
      return fail("min_partial_coverage = " + std::to_string(min_partial_coverage) + ", expected in [0, min_coverage]");
    if (min_ring_points < 3) return fail("min_ring_points = " + std::to_string(min_ring_points) + ", expected >= 3");
    if (!(min_ring_density >= 0 && min_ring_density <= 1))
      return fail("min_ring_density = " + std::to_string(min_ring_density) + ", expected in [0, 1]");
    if (!(max_plane_contact >= 0 && max_plane_contact <= 1))
      return fail("max_plane_contact = " + std::to_string(max_plane_contact) + ", expected in [0, 1]");
    if (!(larger_ring_evidence >= 0))
      return fail("larger_ring_evidence = " + std::to_string(larger_ring_evidence) + ", expected >= 0");
    if (max_circles_per_cluster < 1 || max_circles_per_cluster > 32)
      return fail("max_circles_per_cluster = " + std::to_string(max_circles_per_cluster) + ", expected in [1, 32]");
    if (local_searches < 0 || local_searches > 64)
      return fail("local_searches = " + std::to_string(local_searches) + ", expected in [0, 64]");
    if (!(std::isfinite(local_search_radius) && local_search_radius > 0))
      return fail("local_search_radius = " + std::to_string(local_search_radius) + ", expected > 0");
    if (!(local_ring_coverage >= 0 && local_ring_coverage <= 1))
      return fail("local_ring_coverage = " + std::to_string(local_ring_coverage) + ", expected in [0, 1]");
    if (max_search_points != 0 && max_search_points < 200)
      return fail("max_search_points = " + std::to_string(max_search_points) + ", expected 0 or >= 200");
    if (max_fit_points < 50) return fail("max_fit_points = " + std::to_string(max_fit_points) + ", expected >= 50");
    if (!(min_model_fraction > 0 && min_model_fraction <= 1))
      return fail("min_model_fraction = " + std::to_string(min_model_fraction) + ", expected in (0, 1]");
    return true;
  }
};

/// One detected valve wheel.
struct ValveDetection {
  Circle3d ring{};                      ///< the tube's centre circle: centre [m], unit normal toward the sensor, radius R [m]
  double tube_radius = 0;               ///< a [m]
  std::uint32_t cluster = 0;            ///< index into ClusterModelsResult::clusters
  std::vector<std::uint32_t> inliers;   ///< grid indices of the ring's points
  RingStatistics stats;                 ///< the evidence it passed
  RefinementReport fit;                 ///< the torus fit
};

enum class ModelType { kNone, kRing, kPlane, kSphere, kCylinder };

inline const char* to_string(ModelType t) {
  switch (t) {
    case ModelType::kNone: return "none";
    case ModelType::kRing: return "ring";
    case ModelType::kPlane: return "plane";
    case ModelType::kSphere: return "sphere";
    case ModelType::kCylinder: return "cylinder";
  }
  return "unknown";
}

/// The model that explains a cluster best.
struct ClusterModel {
  ModelType type = ModelType::kNone;
  std::variant<std::monostate, Circle3d, Plane3d, Sphere3d, Cylinder3d> shape;  ///< ring: the centre circle
  std::size_t inliers = 0;   ///< cluster points on the model
  double inlier_fraction = 0;
  int first_valve = -1;      ///< rings: index of the cluster's first valve in ClusterModelsResult::valves
};

/// Method I's result.
struct ClusterModelsResult {
  DetectStatus status = DetectStatus::kOk;
  std::string message;
  std::vector<Plane3d> planes;          ///< removed dominant planes, normals toward the sensor
  GridClusters clusters;                ///< the clusters of what is left
  std::vector<ClusterModel> models;     ///< one per cluster
  std::vector<ValveDetection> valves;   ///< every ring that passed, all clusters
  bool ok() const { return status == DetectStatus::kOk; }
};

namespace detail {

/// 3D circle scored by a sensor-aware distance: the residual from the
/// nearest circle point is split along the viewing ray and across it and
/// each part is divided by its tolerance; 1 is the inlier threshold.
struct RayCircleModel : PointModelBase {
  using Shape = Circle3d;
  static constexpr int kSampleSize = 3;
  double min_radius = 0, max_radius = 1e9;
  double inv_lateral2 = 1, inv_axial2 = 1;  ///< 1 / tolerance^2 across / along the ray
  bool enclose = false;                     ///< only circles with `enclosed` inside them
  Vec3d enclosed = Vec3d::Zero();
  bool hypothesis(const std::uint32_t* s, Shape* out) const {
    return circle_through(p(s[0]), p(s[1]), p(s[2]), out) && out->radius >= min_radius && out->radius <= max_radius &&
           (!enclose || (out->centre - enclosed).norm() < out->radius);
  }
  double distance(const Shape& c, std::size_t i) const { return std::sqrt(squared_distance(c, i)); }
  /// RANSAC's test (ransac.hpp): one square root per point, where the
  /// distance takes three.
  bool inlier(const Shape& c, std::size_t i, double threshold) const {
    return squared_distance(c, i) <= threshold * threshold;
  }
  double squared_distance(const Shape& c, std::size_t i) const {
    const Vec3f& x = points[i];
    return squared_distance<double>(c, x.x(), x.y(), x.z());
  }
  /// The inliers among points idx[0..n), four at a time in float lanes
  /// (RANSAC's scoring, ransac.hpp): one at a time it was a tenth of
  /// Method I's time on plant walls. A score needs no more than float's
  /// precision; the winner's inliers are then selected in double.
  std::size_t count_inliers(const Shape& c, const std::uint32_t* idx, std::size_t n, double threshold) const {
    const float limit = float(threshold * threshold);
    std::size_t inliers = 0;
    for_each_lane_score(c, idx, n, [&](std::size_t, float d2) { inliers += d2 <= limit ? 1 : 0; });
    return inliers;
  }
  /// The points within `threshold` of c, ascending (ransac_inliers,
  /// ransac.hpp): the inliers in double, as inlier() selects them, at
  /// count_inliers' speed. Float lanes decide every point whose score lies
  /// more than kExactBand (relative) from the threshold, far more than
  /// float's error in it (about 1e-5 relative: the ray split loses up to
  /// the tolerances' ratio squared, 16 at 3 m); double decides the rest.
  /// One at a time in double it was 7 % of Method I's time on plant walls.
  void select_inliers(const Shape& c, double threshold, std::vector<std::uint32_t>* out) const {
    constexpr double kExactBand = 0.01;
    const double limit = threshold * threshold;
    const float surely_in = float(limit * (1 - kExactBand)), maybe_in = float(limit * (1 + kExactBand));
    out->clear();
    for_each_lane_score(c, nullptr, points.size(), [&](std::size_t i, float d2) {
      if (d2 < surely_in || (d2 <= maybe_in && squared_distance(c, i) <= limit)) {
        out->push_back(static_cast<std::uint32_t>(i));
      }
    });
  }
  /// Calls visit(k, score) for k in [0, n): the float squared distance of
  /// point idx[k] (of point k when idx is null), kPointLanes points at a
  /// time, or eight where the CPU has AVX2 (detail/ray_circle_lanes.hpp:
  /// the same scores). Inlined with its visitor: it is RANSAC's scoring loop.
  template <typename Visit>
  EIGEN_ALWAYS_INLINE void for_each_lane_score(const Shape& c, const std::uint32_t* idx, std::size_t n,
                                               Visit&& visit) const {
#if CPATCH_WIDE_KERNELS
    if (detail::avx2_point_lanes()) {
      detail::RayCircleLaneConstants k;
      k.centre = c.centre.cast<float>();
      k.normal = c.normal.cast<float>();
      k.radius = float(c.radius);
      k.inv_lateral2 = float(inv_lateral2);
      k.inv_axial2 = float(inv_axial2);
      constexpr std::size_t kWide = 8;
      for (std::size_t first = 0; first < n; first += kWide) {
        float d2[kWide];
        detail::ray_circle_scores_avx2(points, idx, n, first, k, d2);
        for (std::size_t j = 0, lanes = std::min(kWide, n - first); j < lanes; ++j) visit(first + j, d2[j]);
      }
      return;
    }
#endif
    for (std::size_t k = 0; k < n; k += detail::kPointLanes) {
      detail::PointLanes p;
      detail::load_point_lanes(points, idx, n, k, &p);
      const detail::PointLane d2 = squared_distance(c, p.x, p.y, p.z);
      for (int j = 0, lanes = detail::valid_lanes(n, k); j < lanes; ++j) visit(k + std::size_t(j), d2[j]);
    }
  }
  /// The distance of point (x, y, z) to circle c in tolerances, squared:
  /// T is double, or an Eigen array of several points (count_inliers:
  /// PointLane). No branch: on the axis (rho = 0) q = 0, and at the sensor
  /// (range2 = 0) e . x = 0.
  template <typename T>
  EIGEN_ALWAYS_INLINE T squared_distance(const Shape& c, const T& x, const T& y, const T& z) const {
    using S = typename detail::LaneScalar<T>::type;
    const S tiny = detail::lane_tiny<T>();
    const Eigen::Matrix<S, 3, 1> m = c.centre.cast<S>(), u = c.normal.cast<S>();
    const T dx = x - m.x(), dy = y - m.y(), dz = z - m.z();
    const T h = (u.x() * dx + u.y() * dy) + u.z() * dz;  // Vec3d's order: (x + y) + z
    const T qx = dx - h * u.x(), qy = dy - h * u.y(), qz = dz - h * u.z();
    const T rho = detail::lane_sqrt((qx * qx + qy * qy) + qz * qz);
    const T to_circle = S(c.radius) / detail::lane_max(rho, tiny);
    const T ex = dx - to_circle * qx, ey = dy - to_circle * qy, ez = dz - to_circle * qz;  // from the circle to the point
    const T range2 = (x * x + y * y) + z * z, e_x = (ex * x + ey * y) + ez * z;
    const T along2 = e_x * e_x / detail::lane_max(range2, tiny);  // the residual along the ray, squared
    const T across2 = detail::lane_max(((ex * ex + ey * ey) + ez * ez) - along2, S(0));
    return across2 * S(inv_lateral2) + along2 * S(inv_axial2);
  }
};

inline double median_depth(Span<const Vec3f> pts) {
  std::vector<float> z;
  z.reserve(std::min<std::size_t>(pts.size(), 257));
  const std::size_t step = std::max<std::size_t>(1, pts.size() / 256);
  for (std::size_t i = 0; i < pts.size(); i += step) z.push_back(pts[i].z());
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  return z[z.size() / 2];
}

/// sqrt(3) x the spread of the in-plane radius: the half width of a
/// uniformly filled band, i.e. the tube radius seen face on.
inline double tube_estimate(Span<const Vec3f> pts, const Circle3d& c) {
  double sum = 0, sum2 = 0;
  for (const Vec3f& p : pts) {
    const double e = c.planar_radius(p.cast<double>()) - c.radius;
    sum += e;
    sum2 += e * e;
  }
  const double n = double(std::max<std::size_t>(pts.size(), 1));
  return std::sqrt(3.0 * std::max(0.0, sum2 / n - (sum / n) * (sum / n)));
}

}  // namespace detail

/// A ring hypothesis and the evidence it was judged on (for tuning: set
/// ClusterModelsWorkspace::candidates to collect them). Only guesses that
/// pass the first tests (see-through, statistics, quick polish) are
/// recorded, each once on its cluster and again after its completion.
struct RingCandidate {
  std::uint32_t cluster = 0;
  bool completed = false;  ///< false: tested on its cluster (partial coverage allowed); true: after completion
  bool passed = false;
  RingFit ring;
  RingStatistics stats;
};

/// Buffers reused across frames.
struct ClusterModelsWorkspace {
  std::vector<RingCandidate>* candidates = nullptr;  ///< when set, receives the ring candidates (see RingCandidate)
  std::vector<std::uint8_t> mask;     ///< step 1's product: valid pixels off every removed plane
  std::vector<std::uint8_t> removed;  ///< step 1's product: the pixels of removed planes
  std::vector<std::uint8_t> claimed, flags;
  std::size_t width = 0;
  std::vector<Vec3f> points, subset, normals, fit, expanded;
  std::vector<Vec3f> around;             ///< the search for a larger ring: the layer points around a valve just found ...
  std::vector<std::uint32_t> set_aside;  ///< ... and the slab it claimed, unclaimed while the search runs
  std::vector<std::uint32_t> grid, inliers, expanded_grid;
  std::vector<Vec3f> ball, local_seeds;  ///< local ring searches: the points near a seed, the seeds kept
  std::vector<Vec3f> plane_samples, plane_score;        ///< plane removal: grid samples, RANSAC score subset
  std::vector<std::uint8_t> plane_claim;                ///< plane removal: the plane whose band holds each pixel
  std::vector<Vec3f> box_lo, box_hi;  ///< per cluster bounding boxes
  double point_scale = 1.0;           ///< cluster points per point of ws->points (a subset of a large cluster)
  double focal_px = 525.0;            ///< of the current frame
  PinholeIntrinsics intrinsics;       ///< of the current frame (given or estimated)
  /// Whether every grid point projects within a pixel of its own under
  /// `intrinsics` (given, or estimated to within kWindowedRmsPx), so that a
  /// ball's points lie in its projected window (detail::for_each_window_run).
  bool grid_projects = false;
  const OrganizedView* view = nullptr;  ///< the current frame
};

namespace detail {

/// Up to L planes as SIMD lanes (lane k: plane k). Unused lanes are NaN
/// planes, whose comparisons are all false.
template <int L>
struct PlaneLanes {
  using Lanes = Eigen::Array<float, L, 1>;
  Lanes nx = Lanes::Zero(), ny = Lanes::Zero(), nz = Lanes::Zero();
  Lanes d = Lanes::Constant(std::numeric_limits<float>::quiet_NaN());
  void set(int k, const Vec3f& n, float offset) {
    nx[k] = n.x();
    ny[k] = n.y();
    nz[k] = n.z();
    d[k] = offset;
  }
  template <int M>
  PlaneLanes<M> first() const {
    PlaneLanes<M> out;
    out.nx = nx.template head<M>();
    out.ny = ny.template head<M>();
    out.nz = nz.template head<M>();
    out.d = d.template head<M>();
    return out;
  }
  /// The signed distances of p to every plane, in the operation order of
  /// Vec3f::dot (so they equal n.dot(p) + d bit for bit).
  Lanes distances(float x, float y, float z) const { return ((nx * x + ny * y) + nz * z) + d; }
};

/// In a claim byte: the pixel lies plane_keep_sigmas depth sigmas in front
/// of its plane. The low bits are 1 + the claiming plane (0: none).
constexpr std::uint8_t kClaimInFront = 0x80;

/// Whether the `len` (1-8) claim bytes at `c` all belong to plane id
/// `mine`; if so, adds their in-front flags to `front`. One 8-byte load
/// instead of a loop (the bytes past `len` are read, not used).
inline bool same_claim_run(const std::uint8_t* c, int len, std::uint8_t mine, int* front) {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
  std::uint64_t word;
  std::memcpy(&word, c, sizeof word);
  const std::uint64_t used = len >= 8 ? ~std::uint64_t(0) : (std::uint64_t(1) << (8 * len)) - 1;
  constexpr std::uint64_t kOnes = 0x0101010101010101ull;
  if (((word & (kOnes * 0x7f)) ^ (kOnes * mine)) & used) return false;
  // The flags as 0/1 bytes, summed into the top byte by the multiply (at most 8: no carries).
  *front += int(((((word & (kOnes * 0x80)) >> 7) & used) * kOnes) >> 56);
  return true;
#else
  for (int x = 0; x < len; ++x) {
    if ((c[x] & std::uint8_t(~kClaimInFront)) != mine) return false;
  }
  for (int x = 0; x < len; ++x) *front += c[x] >> 7;
  return true;
#endif
}

/// remove_planes' full-resolution pass: for every pixel, the first of
/// `count` planes whose band holds it claims it (among the `usable` ones),
/// and each plane counts its claims (`inliers`) and the points clearly
/// behind it (`behind`, every point). Everything lives in locals: stores to
/// byte arrays may alias any object, so members would be reloaded per pixel.
template <int L>
void claim_pixels(const OrganizedView& view, const DominantPlaneOptions& po, float keep, const PlaneLanes<L>& planes,
                  int count, const std::uint8_t* usable, std::uint8_t* claim, std::size_t* inliers,
                  std::size_t* behind) {
  using Lanes = typename PlaneLanes<L>::Lanes;
  using Counts = Eigen::Array<std::int32_t, L, 1>;
  const std::size_t n = view.size(), stride = view.stride();
  const float* p = view.raw(0);
  const float t0 = po.distance_threshold, t2 = po.distance_per_metre2;
  const PlaneLanes<L> pl = planes;
  Counts back = Counts::Zero();
  std::size_t in[L] = {};
  for (std::size_t i = 0; i < n; ++i, p += stride) {
    const float z = p[2];
    const float band = t0 + t2 * z * z;  // DominantPlaneOptions::band
    const Lanes e = pl.distances(p[0], p[1], z);
    back += (e < -2.0f * band).template cast<std::int32_t>();  // false for NaN
    std::uint8_t c = 0;
    if (usable[i]) {
      for (int k = 0; k < count; ++k) {  // the first band that holds it
        if (!(std::abs(e[k]) <= band)) continue;
        ++in[k];
        c = std::uint8_t(k + 1) | (e[k] > keep * z * z ? kClaimInFront : 0);
        break;
      }
    }
    claim[i] = c;
  }
  for (int k = 0; k < L; ++k) {
    inliers[k] = in[k];
    behind[k] = std::size_t(back[k]);
  }
}

/// Step 1: removes up to max_planes dominant planes from `mask` and marks
/// each pixel it removes in ws->removed (all zeros on entry). Only
/// background planes go: a plane with more than a tenth of its inlier count
/// of points clearly behind it (the front plane of a large ring seen close
/// up, with the wall behind) is kept for the clusters and only excluded from
/// the further plane search.
///
/// Far away the plane's band (3 depth sigmas) is as deep as a valve's
/// stand-off from its wall (10 cm at 2.8 m): the back of the ring lies in
/// it. So a band point in front of the plane stays when most of the valid
/// pixels of its window lie more than plane_keep_sigmas depth sigmas in
/// front: the wall's own noise does that for about 7 % of its pixels,
/// independently, the back of a ring for most of them together.
///
/// The result is that of a sequential search (find_dominant_plane on the
/// pixels no earlier plane's band holds, stopping at the first plane with
/// too few inliers), computed with one full-resolution pass instead of
/// several per plane: each plane's RANSAC and refinement see only the
/// sample grid, so the candidate planes are found on the samples first,
/// and the full-resolution counts that accept them (inliers, points behind)
/// come from a single pass in which the first candidate whose band holds a
/// pixel claims it.
inline void remove_planes(const OrganizedView& view, const ClusterModelOptions& o, std::size_t valid,
                          std::vector<std::uint8_t>* mask, std::vector<Plane3d>* planes, ClusterModelsWorkspace* ws) {
  constexpr int kMaxPlanes = 8;  // ClusterModelOptions::validate bounds max_planes
  Vec3f normal[kMaxPlanes];
  float offset[kMaxPlanes];
  Plane3d found[kMaxPlanes];
  int candidates = 0;
  grid_samples(view, o.plane.sample_step, *mask, &ws->plane_samples);
  std::vector<Vec3f>& samples = ws->plane_samples;
  for (; candidates < o.max_planes; ++candidates) {
    int iterations = 0;
    Plane3d plane;
    if (plane_of_samples(samples, o.plane, &ws->plane_score, &plane, &iterations) != PlaneStatus::kOk) break;
    const Vec3f n = plane.normal.cast<float>();
    const float d = float(plane.offset);
    found[candidates] = plane;
    normal[candidates] = n;
    offset[candidates] = d;
    // The next search sees the samples outside this band (the same float test as the full-resolution pass).
    samples.erase(std::remove_if(samples.begin(), samples.end(),
                                 [&](const Vec3f& p) { return std::abs(n.dot(p) + d) <= o.plane.band(p.z()); }),
                  samples.end());
  }
  if (candidates == 0) return;

  // The single full-resolution pass. claim: 0 none, else 1 + the claiming
  // plane, with kClaimInFront set when the pixel lies plane_keep_sigmas depth
  // sigmas in front of that plane.
  PlaneLanes<kMaxPlanes> lanes;
  for (int k = 0; k < candidates; ++k) lanes.set(k, normal[k], offset[k]);
  const float keep = float(o.plane_keep_sigmas * o.refinement.axial_sigma_per_m2);
  std::size_t inliers[kMaxPlanes] = {}, behind[kMaxPlanes] = {};
  ws->plane_claim.assign(view.size() + 8, 0);  // + 8: same_claim_run reads whole words
  if (candidates <= 4) {
    claim_pixels(view, o.plane, keep, lanes.first<4>(), candidates, mask->data(), ws->plane_claim.data(),
                 inliers, behind);
  } else {
    claim_pixels(view, o.plane, keep, lanes, candidates, mask->data(), ws->plane_claim.data(), inliers, behind);
  }

  // The planes the sequential search accepts: those before the first with too few inliers.
  const double needed = std::max(double(o.plane.min_inliers), o.min_plane_fraction * double(valid));
  // What a claim byte does to the mask: 0 nothing, 1 remove, 2 remove unless its window is in front.
  const bool rescue = o.plane_keep_fraction < 1 && o.plane_keep_window > 0;
  std::uint8_t action[256] = {};
  int accepted = 0;
  for (; accepted < candidates && double(inliers[accepted]) >= needed; ++accepted) {
    if (double(behind[accepted]) > 0.1 * double(inliers[accepted])) continue;  // not background: kept
    planes->push_back(found[accepted]);
    action[accepted + 1] = 1;
    action[(accepted + 1) | kClaimInFront] = rescue ? 2 : 1;
  }
  const int w = view.width(), h = view.height(), half = o.plane_keep_window;
  const std::uint8_t* claim = ws->plane_claim.data();
  std::uint8_t* out = mask->data();
  std::uint8_t* removed = ws->removed.data();
  const std::size_t size = view.size();
  for (std::size_t i = 0; i < size; ++i) {
    const std::uint8_t a = action[claim[i]];
    if (a == 0) continue;
    if (a == 2) {
      // Part of something in front when most valid pixels of its window lie
      // in front of this plane too.
      const std::uint8_t mine = claim[i] & std::uint8_t(~kClaimInFront);
      const int k = mine - 1;
      const Pixel px = view.pixel(i);
      const int x0 = std::max(0, px.u - half), x1 = std::min(w - 1, px.u + half);
      int front = 0, seen = 0;
      for (int y = std::max(0, px.v - half); y <= std::min(h - 1, px.v + half); ++y) {
        const std::size_t row = view.index(0, y);
        for (int xs = x0; xs <= x1; xs += 8) {
          const int len = std::min(8, x1 - xs + 1);
          if (same_claim_run(claim + row + xs, len, mine, &front)) {  // the common case: all this plane's
            seen += len;
            continue;
          }
          for (int x = xs; x < xs + len; ++x) {
            const std::size_t j = row + std::size_t(x);
            if ((claim[j] & std::uint8_t(~kClaimInFront)) == mine) {  // the flag is in the claim
              ++seen;
              front += claim[j] >> 7;
            } else if (view.is_valid(j)) {
              const Vec3f q = view.point(j);
              ++seen;
              front += normal[k].dot(q) + offset[k] > keep * q.z() * q.z() ? 1 : 0;
            }
          }
        }
      }
      if (double(front) > o.plane_keep_fraction * double(seen)) continue;
    }
    out[i] = 0;
    removed[i] = 1;
  }
}

/// Copies `idx` of ws->points / ws->grid (by index) to the front, keeping order.
inline void keep_points(ClusterModelsWorkspace* ws, const std::vector<std::uint8_t>& drop) {
  std::size_t w = 0;
  for (std::size_t i = 0; i < ws->points.size(); ++i) {
    if (drop[i]) continue;
    ws->points[w] = ws->points[i];
    ws->grid[w] = ws->grid[i];
    ++w;
  }
  ws->points.resize(w);
  ws->grid.resize(w);
}

/// Tolerances of the ring tests at depth z for a ring of tube radius a.
inline RingTolerances ring_tolerances(const ClusterModelOptions& o, double z, double a, double focal_px) {
  RingTolerances t;
  t.focal_px = focal_px;
  t.noise_sigmas = o.noise_sigmas;
  t.sensor = o.refinement;
  const double sa = o.refinement.axial_sigma_per_m2 * z * z, sl = o.refinement.lateral_sigma_per_m * z;
  t.margin = 0.005 + o.noise_sigmas * sl;
  t.slab_height = std::max(2.0 * a, 0.02) + o.noise_sigmas * sa;
  return t;
}

/// A closed-form circle of a ring's points: the PCA plane, then Kasa's
/// algebraic circle fit to the points projected on it (in the frame of the
/// centroid, for conditioning). No start value, so no local minimum: the
/// start of the torus fit. False for fewer than 5 points or a degenerate fit.
inline bool algebraic_circle(Span<const Vec3f> pts, Circle3d* out) {
  if (pts.size() < 5) return false;
  PointMoments m;
  for (const Vec3f& p : pts) m.add(p);
  const PrincipalAxes pa = principal_axes(m);
  const Vec3d n = pa.normal(), t1 = pa.axes.col(2), t2 = pa.axes.col(1);
  // The normal equations of rows (x, y, 1) against -(x^2 + y^2): their six
  // distinct sums, not the 3x3 outer product per point.
  double sxx = 0, sxy = 0, syy = 0, sx = 0, sy = 0, ssx = 0, ssy = 0, ss = 0;
  for (const Vec3f& p : pts) {
    const Vec3d d = p.cast<double>() - pa.centroid;
    const double x = d.dot(t1), y = d.dot(t2), s = x * x + y * y;
    sxx += x * x, sxy += x * y, syy += y * y, sx += x, sy += y;
    ssx += s * x, ssy += s * y, ss += s;
  }
  Mat3d ata;
  ata << sxx, sxy, sx, sxy, syy, sy, sx, sy, double(pts.size());
  const Vec3d def = ata.ldlt().solve(Vec3d(-ssx, -ssy, -ss));
  const double cx = -0.5 * def.x(), cy = -0.5 * def.y();
  const double r2 = cx * cx + cy * cy - def.z();
  if (!def.allFinite() || !(r2 > 0)) return false;
  *out = Circle3d{pa.centroid + cx * t1 + cy * t2, n, std::sqrt(r2)};
  return true;
}

/// Torus fit on at most `limit` points of `pts` (a random subset), from
/// the centre circle `start` and tube radius a0, with the tube radius free
/// or held (`fixed_tube`).
inline RingFit fit_torus_subset(Span<const Vec3f> pts, const Circle3d& start, double a0, const ClusterModelOptions& o,
                                std::size_t limit, bool fixed_tube, std::vector<Vec3f>* subset, std::uint64_t seed) {
  Span<const Vec3f> use = pts;
  if (pts.size() > limit) {
    SplitMix64 rng(seed);
    subset->resize(limit);
    for (auto& p : *subset) p = pts[rng.below(std::uint32_t(pts.size()))];
    use = *subset;
  }
  RingFit fit = fixed_tube ? refine_torus_fixed_tube(use, start, a0, o.refinement) : refine_torus(use, start, a0, o.refinement);
  if (fit.circle.normal.dot(-fit.circle.centre) < 0) fit.circle.normal = -fit.circle.normal;  // toward the sensor
  return fit;
}

/// The first guess of a ring from its points, without a fit: the algebraic
/// circle of the points (about the tube's visible front), the tube radius
/// from their spread across the rays, and the centre moved back by 0.8 a:
/// the visible half of a tube lies on average pi/4 a in front of its centre
/// circle.
inline bool initial_ring(Span<const Vec3f> pts, const ClusterModelOptions& o, RingFit* out) {
  Circle3d front;
  if (!algebraic_circle(pts, &front)) return false;
  if (front.normal.dot(-front.centre) < 0) front.normal = -front.normal;
  out->tube_radius = std::clamp(lateral_tube_radius(pts, front), o.min_tube_radius, o.max_tube_radius);
  out->circle = front;
  out->circle.centre -= 0.8 * out->tube_radius * front.normal;
  return true;
}

}  // namespace detail

}  // namespace cpatch

#include "cpatch/detect/detail/cluster_models_impl.hpp"
