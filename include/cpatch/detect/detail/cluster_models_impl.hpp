#pragma once
// The per-cluster steps of Method I (cluster_models.hpp); not API.

#include <algorithm>
#include <cmath>
#include <limits>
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
  ws->points.clear();
  ws->grid.clear();
  std::size_t unclaimed = 0;
  for (std::uint32_t i : clusters.cluster(k)) unclaimed += !ws->claimed.empty() && ws->claimed[i] ? 0 : 1;
  const bool all = limit == 0 || unclaimed <= limit;
  // Keep a point when a 32-bit draw falls below limit / unclaimed of 2^32.
  const auto keep_below = all ? 0 : std::uint64_t((double(limit) / double(unclaimed)) * 4294967296.0);
  SplitMix64 rng(seed);
  for (std::uint32_t i : clusters.cluster(k)) {
    if (!ws->claimed.empty() && ws->claimed[i]) continue;
    if (!all && (rng.next() >> 32) >= keep_below) continue;
    ws->points.emplace_back(view.point(i));
    ws->grid.push_back(i);
  }
  ws->point_scale = ws->points.empty() ? 1.0 : double(unclaimed) / double(ws->points.size());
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
  for (std::size_t k = 0; k < clusters.size(); ++k) {
    for (std::uint32_t i : clusters.cluster(k)) {
      const Vec3f p = view.point(i);
      ws->box_lo[k] = ws->box_lo[k].cwiseMin(p);
      ws->box_hi[k] = ws->box_hi[k].cwiseMax(p);
    }
  }
}

/// The size ranges and ring tests; `coverage` is min_coverage or
/// min_partial_coverage. The hole test needs the see-through measurement,
/// which only the final test has (`final_test`).
inline bool ring_passes(const ClusterModelOptions& o, const RingFit& ring, const RingStatistics& s, double coverage,
                        bool final_test = false) {
  const bool hole = s.hole_ratio <= o.max_hole_ratio && (!final_test || s.see_through >= o.min_see_through);
  return ring.circle.radius >= o.min_radius && ring.circle.radius <= o.max_radius &&
         ring.tube_radius >= o.min_tube_radius && ring.tube_radius <= o.max_tube_radius &&
         s.ring_points >= o.min_ring_points && s.density >= o.min_ring_density &&
         s.inlier_fraction >= o.min_inlier_fraction && s.coverage >= coverage && (!final_test || hole);
}

