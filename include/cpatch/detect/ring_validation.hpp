#pragma once
/// \file
/// Evidence that a fitted ring (torus) is a valve wheel (paper, Stage II
/// step 4, made local and scale-aware):
///
/// - the slab: cluster points from slab_height behind the ring's plane to a
///   ring radius in front of it, with in-plane radius rho <= R + a + margin
///   (what the paper's "cluster" is once pipes, walls and stems beyond the
///   wheel are excluded);
/// - inlier fraction: slab points on the torus (|residual| <= tolerance)
///   over the slab points of the ring's band (outside the hole). The paper
///   discards "those that have more outliers than inliers"; the hole's
///   spokes and hub are left to the hole ratio, since a large wheel with a
///   thin tube has nearly as many spoke points as ring points;
/// - hole ratio: the areal density of slab points inside the hole
///   (rho < R - a - margin, projected on the ring's plane) over the density
///   of ring points on the ring's projected band. The paper keeps circles
///   whose projected inliers lie "on the circle ring"; a valve's hole holds
///   only spokes and a hub, while a sphere, a gauge or a box face seen
///   through a circle fills it. A hole narrower than a fifth of the radius
///   cannot be looked into and counts as full (infinite ratio). A small
///   wheel's hub can fill it too (Method I lets such a whole ring pass
///   when the wall shows around the hub: max_hub_hole_ratio);
/// - coverage: the fraction of 36 angular sectors whose ring-point count is
///   at least a quarter of the mean, which separates whole rings (even
///   partly occluded) from pipe elbows and arcs.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

#include "cpatch/core/span.hpp"
#include "cpatch/core/types.hpp"
#include "cpatch/detect/detail/ring_lanes.hpp"
#include "cpatch/detect/model_refinement.hpp"
#include "cpatch/detect/shapes.hpp"

