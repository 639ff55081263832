#pragma once
// The per-cluster steps of Method I (cluster_models.hpp); not API.

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace cpatch {
namespace detail {

/// The unclaimed points of cluster k into ws->points / ws->grid: all of
/// them when at most `limit` (0: no limit), else a random subset of about
/// `limit` (deterministic from `seed`). ws->point_scale receives the
/// unclaimed count over the kept count, by which the ring tests scale their
/// point counts.
inline void gather_cluster(const OrganizedView& view, const GridClusters& clusters, std::size_t k,
                           ClusterModelsWorkspace* ws, std::size_t limit = 0, std::uint64_t seed = 1) {
  // Locals and preallocated outputs, not ws's members and push_back per
  // point: the stores would make the compiler reload them every point.
  const Span<const std::uint32_t> members = clusters.cluster(k);
  const std::uint8_t* const claimed = ws->claimed.empty() ? nullptr : ws->claimed.data();
  std::size_t unclaimed = members.size();
  if (claimed) {
    for (std::uint32_t i : members) unclaimed -= claimed[i] != 0 ? 1 : 0;
  }
  const bool all = limit == 0 || unclaimed <= limit;
  // Keep a point when a 32-bit draw falls below limit / unclaimed of 2^32.
  const auto keep_below = all ? 0 : std::uint64_t((double(limit) / double(unclaimed)) * 4294967296.0);
  SplitMix64 rng(seed);
  ws->points.resize(unclaimed);
  ws->grid.resize(unclaimed);
  Vec3f* const points = ws->points.data();
  std::uint32_t* const grid = ws->grid.data();
  const float* const xyz = view.raw(0);
  const std::size_t stride = view.stride();
  std::size_t kept = 0;
  for (std::uint32_t i : members) {
    if (claimed && claimed[i]) continue;
    if (!all && (rng.next() >> 32) >= keep_below) continue;
    points[kept] = Eigen::Map<const Vec3f>(xyz + std::size_t(i) * stride);
    grid[kept++] = i;
  }
  ws->points.resize(kept);
  ws->grid.resize(kept);
  ws->point_scale = kept == 0 ? 1.0 : double(unclaimed) / double(kept);
}

/// Ring statistics measured on a subset standing for `scale` times as many
/// points: the counts scaled up (fractions and ratios are unchanged).
inline RingStatistics scale_counts(RingStatistics s, double scale) {
  if (scale == 1.0) return s;
  auto up = [scale](std::size_t n) { return std::size_t(std::lround(double(n) * scale)); };
  s.slab_points = up(s.slab_points);
  s.ring_points = up(s.ring_points);
  s.hole_points = up(s.hole_points);
  for (auto& n : s.sectors) n = std::uint32_t(up(n));
  s.density *= scale;
  return s;
}

inline void cluster_boxes(const OrganizedView& view, const GridClusters& clusters, ClusterModelsWorkspace* ws) {
  ws->box_lo.assign(clusters.size(), Vec3f::Constant(std::numeric_limits<float>::infinity()));
  ws->box_hi.assign(clusters.size(), Vec3f::Constant(-std::numeric_limits<float>::infinity()));
  const float* data = view.raw(0);
  const std::size_t stride = view.stride();
  for (std::size_t k = 0; k < clusters.size(); ++k) {
    // Locals, not ws->box_*[k] per point (0.12-0.28 -> 0.04-0.09 ms a plant
    // wall); the raw pointer spares view.point's reload of the view's data
    // pointer and stride per point (up to a fifth more, measured).
    Vec3f lo = ws->box_lo[k], hi = ws->box_hi[k];
    for (std::uint32_t i : clusters.cluster(k)) {
      const Vec3f p = Eigen::Map<const Vec3f>(data + std::size_t(i) * stride);
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    ws->box_lo[k] = lo;
    ws->box_hi[k] = hi;
  }
}

/// The size ranges and ring tests; `coverage` is min_coverage,
/// min_partial_coverage or whole_ring_coverage, `density` min_ring_density
/// or split_arc_density. The hole test needs the see-through measurement,
/// which only the final test has (`final_test`): the hole is emptier than
/// the ring band, or it is a whole ring whose hub fills the hole's test
/// region while the wall shows around it (see max_hub_hole_ratio).
inline bool ring_passes(const ClusterModelOptions& o, const RingFit& ring, const RingStatistics& s, double coverage,
                        double density, bool final_test = false) {
  const bool empty_hole = s.hole_ratio <= o.max_hole_ratio;
  const bool hub_in_hole = s.hole_ratio <= o.max_hub_hole_ratio && s.coverage >= o.whole_ring_coverage;
  const bool hole = (empty_hole || hub_in_hole) && s.see_through >= o.min_see_through;
  return ring.circle.radius >= o.min_radius && ring.circle.radius <= o.max_radius &&
         ring.tube_radius >= o.min_tube_radius && ring.tube_radius <= o.max_tube_radius &&
         s.ring_points >= o.min_ring_points && s.density >= density &&
         s.inlier_fraction >= o.min_inlier_fraction && s.coverage >= coverage && (!final_test || hole);
}

/// The density an arc of this coverage needs to go on as a split arc (see
/// complete_split_arcs): min_ring_density scaled down by coverage / min_coverage.
inline double split_arc_density(const ClusterModelOptions& o, double coverage) {
  return o.min_coverage > 0 ? o.min_ring_density * std::min(1.0, coverage / o.min_coverage) : o.min_ring_density;
}

/// Pixels added on every side of a projected window where the grid's
/// points may sit up to about a pixel off their own (estimated intrinsics).
constexpr int kWindowPadPx = 2;
/// The largest RMS reprojection error of estimated intrinsics under which
/// the windows are used (ClusterModelsWorkspace::grid_projects) [px].
constexpr double kWindowedRmsPx = 0.25;

/// The pixel window, padded by kWindowPadPx, that holds every grid point
/// within `radius` of `centre` (when ws->grid_projects).
inline PixelWindow padded_ball_window(const ClusterModelsWorkspace& ws, const Vec3d& centre, double radius) {
  // The float centre lies within float rounding of the double one.
  const float r = float(radius + 1e-6 * (1.0 + centre.norm()));
  PixelWindow w = projected_ball_window(ws.intrinsics, centre.cast<float>(), r);
  if (w.empty()) return w;
  const int last_u = ws.intrinsics.width - 1, last_v = ws.intrinsics.height - 1;
  w.u0 = std::max(0, w.u0 - kWindowPadPx);
  w.v0 = std::max(0, w.v0 - kWindowPadPx);
  w.u1 = std::min(last_u, w.u1 + kWindowPadPx);
  w.v1 = std::min(last_v, w.v1 + kWindowPadPx);
  return w;
}

/// The first element of the ascending range [at, end) that is not below x
/// (kAbove: that is above x), found by doubling steps from `at`, then
/// bisection: O(log distance), for searches that move forward a little.
template <bool kAbove>
const std::uint32_t* gallop(const std::uint32_t* at, const std::uint32_t* end, std::uint32_t x) {
  auto before = [x](std::uint32_t e) { return kAbove ? e <= x : e < x; };
  if (at == end || !before(*at)) return at;
  const std::size_t n = std::size_t(end - at);
  std::size_t passed = 0, step = 1;  // at[passed] lies before x
  while (step < n && before(at[step])) {
    passed = step;
    step *= 2;
  }
  const std::uint32_t* lo = at + passed + 1;
  const std::uint32_t* hi = at + std::min(step, n);
  return kAbove ? std::upper_bound(lo, hi, x) : std::lower_bound(lo, hi, x);
}

/// Calls f(first, last) for each run [first, last) of `sorted` (grid indices
/// in ascending order, rows of `width` pixels) inside window `w`, row by
/// row: galloping searches over a cluster's indices, so the points outside
/// the window cost next to nothing (a pipe cluster beside a ring holds
/// thousands).
template <typename F>
void for_each_window_run(Span<const std::uint32_t> sorted, std::size_t width, const PixelWindow& w, F f) {
  if (w.empty()) return;
  const std::uint32_t* const begin = sorted.data();
  const std::uint32_t* const end = begin + sorted.size();
  const std::uint32_t* at = begin;
  for (std::size_t v = std::size_t(w.v0); v <= std::size_t(w.v1) && at != end;) {
    const std::size_t row = v * width;
    at = gallop<false>(at, end, std::uint32_t(row + std::size_t(w.u0)));
    if (at == end) break;
    const std::uint32_t* stop = gallop<true>(at, end, std::uint32_t(row + std::size_t(w.u1)));
    if (stop != at) f(std::size_t(at - begin), std::size_t(stop - begin));
    at = stop;
    // On to the next row holding a point (rows between hold none).
    v = std::max(v + 1, at == end ? v + 1 : std::size_t(*at) / width);
  }
}

/// The radius about a ring's centre that holds its region (ring_statistics'
/// slab: out to the ring's outer edge, from slab_height behind the plane to
/// `front` ahead of it).
inline double ring_region_reach(const RingFit& ring, const RingTolerances& tol) {
  const double a = std::max(ring.tube_radius, 0.0), r = ring.circle.radius;
  return std::hypot(std::max(tol.slab_height, r + a), r + a + tol.margin);
}

/// Unclaimed points of every cluster near `ring` that lie in its slab, into
/// ws->expanded / ws->expanded_grid, in cluster order and grid order within.
inline void gather_slab(const OrganizedView& view, const GridClusters& clusters, const RingFit& ring,
                        const RingTolerances& tol, ClusterModelsWorkspace* ws) {
  ws->expanded.clear();
  ws->expanded_grid.clear();
  const Circle3d& c = ring.circle;
  const double outer = c.radius + ring.tube_radius + tol.margin;
  const double front = std::max(tol.slab_height, c.radius + ring.tube_radius);  // as ring_statistics
  const float reach = float(outer + front);
  const Vec3f lo = c.centre.cast<float>() - Vec3f::Constant(reach), hi = c.centre.cast<float>() + Vec3f::Constant(reach);
  auto take = [&](std::uint32_t i) {
    if (ws->claimed[i]) return;
    const Vec3d d = Vec3f(view.point(i)).cast<double>() - c.centre;
    const double h = c.normal.dot(d);
    if (h < -tol.slab_height || h > front || (d - h * c.normal).norm() > outer) return;
    ws->expanded.emplace_back(view.point(i));
    ws->expanded_grid.push_back(i);
  };
  // The slab lies in the window of the region's ball: on plant walls the
  // clusters near a ring are mostly pipe and bracket outside it.
  const PixelWindow window = ws->grid_projects ? padded_ball_window(*ws, c.centre, ring_region_reach(ring, tol)) : PixelWindow{};
  for (std::size_t k = 0; k < clusters.size(); ++k) {
    if ((ws->box_lo[k].array() > hi.array()).any() || (ws->box_hi[k].array() < lo.array()).any()) continue;
    const Span<const std::uint32_t> idx = clusters.cluster(k);
    if (!ws->grid_projects) {
      for (std::uint32_t i : idx) take(i);
      continue;
    }
    for_each_window_run(idx, ws->width, window, [&](std::size_t first, std::size_t last) {
      for (std::size_t j = first; j < last; ++j) take(idx[j]);
    });
  }
}

/// Alternates selecting the ring points of `pts` under the current torus
/// and refitting on them (so spokes, hub and stem stop pulling the fit),
/// then fixes the tube radius from the silhouette width and refits once
/// more: with the tube radius fixed, depth noise can no longer trade it
/// against the centre's position along the axis. False when too few ring
/// points remain.
inline bool polish_ring(Span<const Vec3f> pts, ClusterModelOptions o, double z, std::uint64_t seed,
                        std::size_t limit, int passes, ClusterModelsWorkspace* ws, RingFit* ring, double scale = 1.0) {
  for (int pass = 0; pass < passes; ++pass) {
    ws->flags.resize(pts.size());
    ring_statistics(pts, *ring, ring_tolerances(o, z, ring->tube_radius, ws->focal_px), ws->flags.data());
    ws->fit.clear();
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (ws->flags[i] == 1) ws->fit.push_back(pts[i]);
    }
    if (double(ws->fit.size()) * scale < double(o.min_ring_points)) return false;
    const double a = std::clamp(ring->tube_radius, o.min_tube_radius, o.max_tube_radius);
    *ring = fit_torus_subset(ws->fit, ring->circle, a, o, limit, false, &ws->subset, seed + std::uint64_t(pass));
  }
  const double a = std::clamp(lateral_tube_radius(ws->fit, ring->circle), o.min_tube_radius, o.max_tube_radius);
  *ring = fit_torus_subset(ws->fit, ring->circle, a, o, limit, true, &ws->subset, seed + 7);
  return true;
}

/// Fraction of the ring points (flags 1 of ws->expanded) next to a pixel of
/// a removed plane: the leftovers of a noisy plane are sparse pixels among
/// plane pixels, a real ring is a dense band touching the wall only at its edges.
inline double plane_contact(const ClusterModelsWorkspace& ws) {
  const std::size_t w = ws.width, n = ws.removed.size();
  std::size_t ring = 0, touching = 0;
  for (std::size_t k = 0; k < ws.expanded.size(); ++k) {
    if (ws.flags[k] != 1) continue;
    ++ring;
    const std::size_t i = ws.expanded_grid[k];
    bool t = false;
    for (const std::size_t j : {i - 1, i + 1, i - w, i + w}) {
      if (j < n && ws.removed[j]) t = true;  // unsigned wrap-around gives j >= n
    }
    touching += t ? 1 : 0;
  }
  return ring ? double(touching) / double(ring) : 0.0;
}

constexpr double kSeeThroughSamples = 1024;

/// Calls f(i) for the valid pixels i of a regular lattice of at most about
/// kSeeThroughSamples pixels whose ray meets the plane of `c` at a distance
/// in [inner, outer] from its centre: a fraction needs no more pixels, and
/// a large ring close up spans 10^5.
template <typename F>
void for_each_plane_pixel(const OrganizedView& view, const PinholeIntrinsics& k, const Circle3d& c, double inner,
                          double outer, F f) {
  const PixelWindow w = projected_ball_window(k, c.centre.cast<float>(), float(outer));
  const double area = double(w.u1 - w.u0 + 1) * double(w.v1 - w.v0 + 1);
  const int step = std::max(1, int(std::ceil(std::sqrt(area / kSeeThroughSamples))));
  for (int v = w.v0; v <= w.v1; v += step) {
    for (int u = w.u0; u <= w.u1; u += step) {
      const Vec3d ray((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const double den = c.normal.dot(ray);
      if (std::abs(den) < 1e-9) continue;
      const double r2 = ((c.normal.dot(c.centre) / den) * ray - c.centre).squaredNorm();  // where the ray meets the plane
      if (r2 < inner * inner || r2 > outer * outer) continue;
      const std::size_t i = view.index(u, v);
      if (view.is_valid(i)) f(i);
    }
  }
}

/// Of the valid pixels whose ray crosses the ring's hole (inside R - a -
/// margin on the ring's plane), the fraction that see a surface more than
/// `behind` behind the ring's plane: a valve's hole shows the wall through
/// its spokes, a sphere, a gauge or a box face does not.
inline double see_through(const OrganizedView& view, const PinholeIntrinsics& k, const RingFit& ring,
                          const RingTolerances& tol, double behind_m) {
  const Circle3d& c = ring.circle;
  const double hole = c.radius - ring.tube_radius - tol.margin;
  if (!(hole > 0)) return 0.0;
  std::size_t behind = 0, seen = 0;
  for_each_plane_pixel(view, k, c, 0.0, hole, [&](std::size_t i) {
    ++seen;
    behind += c.normal.dot(Vec3f(view.point(i)).cast<double>() - c.centre) < -behind_m ? 1 : 0;
  });
  return seen ? double(behind) / double(seen) : 0.0;
}

/// How far behind the ring's plane a surface seen through the hole must lie
/// to count as seen through: a tube radius plus see_through_sigmas depth sigmas.
inline double see_through_depth(const ClusterModelOptions& o, const RingFit& ring, double z) {
  return ring.tube_radius + o.see_through_sigmas * o.refinement.axial_sigma_per_m2 * z * z;
}

/// Sectors without ring points where the ring's front would be hidden: the
/// pixel where the tube's near side projects sees something clearly in
/// front of it (a bar, a pipe) or no return. A bar across a ring hides an
/// arc that is then not held against its coverage; an elbow's missing half
/// shows the wall behind and still counts as missing. So do two cases that
/// would otherwise pass an elbow or a pipe arc as a whole ring: a front
/// that projects outside the image (an elbow cut by the image border looks
/// like a ring cut by it), and a removed plane's pixel (`removed`) in front
/// of it (the fitted circle runs into the wall or floor, which a wheel on
/// that wall cannot).
inline int occluded_sectors(const OrganizedView& view, const PinholeIntrinsics& k, const RingFit& ring,
                            const RingStatistics& s, double margin, const std::vector<std::uint8_t>& removed) {
  const Circle3d& c = ring.circle;
  Vec3d t1, t2;
  detail::tangent_basis(c.normal, &t1, &t2);
  const double need = std::max(1.0, 0.25 * double(s.ring_points) / 36.0);
  int hidden = 0;
  for (int sec = 0; sec < 36; ++sec) {
    if (double(s.sectors[std::size_t(sec)]) >= need) continue;
    const double ang = -kPi<double> + (sec + 0.5) * (2 * kPi<double> / 36.0);
    const Vec3d on = c.centre + c.radius * (std::cos(ang) * t1 + std::sin(ang) * t2);
    const Vec3d front = on - ring.tube_radius * on.normalized();  // the tube's point nearest the sensor
    if (!(front.z() > 0)) continue;
    const Vec2<double> px = k.project(front);
    const int u = int(std::lround(px.x())), v = int(std::lround(px.y()));
    if (!view.contains(u, v)) continue;
    const std::size_t i = view.index(u, v);
    if (i < removed.size() && removed[i]) continue;
    if (!view.is_valid(i) || double(view.point(i).z()) < front.z() - margin) ++hidden;
  }
  return hidden;
}

/// Refits `ring` on the ring points of ws->expanded and tests it, with
/// `coverage` the coverage it needs; on success appends the valve and
/// claims its slab.
inline bool complete_ring(const ClusterModelOptions& o, std::uint32_t cluster, double z, std::uint64_t seed,
                          RingFit ring, double coverage, ClusterModelsWorkspace* ws, std::vector<ValveDetection>* valves) {
  if (!polish_ring(ws->expanded, o, z, seed, o.max_fit_points, 2, ws, &ring)) return false;
  RingStatistics stats = ring_statistics(ws->expanded, ring, ring_tolerances(o, z, ring.tube_radius, ws->focal_px), ws->flags.data());
  stats.plane_contact = plane_contact(*ws);
  stats.see_through = see_through(*ws->view, ws->intrinsics, ring, ring_tolerances(o, z, ring.tube_radius, ws->focal_px),
                                  see_through_depth(o, ring, z));
  stats.occluded_sectors = occluded_sectors(*ws->view, ws->intrinsics, ring, stats,
                                            0.02 + o.noise_sigmas * o.refinement.axial_sigma_per_m2 * z * z, ws->removed);
  if (stats.occluded_sectors < 36) stats.coverage = covered_sectors(stats) / double(36 - stats.occluded_sectors);
  const bool passed =
      ring_passes(o, ring, stats, coverage, o.min_ring_density, true) && stats.plane_contact <= o.max_plane_contact;
  if (ws->candidates) ws->candidates->push_back({cluster, true, passed, ring, stats});
  if (!passed) return false;
  ValveDetection v;
  v.ring = ring.circle;
  v.tube_radius = ring.tube_radius;
  v.cluster = cluster;
  v.stats = stats;
  v.fit = ring.report;
  for (std::size_t i = 0; i < ws->expanded.size(); ++i) {
    if (ws->flags[i] == 1) v.inliers.push_back(ws->expanded_grid[i]);
    if (ws->flags[i] != 0) ws->claimed[ws->expanded_grid[i]] = 1;  // the whole slab: ring, spokes, hub
  }
  valves->push_back(std::move(v));
  return true;
}

/// The RANSAC circle model for ring fronts among `pts` at depth about z,
/// with radii from min_radius up: RANSAC sees the tube's front, up to a
/// tube radius off the centre circle.
inline RayCircleModel ring_circle_model(Span<const Vec3f> pts, const ClusterModelOptions& o, double z, double min_radius) {
  const double sa = o.refinement.axial_sigma_per_m2 * z * z, sl = o.refinement.lateral_sigma_per_m * z;
  RayCircleModel m;
  m.points = pts;
  m.min_radius = min_radius;
  m.max_radius = o.max_radius + o.max_tube_radius;
  const double tl = o.max_tube_radius + o.noise_sigmas * sl, ta = o.max_tube_radius + o.noise_sigmas * sa;
  m.inv_lateral2 = 1.0 / (tl * tl);
  m.inv_axial2 = 1.0 / (ta * ta);
  return m;
}

inline RansacOptions ring_circle_ransac(const ClusterModelOptions& o) {
  RansacOptions ro = o.circle_ransac;
  ro.threshold = 1.0;  // ring_circle_model's distances are in tolerances
  if (ro.max_sample_span == 0) ro.max_sample_span = 2.0 * (o.max_radius + o.max_tube_radius);
  return ro;
}

/// The grid indices of the slab complete_ring just claimed (flags != 0 of
/// ws->expanded), into `out`.
inline void slab_claims(const ClusterModelsWorkspace& ws, std::vector<std::uint32_t>* out) {
  out->clear();
  for (std::size_t i = 0; i < ws.expanded.size(); ++i) {
    if (ws.flags[i] != 0) out->push_back(ws.expanded_grid[i]);
  }
}

inline void set_claims(const std::vector<std::uint32_t>& idx, std::uint8_t value, ClusterModelsWorkspace* ws) {
  for (std::uint32_t i : idx) ws->claimed[i] = value;
}

/// A first guess's density, before any fit, must reach this fraction of
/// min_ring_density. The quick polish seldom raises it by much: of 2488
/// guesses polished on the experiment and plant walls 1-220 (both noises),
/// the 795 below 0.75 of it gave 2 promising rings (both with a tube radius
/// guessed 50 % too wide: density goes with 1 / a), and skipping them
/// changes no score there (found, false, duplicates, median errors).
constexpr double kGuessDensityFraction = 0.75;

/// What a search may demand of a ring beyond the usual tests (the local
/// searches want whole rings, from the first guess on).
struct RingDemands {
  double guess_coverage = 0;  ///< of the first guess, on the search's points
  double final_coverage = 0;  ///< of the completed ring
};

/// From a first guess `ring` on `pts` (standing for `scale` times as many
/// points) to a valve: cheap evidence first, on the guess, then fits on a
/// third of the points, so most guesses die before any least squares; a
/// promising ring that `wanted` accepts is completed from the slab of
/// every cluster (complete_ring). `demands` may raise the coverage the
/// guess and the completed ring need. True when it appended a valve.
template <typename Wanted>
bool grow_ring(const OrganizedView& view, const GridClusters& clusters, const ClusterModelOptions& o,
               std::uint32_t cluster, double z, std::uint64_t seed, Span<const Vec3f> pts, double scale, RingFit ring,
               Wanted wanted, ClusterModelsWorkspace* ws, std::vector<ValveDetection>* valves,
               RingDemands demands = {}) {
  const RingTolerances guess_tol = ring_tolerances(o, z, ring.tube_radius, ws->focal_px);
  // The see-through test reads at most kSeeThroughSamples pixels of the
  // hole, fewer than the cluster's points: it goes first, and it rejects
  // spheres, boxes, gauges and pipe arcs (most guesses) before any fit.
  if (!(see_through(view, ws->intrinsics, ring, guess_tol, see_through_depth(o, ring, z)) >=
        o.early_see_through_fraction * o.min_see_through)) {
    return false;
  }
  const RingStatistics guess = scale_counts(ring_statistics(pts, ring, guess_tol), scale);
  if (!(guess.ring_points >= o.min_ring_points &&
        guess.coverage >= std::max(o.min_partial_coverage, demands.guess_coverage) &&
        guess.density >= kGuessDensityFraction * o.min_ring_density)) {
    return false;
  }
  ClusterModelOptions quick = o;  // the cluster-level test needs a fair fit, not the final one
  quick.refinement.max_iterations = std::min(o.refinement.max_iterations, 8);
  if (!polish_ring(pts, quick, z, seed + 3, std::max<std::size_t>(50, o.max_fit_points / 4), 1, ws, &ring, scale)) {
    return false;
  }
  const RingTolerances tol = ring_tolerances(o, z, ring.tube_radius, ws->focal_px);
  const RingStatistics stats = scale_counts(ring_statistics(pts, ring, tol), scale);
  // split_arc_density <= min_ring_density: one test covers both kinds of
  // arc, and a passing arc below min_ring_density is a split arc.
  const double density = o.complete_split_arcs ? split_arc_density(o, stats.coverage) : o.min_ring_density;
  const bool passes = ring_passes(o, ring, stats, o.min_partial_coverage, density);
  const bool split = passes && stats.density < o.min_ring_density;
  const bool promising = passes && wanted(ring, stats);
  if (ws->candidates) ws->candidates->push_back({cluster, false, promising, ring, stats});
  if (!promising) return false;
  gather_slab(view, clusters, ring, tol, ws);
  if (split) {
    // A split arc's completion must gather the rest of its ring, and the
    // slab under the arc's own ring tells before any fit whether it can:
    // of 176 split arcs on the experiment and walls 1-80 (both noises),
    // this stopped 168, and 2 of the other 8 became valves. Without it the
    // clustering and circle fits were a fifth slower on plant walls (11.0
    // against 9.4 ms a frame).
    const RingStatistics slab = ring_statistics(ws->expanded, ring, tol);
    if (!(slab.coverage >= o.min_coverage && slab.density >= o.min_ring_density)) return false;
  }
  const double coverage = split ? std::max(o.min_coverage, o.whole_ring_coverage) : o.min_coverage;
  return complete_ring(o, cluster, z, seed + 2, ring, std::max(coverage, demands.final_coverage), ws, valves);
}

/// Of the valid pixels whose ray crosses the ring's plane in the band just
/// outside the ring (from its outer edge out by half a ring radius), the
/// fraction that see a point of the ring's layer there, not of a removed
/// plane: about 0 around a whole wheel (the wall shows there, or nothing),
/// more where the ring is part of a larger one.
inline double outer_layer_fraction(const OrganizedView& view, const PinholeIntrinsics& k, const RingFit& ring,
                                   const RingTolerances& tol, double depth_tolerance,
                                   const std::vector<std::uint8_t>& removed) {
  const Circle3d& c = ring.circle;
  const double a = ring.tube_radius, inner = c.radius + a + tol.margin, outer = inner + 0.5 * c.radius;
  const double layer = a + depth_tolerance;
  std::size_t in = 0, seen = 0;
  for_each_plane_pixel(view, k, c, inner, outer, [&](std::size_t i) {
    ++seen;
    if (i < removed.size() && removed[i]) return;
    const Vec3d d = Vec3f(view.point(i)).cast<double>() - c.centre;
    const double h = c.normal.dot(d);
    if (std::abs(h) > layer) return;
    const double rho2 = (d - h * c.normal).squaredNorm();
    in += rho2 > inner * inner && rho2 < outer * outer ? 1 : 0;
  });
  return seen ? double(in) / double(seen) : 0.0;
}

/// Whether `centre` lies inside the hole of valve `big`.
inline bool inside_hole(const Vec3d& centre, const ValveDetection& big) {
  return (centre - big.ring.centre).norm() < big.ring.radius - big.tube_radius;
}

/// A circle through one half of a partly hidden wheel and through its hub
/// and spokes can pass every ring test at about 0.6 of the wheel's radius,
/// its centre some 0.6 R off the wheel's; the wheel's other half is then
/// too short an arc to be found. So a valve just found whose outer band
/// shows points of its layer (larger_ring_evidence; around a whole wheel
/// the wall shows there) is checked against a larger ring around it:
/// RANSAC over the layer points of every cluster within three times its
/// radius, for circles that reach half a tube radius beyond its centre
/// circle (else RANSAC finds it again), whose radius is at most 2.5 times
/// its own and which enclose its centre, then the steps of any first guess.
/// A larger ring that passes every test, holds more ring points and has
/// the valve's centre inside its hole replaces it: a wheel's parts make no
/// ring larger than the wheel, and wheels do not nest. True when it did;
/// a ring that replaced another is checked again without the evidence
/// test: it may still be a part, with less of the wheel outside it.
inline bool prefer_larger_ring(const OrganizedView& view, const GridClusters& clusters, const ClusterModelOptions& o,
                               double z, std::uint64_t seed, bool replacement, ClusterModelsWorkspace* ws,
                               std::vector<ValveDetection>* valves) {
  // Copies: the valves may grow while it runs.
  const RingFit small{valves->back().ring, valves->back().tube_radius, valves->back().fit};
  const std::size_t small_points = valves->back().stats.ring_points;
  const std::uint32_t cluster = valves->back().cluster;
  // The larger ring must reach half a tube radius beyond the small ring's
  // centre circle, or RANSAC finds the small ring again.
  const double larger = small.circle.radius + 0.5 * small.tube_radius;
  if (larger > o.max_radius) return false;
  const RingTolerances tol = ring_tolerances(o, z, small.tube_radius, ws->focal_px);
  const double depth_tol = o.noise_sigmas * o.refinement.axial_sigma_per_m2 * z * z + tol.residual_floor;
  if (!replacement &&
      !(outer_layer_fraction(view, ws->intrinsics, small, tol, depth_tol, ws->removed) >= o.larger_ring_evidence)) {
    return false;
  }
  std::vector<std::uint32_t>& small_claims = ws->set_aside;
  slab_claims(*ws, &small_claims);
  set_claims(small_claims, 0, ws);  // the larger ring may need them
  RingFit region;
  region.circle = small.circle;
  region.circle.radius = std::min(3.0 * small.circle.radius, o.max_radius);
  region.tube_radius = o.max_tube_radius;
  gather_slab(view, clusters, region, ring_tolerances(o, z, region.tube_radius, ws->focal_px), ws);
  std::swap(ws->around, ws->expanded);  // grow_ring gathers its own slab into ws->expanded
  // The quick polish often returns to the small ring: no completion then.
  auto larger_than_small = [&](const RingFit& r, const RingStatistics& s) {
    return r.circle.radius >= larger && s.ring_points > small_points &&
           (small.circle.centre - r.circle.centre).norm() < r.circle.radius - r.tube_radius;
  };
  bool replaced = false;
  // A few circles, each without the inliers of those before: a large circle
  // through clutter around the wheel can hold the most inliers.
  for (int attempt = 0; attempt < 3; ++attempt) {
    // A circle through part of a wheel and its hub spans at least about
    // half the wheel: 2.5 times its radius bounds the wheel's.
    RayCircleModel m = ring_circle_model(ws->around, o, z, larger);
    m.max_radius = std::min(m.max_radius, 2.5 * small.circle.radius + o.max_tube_radius);
    m.enclose = true;  // the wheel has the small ring's centre in its hole
    m.enclosed = small.circle.centre;
    RansacOptions ro = ring_circle_ransac(o);
    ro.seed = seed + 7919u * std::uint64_t(attempt);
    const auto r = ransac(m, ro);
    if (!r.ok()) break;
    ransac_inliers(m, r.shape, 1.0, &ws->inliers);
    // RANSAC's tolerance is wider than the ring test's: a circle with no
    // more inliers than the small ring has ring points cannot hold more
    // (nor can the circles after it, which RANSAC scored lower).
    if (ws->inliers.size() <= small_points) break;
    ws->fit.resize(ws->inliers.size());
    for (std::size_t i = 0; i < ws->inliers.size(); ++i) ws->fit[i] = ws->around[ws->inliers[i]];
    RingFit ring;
    if (initial_ring(ws->fit, o, &ring) && ring.circle.radius > small.circle.radius &&
        grow_ring(view, clusters, o, cluster, z, ro.seed, ws->around, 1.0, ring, larger_than_small, ws, valves)) {
      const ValveDetection& big = valves->back();
      replaced = big.ring.radius >= larger && big.stats.ring_points > small_points && inside_hole(small.circle.centre, big);
      if (replaced) break;
      for (std::size_t i = 0; i < ws->expanded.size(); ++i) {
        if (ws->flags[i] != 0) ws->claimed[ws->expanded_grid[i]] = 0;
      }
      valves->pop_back();
    }
    std::size_t kept = 0, next = 0;  // drop this circle's inliers (sorted ascending)
    for (std::size_t i = 0; i < ws->around.size(); ++i) {
      if (next < ws->inliers.size() && ws->inliers[next] == i) {
        ++next;
        continue;
      }
      ws->around[kept++] = ws->around[i];
    }
    ws->around.resize(kept);
  }
  if (replaced) {
    valves->erase(valves->end() - 2);  // the small ring
  } else {
    set_claims(small_claims, 1, ws);
  }
  return replaced;
}

/// The random stream of ring search `attempt` in `cluster` (the local
/// searches number theirs on from max_circles_per_cluster).
inline std::uint64_t ring_search_seed(const ClusterModelOptions& o, std::uint32_t cluster, int attempt) {
  return o.circle_ransac.seed + 7919u * cluster + 104729u * std::uint64_t(attempt);
}

/// The circle RANSAC of a ring search on `pts` (ring fronts at depth about
/// z): false when it finds no circle, else the winner's inliers, indices
/// into pts, in ws->inliers and their points in ws->fit.
inline bool ransac_ring_front(Span<const Vec3f> pts, const ClusterModelOptions& o, double z, std::uint64_t seed,
                              ClusterModelsWorkspace* ws) {
  const RayCircleModel m = ring_circle_model(pts, o, z, std::max(0.0, o.min_radius - o.max_tube_radius));
  RansacOptions ro = ring_circle_ransac(o);
  ro.seed = seed;
  const auto r = ransac(m, ro);
  if (!r.ok()) return false;
  ransac_inliers(m, r.shape, 1.0, &ws->inliers);
  ws->fit.resize(ws->inliers.size());
  for (std::size_t i = 0; i < ws->inliers.size(); ++i) ws->fit[i] = pts[ws->inliers[i]];
  return true;
}

/// After a search found a valve: a larger ring around it may replace it
/// (prefer_larger_ring), then the points the valve claimed leave the
/// cluster's search points (ws->points, ws->grid).
inline void settle_valve(const OrganizedView& view, const GridClusters& clusters, const ClusterModelOptions& o,
                         double z, std::uint64_t seed, ClusterModelsWorkspace* ws,
                         std::vector<ValveDetection>* valves) {
  for (std::uint64_t k = 0; prefer_larger_ring(view, clusters, o, z, seed + 5 + k, k > 0, ws, valves);) ++k;
  std::vector<std::uint8_t> drop(ws->points.size(), 0);
  for (std::size_t i = 0; i < ws->points.size(); ++i) drop[i] = ws->claimed[ws->grid[i]];
  keep_points(ws, drop);
}

/// One ring search on the cluster's remaining points (ws->points, ws->grid):
/// true when it found a valve (appended to `valves`). The points it
/// explains leave the cluster either way: the claimed slab, or the RANSAC
/// inliers.
inline bool search_ring(const OrganizedView& view, const GridClusters& clusters, const ClusterModelOptions& o,
                        std::uint32_t cluster, int attempt, ClusterModelsWorkspace* ws,
                        std::vector<ValveDetection>* valves) {
  const double z = median_depth(ws->points);
  const std::uint64_t seed = ring_search_seed(o, cluster, attempt);
  if (!ransac_ring_front(ws->points, o, z, seed, ws)) {
    ws->points.clear();  // nothing circular left in this cluster
    ws->grid.clear();
    return false;
  }
  RingFit ring;
  if (initial_ring(ws->fit, o, &ring) &&
      grow_ring(view, clusters, o, cluster, z, seed, ws->points, ws->point_scale, ring,
                [](const RingFit&, const RingStatistics&) { return true; }, ws, valves)) {
    settle_valve(view, clusters, o, z, seed, ws, valves);
    return true;
  }
  std::vector<std::uint8_t> drop(ws->points.size(), 0);
  for (std::uint32_t i : ws->inliers) drop[i] = 1;
  keep_points(ws, drop);
  return false;
}

/// The search points of cluster k: its unclaimed points, a deterministic
/// subset of about max_search_points of them (gather_cluster).
inline void gather_search_points(const OrganizedView& view, const GridClusters& clusters, const ClusterModelOptions& o,
                                 std::size_t k, ClusterModelsWorkspace* ws) {
  gather_cluster(view, clusters, k, ws, o.max_search_points, o.circle_ransac.seed + 15485863u * k);
}

/// The ring searches local to balls of the cluster's points (see
/// ClusterModelOptions::local_searches), for a cluster the global searches
/// left without a valve. Each RANSAC sees one ball; the ring grows on all
/// the cluster's unclaimed points, so a wheel larger than the ball still
/// shows whole.
inline void local_ring_searches(const OrganizedView& view, const GridClusters& clusters, const ClusterModelOptions& o,
                                std::uint32_t cluster, ClusterModelsWorkspace* ws,
                                std::vector<ValveDetection>* valves) {
  const double rho2 = o.local_search_radius * o.local_search_radius;
  if (o.local_searches == 0 || (ws->box_hi[cluster] - ws->box_lo[cluster]).norm() <= 2.0 * o.local_search_radius) {
    return;  // the global searches saw the cluster at a wheel's scale
  }
  gather_search_points(view, clusters, o, cluster, ws);
  if (ws->points.empty()) return;
  const double z = median_depth(ws->points);
  ws->local_seeds.clear();
  SplitMix64 rng(o.circle_ransac.seed + 6151u * cluster);
  for (int draw = 0; draw < o.local_searches && !ws->points.empty(); ++draw) {
    const Vec3f centre = ws->points[rng.below(std::uint32_t(ws->points.size()))];
    // Seeds at least one ball radius apart: on the 50 plant-wall experiment
    // views and the nine detection sets 0.6 radius made one more false
    // detection, 0.8 and 1.0 found the same wheels (1.0 with fewer balls:
    // clustering and circle fits 9.3 -> 8.9 ms on the benchmark's plant
    // wall; one wheel at 3 m came out 30 mm off its centre, not 22), 1.2
    // found two wheels fewer.
    bool near = false;
    for (const Vec3f& q : ws->local_seeds) near = near || (q - centre).squaredNorm() < rho2;
    if (near) continue;
    ws->local_seeds.push_back(centre);
    ws->ball.clear();
    for (const Vec3f& p : ws->points) {
      if ((p - centre).squaredNorm() <= rho2) ws->ball.push_back(p);
    }
    if (double(ws->ball.size()) * ws->point_scale < double(o.min_ring_points)) continue;
    const std::uint64_t seed = ring_search_seed(o, cluster, o.max_circles_per_cluster + draw);
    RingFit ring;
    if (!ransac_ring_front(ws->ball, o, z, seed, ws) || !initial_ring(ws->fit, o, &ring)) continue;
    // A whole ring shows on the cluster's points from the first guess on;
    // the guess test (at min_coverage, not min_partial_coverage) stops most
    // pipe arcs before any fit: clustering and circle fits 9.7 -> 8.8 ms
    // on the benchmark's plant wall, and no score changed.
    const auto wanted = [&o](const RingFit&, const RingStatistics& s) { return s.coverage >= o.min_coverage; };
    if (grow_ring(view, clusters, o, cluster, z, seed, ws->points, ws->point_scale, ring, wanted, ws, valves,
                  RingDemands{o.min_coverage, o.local_ring_coverage})) {
      settle_valve(view, clusters, o, z, seed, ws, valves);
    }
  }
}

/// Drops the valves from index `first` on whose centre lies within half a
/// radius of an earlier valve's (the leftovers of a ring already found make
/// a weaker second ring), keeping the one with more ring points.
inline void suppress_duplicates(std::size_t first, std::vector<ValveDetection>* valves) {
  auto& v = *valves;
  for (std::size_t i = first; i < v.size();) {
    bool dup = false;
    for (std::size_t j = 0; j < v.size() && !dup; ++j) {
      if (j == i) continue;
      const double near = 0.5 * std::max(v[i].ring.radius, v[j].ring.radius);
      if ((v[i].ring.centre - v[j].ring.centre).norm() < near &&
          (v[j].stats.ring_points > v[i].stats.ring_points || (v[j].stats.ring_points == v[i].stats.ring_points && j < i))) {
        dup = true;
      }
    }
    if (dup) v.erase(v.begin() + std::ptrdiff_t(i));
    else ++i;
  }
}

/// Drops every valve whose centre lies inside the hole of a larger valve
/// (by at least half its tube radius): wheels do not nest, and such a ring
/// is a part of the larger wheel found from another cluster (the other half
/// of a wheel a bar splits in two). The ring models of the clusters whose
/// valve is dropped then point to the larger valve.
inline void drop_nested_valves(ClusterModelsResult* out) {
  auto& v = out->valves;
  if (v.size() < 2) return;  // nothing to nest: no allocation on most frames
  std::vector<std::size_t> host(v.size());  // the largest valve whose hole holds each valve's centre, or itself
  std::vector<int> index(v.size());         // each kept valve's index after the drop
  for (std::size_t i = 0; i < v.size(); ++i) {
    host[i] = i;
    for (std::size_t j = 0; j < v.size(); ++j) {
      if (v[i].ring.radius + 0.5 * v[i].tube_radius <= v[j].ring.radius && inside_hole(v[i].ring.centre, v[j]) &&
          (host[i] == i || v[j].ring.radius > v[host[i]].ring.radius)) {
        host[i] = j;
      }
    }
  }
  int kept = 0;
  for (std::size_t i = 0; i < v.size(); ++i) index[i] = host[i] == i ? kept++ : -1;
  if (kept == int(v.size())) return;
  for (ClusterModel& m : out->models) {
    if (m.type != ModelType::kRing || m.first_valve < 0) continue;
    std::size_t i = std::size_t(m.first_valve);
    while (host[i] != i) i = host[i];  // a host lies in no larger ring of its own, or its host does
    m.first_valve = index[i];
    m.shape = v[i].ring;
  }
  std::size_t w = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (host[i] == i) v[w++] = std::move(v[i]);
  }
  v.resize(w);
}

/// Unit normal at grid point `i` by PCA over a (2 half + 1)^2 window of
/// points within `gate` of it (NaN when fewer than 6), toward the sensor.
inline Vec3f window_normal(const OrganizedView& view, std::size_t i, int half, float gate) {
  const Pixel px = view.pixel(i);
  const Vec3f c = view.point(i);
  PointMoments m;
  for (int v = std::max(0, px.v - half); v <= std::min(view.height() - 1, px.v + half); ++v) {
    for (int u = std::max(0, px.u - half); u <= std::min(view.width() - 1, px.u + half); ++u) {
      const Vec3f p = view.point(u, v);
      if ((p - c).squaredNorm() <= gate * gate) m.add(p);  // NaN fails
    }
  }
  if (m.count < 6) return Vec3f::Constant(std::numeric_limits<float>::quiet_NaN());
  Vec3d n = principal_axes(m).normal();
  if (n.dot(c.cast<double>()) > 0) n = -n;
  return n.cast<float>();
}

/// Step 4 for a cluster without a ring: the best of plane, sphere and cylinder.
inline ClusterModel fit_other_models(const OrganizedView& view, const ClusterModelOptions& o, std::uint32_t cluster,
                                     ClusterModelsWorkspace* ws) {
  ClusterModel best;
  const double z = median_depth(ws->points);
  const double thr = 0.005 + o.noise_sigmas * o.refinement.axial_sigma_per_m2 * z * z;
  RansacOptions ro{thr, 200, 0.99, 300, 10, 0.3, 0.0, o.circle_ransac.seed + 31u * cluster};
  auto consider = [&](ModelType t, auto shape, double fraction) {
    if (fraction > best.inlier_fraction) {
      best.type = t;
      best.shape = shape;
      best.inlier_fraction = fraction;
    }
  };
  PlaneModel pm;
  pm.points = ws->points;
  if (auto r = ransac(pm, ro); r.ok()) consider(ModelType::kPlane, r.shape, r.inlier_fraction());
  SphereModel sm;
  sm.points = ws->points;
  sm.max_radius = 1.0;
  if (auto r = ransac(sm, ro); r.ok()) consider(ModelType::kSphere, r.shape, r.inlier_fraction());
  // Cylinders need normals: a random subset of points gets them.
  detail::SplitMix64 rng(ro.seed);
  const std::size_t m = std::min<std::size_t>(ws->points.size(), 200);
  ws->subset.resize(m);
  ws->normals.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    const std::uint32_t j = m == ws->points.size() ? std::uint32_t(k) : rng.below(std::uint32_t(ws->points.size()));
    ws->subset[k] = ws->points[j];
    ws->normals[k] = window_normal(view, ws->grid[j], 3, float(0.02 + 3 * thr));
  }
  CylinderModel cm;
  cm.points = ws->subset;
  cm.normals = ws->normals;
  cm.max_radius = 1.0;
  if (auto r = ransac(cm, ro); r.ok()) consider(ModelType::kCylinder, r.shape, r.inlier_fraction());
  if (best.type == ModelType::kNone || best.inlier_fraction < o.min_model_fraction) return ClusterModel{};
  // Refine the winner on (a subset of) its inliers.
  std::vector<Vec3f> in;
  auto dist = [&](const Vec3d& p) {
    return std::visit([&](const auto& s) -> double {
      if constexpr (std::is_same_v<std::decay_t<decltype(s)>, std::monostate>) return 1e9;
      else return s.distance(p);
    }, best.shape);
  };
  for (const Vec3f& p : ws->points) {
    if (dist(p.cast<double>()) <= thr) in.push_back(p);
  }
  if (in.size() > o.max_fit_points) in.resize(o.max_fit_points);
  if (in.size() >= 5) {
    if (auto* pl = std::get_if<Plane3d>(&best.shape)) *pl = refine_plane(in, pl->facing(Vec3d::Zero()));
    if (auto* sp = std::get_if<Sphere3d>(&best.shape)) *sp = refine_sphere(in, *sp, o.refinement);
    if (auto* cy = std::get_if<Cylinder3d>(&best.shape)) *cy = refine_cylinder(in, *cy, o.refinement);
  }
  std::size_t on = 0;
  for (const Vec3f& p : ws->points) on += dist(p.cast<double>()) <= thr ? 1 : 0;
  best.inlier_fraction = double(on) / double(ws->points.size());
  best.inliers = std::size_t(std::lround(double(on) * ws->point_scale));  // of a subset: an estimate for the cluster
  return best;
}



/// Method I's first part: checks, the valid mask and step 1 (planes out of
/// ws->mask, into ws->removed). False with out->status set when the frame
/// cannot be used.
inline bool cluster_models_planes(const OrganizedView& view, const ClusterModelOptions& options,
                                  ClusterModelsWorkspace* ws, ClusterModelsResult* out) {
  out->status = DetectStatus::kOk;
  out->message.clear();
  out->planes.clear();
  out->models.clear();
  out->valves.clear();
  out->clusters.reset(view.size());
  auto fail = [&](DetectStatus s, const std::string& m) {
    out->status = s;
    out->message = m;
    return false;
  };
  std::string why;
  if (!options.validate(&why)) return fail(DetectStatus::kInvalidOptions, why);
  if (!view.is_organized()) {
    return fail(DetectStatus::kNotOrganized, "Method I needs an organized cloud, got " + std::to_string(view.width()) +
                                                 "x" + std::to_string(view.height()));
  }
  ws->mask.resize(view.size());
  std::size_t valid = 0;
  // Locals only: byte stores may alias the view's members, which would be reloaded per pixel.
  std::uint8_t* mask = ws->mask.data();
  const float* p = view.raw(0);
  const std::size_t size = view.size(), stride = view.stride();
  for (std::size_t i = 0; i < size; ++i, p += stride) {
    mask[i] = OrganizedView::is_valid_xyz(p) ? 1 : 0;
    valid += mask[i];
  }
  if (valid == 0) return fail(DetectStatus::kNoValidPoints, "the cloud has no valid points");
  ws->removed.assign(size, 0);
  remove_planes(view, options, valid, &ws->mask, &out->planes, ws);
  return true;
}

/// The frame's intrinsics (given, estimated, or the Kinect's) into ws.
inline void cluster_models_intrinsics(const OrganizedView& view, ClusterModelsWorkspace* ws) {
  if (view.has_intrinsics()) {
    ws->intrinsics = view.intrinsics();
    ws->grid_projects = ws->intrinsics.width == view.width() && ws->intrinsics.height == view.height();
  } else {
    const IntrinsicsEstimate k = estimate_intrinsics(view);
    ws->intrinsics = k.ok() ? k.intrinsics : PinholeIntrinsics::kinect_vga();
    ws->intrinsics.width = view.width();
    ws->intrinsics.height = view.height();
    ws->grid_projects = k.ok() && k.rms_error_px <= kWindowedRmsPx;
  }
  ws->focal_px = ws->intrinsics.fx;
  ws->view = &view;
}

/// The model of cluster k after its ring searches: the first valve's ring,
/// else the best of plane, sphere and cylinder.
inline void cluster_model(const OrganizedView& view, const ClusterModelOptions& options, std::size_t k,
                          std::size_t before, ClusterModelsWorkspace* ws, ClusterModelsResult* out) {
  ClusterModel& model = out->models[k];
  if (out->valves.size() > before) {
    const ValveDetection& v = out->valves[before];
    model.type = ModelType::kRing;
    model.shape = v.ring;
    // The ring's points of this cluster: a ring completed from the slab
    // holds points of nearby clusters too.
    model.inliers = 0;
    for (std::uint32_t i : v.inliers) model.inliers += out->clusters.labels[i] == std::int32_t(k) ? 1 : 0;
    model.inlier_fraction = double(model.inliers) / double(out->clusters.cluster_size(k));
    model.first_valve = int(before);
  } else if (options.fit_other_models) {
    gather_cluster(view, out->clusters, k, ws, options.max_search_points, options.circle_ransac.seed + 15485867u * k);
    if (ws->points.size() >= 10) model = fit_other_models(view, options, static_cast<std::uint32_t>(k), ws);
  }
}

/// Method I's second part, on step 1's ws->mask and ws->removed (the
/// products of cluster_models_planes on this view): steps 2-4 (clusters,
/// rings, other models).
inline void cluster_models_fit(const OrganizedView& view, const ClusterModelOptions& options,
                               ClusterModelsWorkspace* ws, ClusterModelsResult* out) {
  ws->width = std::size_t(view.width());
  grid_clusters(view, options.clustering, ws->mask, &out->clusters);
  out->models.assign(out->clusters.size(), ClusterModel{});
  out->valves.clear();
  ws->claimed.assign(view.size(), 0);
  cluster_boxes(view, out->clusters, ws);
  cluster_models_intrinsics(view, ws);
  for (std::size_t k = 0; k < out->clusters.size(); ++k) {
    const auto cluster = static_cast<std::uint32_t>(k);
    gather_search_points(view, out->clusters, options, k, ws);
    const std::size_t before = out->valves.size();
    int misses = 0;  // two searches in a row without a valve end the cluster
    for (int attempt = 0; attempt < options.max_circles_per_cluster && misses < 2 &&
                          double(ws->points.size()) * ws->point_scale >= double(options.min_ring_points);
         ++attempt) {
      misses = search_ring(view, out->clusters, options, cluster, attempt, ws, &out->valves) ? 0 : misses + 1;
    }
    if (out->valves.size() == before) local_ring_searches(view, out->clusters, options, cluster, ws, &out->valves);
    suppress_duplicates(before, &out->valves);
    cluster_model(view, options, k, before, ws, out);
  }
  drop_nested_valves(out);
}

}  // namespace detail

/// Method I on one frame; `ws` keeps the buffers between frames.
inline void detect_cluster_models(const OrganizedView& view, const ClusterModelOptions& options,
                                  ClusterModelsWorkspace* ws, ClusterModelsResult* out) {
  if (detail::cluster_models_planes(view, options, ws, out)) detail::cluster_models_fit(view, options, ws, out);
}

inline ClusterModelsResult detect_cluster_models(const OrganizedView& view, const ClusterModelOptions& options = {}) {
  ClusterModelsWorkspace ws;
  ClusterModelsResult out;
  detect_cluster_models(view, options, &ws, &out);
  return out;
}

}  // namespace cpatch