/// Unclaimed points of every cluster near `ring` that lie in its slab, into
/// ws->expanded / ws->expanded_grid.
inline void gather_slab(const OrganizedView& view, const GridClusters& clusters, const RingFit& ring,
                        const RingTolerances& tol, ClusterModelsWorkspace* ws) {
  ws->expanded.clear();
  ws->expanded_grid.clear();
  const Circle3d& c = ring.circle;
  const double outer = c.radius + ring.tube_radius + tol.margin;
  const double front = std::max(tol.slab_height, c.radius + ring.tube_radius);  // as ring_statistics
  const float reach = float(outer + front);
  const Vec3f lo = c.centre.cast<float>() - Vec3f::Constant(reach), hi = c.centre.cast<float>() + Vec3f::Constant(reach);
  for (std::size_t k = 0; k < clusters.size(); ++k) {
    if ((ws->box_lo[k].array() > hi.array()).any() || (ws->box_hi[k].array() < lo.array()).any()) continue;
    for (std::uint32_t i : clusters.cluster(k)) {
      if (ws->claimed[i]) continue;
      const Vec3d d = Vec3f(view.point(i)).cast<double>() - c.centre;
      const double h = c.normal.dot(d);
      if (h < -tol.slab_height || h > front || (d - h * c.normal).norm() > outer) continue;
      ws->expanded.emplace_back(view.point(i));
      ws->expanded_grid.push_back(i);
    }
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
  const std::size_t w = ws.width, n = ws.mask.size();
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

/// Of the valid pixels whose ray crosses the ring's hole (inside R - a -
/// margin on the ring's plane), the fraction that see a surface more than
/// `behind` behind the ring's plane: a valve's hole shows the wall through
/// its spokes, a sphere, a gauge or a box face does not.
inline double see_through(const OrganizedView& view, const PinholeIntrinsics& k, const RingFit& ring,
                          const RingTolerances& tol, double behind_m) {
  const Circle3d& c = ring.circle;
  const double hole = c.radius - ring.tube_radius - tol.margin;
  if (!(hole > 0)) return 0.0;
  const PixelWindow w = projected_ball_window(k, c.centre.cast<float>(), float(hole));
  // A regular lattice of at most about kSeeThroughSamples pixels: a fraction
  // needs no more, and a large ring close up spans 10^5 pixels.
  const double area = double(w.u1 - w.u0 + 1) * double(w.v1 - w.v0 + 1);
  const int step = std::max(1, int(std::ceil(std::sqrt(area / kSeeThroughSamples))));
  std::size_t behind = 0, seen = 0;
  for (int v = w.v0; v <= w.v1; v += step) {
    for (int u = w.u0; u <= w.u1; u += step) {
      const Vec3d ray((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const double den = c.normal.dot(ray);
      if (std::abs(den) < 1e-9) continue;
      const Vec3d x = (c.normal.dot(c.centre) / den) * ray;  // the ray meets the ring's plane
      if ((x - c.centre).squaredNorm() > hole * hole) continue;
      const std::size_t i = view.index(u, v);
      if (!view.is_valid(i)) continue;
      ++seen;
      behind += c.normal.dot(Vec3f(view.point(i)).cast<double>() - c.centre) < -behind_m ? 1 : 0;
    }
  }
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

/// Refits `ring` on the ring points of ws->expanded and tests it; on success
/// appends the valve and claims its slab.
inline bool complete_ring(const ClusterModelOptions& o, std::uint32_t cluster, double z, std::uint64_t seed,
                          RingFit ring, ClusterModelsWorkspace* ws, std::vector<ValveDetection>* valves) {
  if (!polish_ring(ws->expanded, o, z, seed, o.max_fit_points, 2, ws, &ring)) return false;
  RingStatistics stats = ring_statistics(ws->expanded, ring, ring_tolerances(o, z, ring.tube_radius, ws->focal_px), ws->flags.data());
  stats.plane_contact = plane_contact(*ws);
  stats.see_through = see_through(*ws->view, ws->intrinsics, ring, ring_tolerances(o, z, ring.tube_radius, ws->focal_px),
                                  see_through_depth(o, ring, z));
  stats.occluded_sectors = occluded_sectors(*ws->view, ws->intrinsics, ring, stats,
                                            0.02 + o.noise_sigmas * o.refinement.axial_sigma_per_m2 * z * z, ws->removed);
  if (stats.occluded_sectors < 36) stats.coverage = covered_sectors(stats) / double(36 - stats.occluded_sectors);
  const bool passed = ring_passes(o, ring, stats, o.min_coverage, true) && stats.plane_contact <= o.max_plane_contact;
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

/// One ring search on the cluster's remaining points (ws->points, ws->grid):
/// true when it found a valve (appended to `valves`). The points it
/// explains leave the cluster either way.
inline bool search_ring(const OrganizedView& view, const GridClusters& clusters, const ClusterModelOptions& o,
                        std::uint32_t cluster, int attempt, ClusterModelsWorkspace* ws,
                        std::vector<ValveDetection>* valves) {
  const double z = median_depth(ws->points);
  const double sa = o.refinement.axial_sigma_per_m2 * z * z, sl = o.refinement.lateral_sigma_per_m * z;
  RayCircleModel m;
  m.points = ws->points;
  // RANSAC sees the tube's front, up to a tube radius off the centre circle.
  m.min_radius = std::max(0.0, o.min_radius - o.max_tube_radius);
  m.max_radius = o.max_radius + o.max_tube_radius;
  const double tl = o.max_tube_radius + o.noise_sigmas * sl, ta = o.max_tube_radius + o.noise_sigmas * sa;
  m.inv_lateral2 = 1.0 / (tl * tl);
  m.inv_axial2 = 1.0 / (ta * ta);
  RansacOptions ro = o.circle_ransac;
  ro.threshold = 1.0;
  if (ro.max_sample_span == 0) ro.max_sample_span = 2.0 * (o.max_radius + o.max_tube_radius);
  ro.seed = o.circle_ransac.seed + 7919u * cluster + 104729u * std::uint64_t(attempt);
  const auto r = ransac(m, ro);
  if (!r.ok()) {
    ws->points.clear();  // nothing circular left in this cluster
    ws->grid.clear();
    return false;
  }
  ransac_inliers(m, r.shape, 1.0, &ws->inliers);
  ws->fit.resize(ws->inliers.size());
  for (std::size_t i = 0; i < ws->inliers.size(); ++i) ws->fit[i] = ws->points[ws->inliers[i]];
  RingFit ring;
  bool valve = false;
  // Cheap evidence first, on the guess, then fits on a third of the points:
  // most hypotheses die before any least squares.
  auto hopeful = [&](const RingFit& r) {
    const RingTolerances tol = ring_tolerances(o, z, r.tube_radius, ws->focal_px);
    // The see-through test reads at most kSeeThroughSamples pixels of the
    // hole, fewer than the cluster's points: it goes first, and it rejects
    // spheres, boxes, gauges and pipe arcs (most guesses) before any fit.
    if (!(see_through(*ws->view, ws->intrinsics, r, tol, see_through_depth(o, r, z)) >=
          o.early_see_through_fraction * o.min_see_through)) {
      return false;
    }
    const RingStatistics s = scale_counts(ring_statistics(ws->points, r, tol), ws->point_scale);
    return s.ring_points >= o.min_ring_points && s.coverage >= o.min_partial_coverage &&
           s.density >= 0.5 * o.min_ring_density;
  };
  ClusterModelOptions quick = o;  // the cluster-level test needs a fair fit, not the final one
  quick.refinement.max_iterations = std::min(o.refinement.max_iterations, 8);
  if (initial_ring(ws->fit, o, &ring) && hopeful(ring) &&
      polish_ring(ws->points, quick, z, ro.seed + 3, std::max<std::size_t>(50, o.max_fit_points / 4), 1, ws, &ring,
                  ws->point_scale)) {
    const RingStatistics stats = scale_counts(
        ring_statistics(ws->points, ring, ring_tolerances(o, z, ring.tube_radius, ws->focal_px)), ws->point_scale);
    const bool promising = ring_passes(o, ring, stats, o.min_partial_coverage);
    if (ws->candidates) ws->candidates->push_back({cluster, false, promising, ring, stats});
    if (promising) {
      gather_slab(view, clusters, ring, ring_tolerances(o, z, ring.tube_radius, ws->focal_px), ws);
      valve = complete_ring(o, cluster, z, ro.seed + 2, ring, ws, valves);
    }
  }
  // Drop what this search explained: the claimed slab, or the RANSAC inliers.
  std::vector<std::uint8_t> drop(ws->points.size(), 0);
  if (valve) {
    for (std::size_t i = 0; i < ws->points.size(); ++i) drop[i] = ws->claimed[ws->grid[i]];
  } else {
    for (std::uint32_t i : ws->inliers) drop[i] = 1;
  }
  keep_points(ws, drop);
  return valve;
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
/// ws->mask). False with out->status set when the frame cannot be used.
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
  remove_planes(view, options, valid, &ws->mask, &out->planes, ws);
  return true;
}

/// The frame's intrinsics (given, estimated, or the Kinect's) into ws.
inline void cluster_models_intrinsics(const OrganizedView& view, ClusterModelsWorkspace* ws) {
  if (view.has_intrinsics()) {
    ws->intrinsics = view.intrinsics();
  } else {
    const IntrinsicsEstimate k = estimate_intrinsics(view);
    ws->intrinsics = k.ok() ? k.intrinsics : PinholeIntrinsics::kinect_vga();
    ws->intrinsics.width = view.width();
    ws->intrinsics.height = view.height();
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
    model.inliers = v.inliers.size();
    model.inlier_fraction = double(v.inliers.size()) / double(out->clusters.cluster_size(k));
    model.first_valve = int(before);
  } else if (options.fit_other_models) {
    gather_cluster(view, out->clusters, k, ws, options.max_search_points, options.circle_ransac.seed + 15485867u * k);
    if (ws->points.size() >= 10) model = fit_other_models(view, options, static_cast<std::uint32_t>(k), ws);
  }
}

/// Method I's second part, on the plane-free ws->mask: steps 2-4
/// (clusters, rings, other models).
inline void cluster_models_fit(const OrganizedView& view, const ClusterModelOptions& options,
                               ClusterModelsWorkspace* ws, ClusterModelsResult* out) {
  ws->width = std::size_t(view.width());
  ws->removed.assign(view.size(), 0);
  for (std::size_t i = 0; i < view.size(); ++i) ws->removed[i] = view.is_valid(i) && !ws->mask[i];
  grid_clusters(view, options.clustering, ws->mask, &out->clusters);
  out->models.assign(out->clusters.size(), ClusterModel{});
  out->valves.clear();
  ws->claimed.assign(view.size(), 0);
  cluster_boxes(view, out->clusters, ws);
  cluster_models_intrinsics(view, ws);
  for (std::size_t k = 0; k < out->clusters.size(); ++k) {
    const auto cluster = static_cast<std::uint32_t>(k);
    gather_cluster(view, out->clusters, k, ws, options.max_search_points, options.circle_ransac.seed + 15485863u * k);
    const std::size_t before = out->valves.size();
    int misses = 0;  // two searches in a row without a valve end the cluster
    for (int attempt = 0; attempt < options.max_circles_per_cluster && misses < 2 &&
                          double(ws->points.size()) * ws->point_scale >= double(options.min_ring_points);
         ++attempt) {
      misses = search_ring(view, out->clusters, options, cluster, attempt, ws, &out->valves) ? 0 : misses + 1;
    }
    suppress_duplicates(before, &out->valves);
    cluster_model(view, options, k, before, ws, out);
  }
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