namespace cpatch {

struct RingStatistics {
  std::size_t slab_points = 0;  ///< points in the ring's layer (|h| <= a + tolerance) on its band (hole radius <= rho <= outer radius)
  std::size_t ring_points = 0;  ///< of those, on the torus
  std::size_t hole_points = 0;  ///< points inside the hole, from the ring's back up to a ring radius in front
  double inlier_fraction = 0;   ///< ring_points / slab_points
  double hole_ratio = 0;        ///< hole density / ring-band density (projected on the ring's plane)
  double coverage = 0;          ///< fraction of the 36 sectors with ring points
  double density = 0;           ///< ring_points / the pixels a whole visible ring of this size covers
  double plane_contact = 0;     ///< fraction of ring points with a removed-plane pixel among their 4 neighbours (Method I)
  double see_through = 0;       ///< of the valid pixels whose ray crosses the hole, the fraction seeing something behind the ring (Method I)
  std::array<std::uint32_t, 36> sectors{};  ///< ring points per 10 degree sector about the normal (from t1 of tangent_basis)
  int occluded_sectors = 0;     ///< uncovered sectors hidden behind something nearer (Method I; not counted against coverage)
};

/// Distance tolerances of the ring tests (see the file comment).
struct RingTolerances {
  double noise_sigmas = 2.5;   ///< a ring point's |torus residual| is within this many sensor sigmas ...
  double residual_floor = 0.003;  ///< ... plus this [m] (model error: tubes are not perfect tori)
  double margin = 0.01;        ///< radial margin of the slab and the hole [m]
  double slab_height = 0.05;   ///< |h| of slab points [m]
  RefinementOptions sensor;    ///< its axial and lateral sigmas give each point's variance
  double focal_px = 525.0;     ///< focal length, for the expected pixel count of a ring [px]
};

/// Pixels a whole torus covers seen from the origin: a tube silhouette 2 a
/// wide along an ellipse of semi-axes R and R cos(theta) (theta the view
/// angle), at f / z pixels per metre.
inline double expected_ring_pixels(const RingFit& ring, double focal_px) {
  const Vec3d c = ring.circle.centre;
  const double z = std::max(c.z(), 1e-3), range = std::max(c.norm(), 1e-3);
  const double cos_view = std::abs(ring.circle.normal.dot(c)) / range;
  const double length = kPi<double> * ring.circle.radius * (1.0 + cos_view);  // ellipse perimeter, approximately
  const double ppm = focal_px / z;
  return 2.0 * std::max(ring.tube_radius, 1e-3) * length * ppm * ppm;
}

/// Sectors holding at least a quarter of the mean sector count.
inline int covered_sectors(const RingStatistics& s) {
  const double need = std::max(1.0, 0.25 * double(s.ring_points) / 36.0);
  int covered = 0;
  for (std::uint32_t n : s.sectors) covered += double(n) >= need ? 1 : 0;
  return covered;
}

/// Torus residual |dist(p, centre circle)| - a.
inline double torus_residual(const RingFit& ring, const Vec3d& p) { return ring.circle.distance(p) - ring.tube_radius; }

/// Statistics of `points` around `ring`; `is_ring` (optional, points.size()
/// entries) receives 1 for ring points, 2 for the other points of the region
/// from slab_height behind to a ring radius in front (spokes, hub, knobs:
/// what a detection claims), 0 else.

inline RingStatistics ring_statistics(Span<const Vec3f> points, const RingFit& ring, const RingTolerances& tol,
                                      std::uint8_t* is_ring = nullptr) {
  RingStatistics s;
  const Circle3d& c = ring.circle;
  const double a = std::max(ring.tube_radius, 0.0);
  const double outer = c.radius + a + tol.margin, hole = c.radius - a - tol.margin;
  // What stands in front of the ring plane up to a ring radius counts too:
  // the cap of a sphere, the face of a gauge (not a bar passing further out).
  const double front = std::max(tol.slab_height, c.radius + a);
  Vec3d t1, t2;
  detail::tangent_basis(c.normal, &t1, &t2);
  auto& sectors = s.sectors;
  // The tests of one point from its offsets (the scalar bookkeeping after
  // the arithmetic, which runs a step of points at a time below).
  auto tally = [&](std::size_t i, double h, double qx, double qy, double qz, double rho, double e, double tol_i) {
    if (is_ring) is_ring[i] = 0;
    if (h < -tol.slab_height || h > front || rho > outer) return;
    if (is_ring) is_ring[i] = 2;
    // The paper's inliers-against-outliers test looks at the ring's own
    // layer: a stem, a pipe behind or a bar in front are no evidence.
    const bool in_layer = std::abs(h) <= a + tol_i;
    if (std::abs(e) <= tol_i) {
      ++s.slab_points;
      ++s.ring_points;
      const double along_t1 = (qx * t1.x() + qy * t1.y()) + qz * t1.z(), along_t2 = (qx * t2.x() + qy * t2.y()) + qz * t2.z();
      sectors[std::size_t(detail::angle_sector<9>(along_t2, along_t1))]++;
      if (is_ring) is_ring[i] = 1;
    } else {
      s.slab_points += in_layer && rho >= hole ? 1 : 0;
      if (rho < hole && h >= -(a + tol_i)) ++s.hole_points;  // behind the ring is seen through the hole
    }
  };
  // A step of points at a time in float lanes (detail/ring_lanes.hpp),
  // then the scalar bookkeeping in point order. A step with no point in
  // the region skips the rest (a sixth to a third of them on plant walls:
  // clusters hold pipes and brackets beside the ring).
  detail::RingLaneConstants k;
  k.centre = c.centre.cast<float>();
  k.normal = c.normal.cast<float>();
  k.radius = float(c.radius);
  k.tube = float(a);
  k.sigmas = float(tol.noise_sigmas);
  k.floor = float(tol.residual_floor);
  k.sensor = tol.sensor;
  // The region's bounds in float. A float x beyond float(v) is beyond v
  // (v lies within half a float step of float(v)), so a point skipped is
  // one tally would have left.
  k.below_h = float(-tol.slab_height);
  k.above_h = float(front);
  k.above_rho = float(outer);
  const bool wide = detail::avx2_point_lanes();
  const std::size_t count = points.size(), step = wide ? detail::kWideRingLanes : detail::kPointLanes;
  for (std::size_t i = 0; i < count; i += step) {
    const std::size_t lanes = std::min(step, count - i);
    detail::RingLaneValues v;
#if CPATCH_WIDE_KERNELS
    const bool any = wide ? detail::ring_lanes_avx2(points, count, i, k, &v)
                          : detail::ring_lanes_four(points, count, i, k, &v);
#else
    const bool any = detail::ring_lanes_four(points, count, i, k, &v);
#endif
    if (!any) {
      if (is_ring) std::fill_n(is_ring + i, lanes, std::uint8_t(0));
      continue;
    }
    for (std::size_t j = 0; j < lanes; ++j) tally(i + j, v.h[j], v.qx[j], v.qy[j], v.qz[j], v.rho[j], v.e[j], v.tol[j]);
  }
  if (s.slab_points) s.inlier_fraction = double(s.ring_points) / double(s.slab_points);
  const double band = std::max(a + tol.margin, 1e-6);  // half width of the ring band in projection
  const double ring_area = 4.0 * kPi<double> * c.radius * band;
  // A hole too small to look into (a fat torus: a sphere, a pipe's end, a
  // gauge) counts as full.
  if (hole < 0.2 * c.radius) {
    s.hole_ratio = std::numeric_limits<double>::infinity();
  } else if (s.ring_points) {
    s.hole_ratio = (double(s.hole_points) / (kPi<double> * hole * hole)) / (double(s.ring_points) / ring_area);
  }
  s.coverage = double(covered_sectors(s)) / 36.0;
  s.density = double(s.ring_points) / std::max(1.0, expected_ring_pixels(ring, tol.focal_px));
  return s;
}

}  // namespace cpatch
