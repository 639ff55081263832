#pragma once
/// \file
/// Method III (paper, Stage II): objects on a dominant plane. Fit the
/// dominant plane (table, wall), keep the points above it, and split them
/// into objects on the pixel grid.
///
/// 1. find_dominant_plane (RANSAC + refinement on a subsampled grid);
/// 2. object points: height above the plane > min_height + min_height_per_metre2 z^2;
///    points near the plane that are cut off from the plane's main body (the
///    floor inside a bowl, a flat handle) are object points too, when their
///    near-plane component holds less than enclosed_fraction of the
///    near-plane points;
/// 3. objects: convex parts (convex_segmentation: touching objects are split
///    at concave creases) or, with split_concave = false, plain Euclidean
///    clusters of the grid (the paper's baseline).
///
/// On the mOSD learn frames this scores F1 0.957 (see `cpatch evaluate`);
/// plain clustering scores 0.85 because touching objects merge.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cpatch/cloud/organized_view.hpp"
#include "cpatch/core/span.hpp"
#include "cpatch/detect/convex_segmentation.hpp"
#include "cpatch/detect/detect_status.hpp"
#include "cpatch/detect/dominant_plane.hpp"
#include "cpatch/detect/grid_clustering.hpp"

namespace cpatch {

struct PlaneSegmentationOptions {
  DominantPlaneOptions plane;
  float min_height = 0.004f;             ///< object points lie above the plane by more than this [m] (> 0) ...
  float min_height_per_metre2 = 0.004f;  ///< ... plus this times z^2 [1/m] (>= 0)
  float max_height = 0.0f;               ///< points higher above the plane are ignored [m]; 0 = no limit
  double enclosed_fraction = 0.2;        ///< near-plane pieces below this fraction of the near-plane points are objects, in [0, 1); 0 = off
  bool split_concave = true;             ///< convex parts (true) or plain Euclidean clusters (false)
  ConvexSegmentationOptions parts;       ///< objects when split_concave
  GridClusteringOptions clusters{0.004f, 0.006f, 4, 200, 0};  ///< objects when !split_concave

  bool validate(std::string* why = nullptr) const {
    auto fail = [&](const std::string& m) {
      if (why) *why = "PlaneSegmentationOptions." + m;
      return false;
    };
    std::string inner;
    if (!plane.validate(&inner)) return fail("plane: " + inner);
    if (!(std::isfinite(min_height) && min_height > 0)) return fail("min_height = " + std::to_string(min_height) + ", expected > 0");
    if (!(std::isfinite(min_height_per_metre2) && min_height_per_metre2 >= 0))
      return fail("min_height_per_metre2 = " + std::to_string(min_height_per_metre2) + ", expected >= 0");
    if (!(std::isfinite(max_height) && (max_height == 0 || max_height > min_height)))
      return fail("max_height = " + std::to_string(max_height) + ", expected 0 or > min_height");
    if (!(enclosed_fraction >= 0 && enclosed_fraction < 1))
      return fail("enclosed_fraction = " + std::to_string(enclosed_fraction) + ", expected in [0, 1)");
    if (split_concave && !parts.validate(&inner)) return fail("parts: " + inner);
    if (!split_concave && !clusters.validate(&inner)) return fail("clusters: " + inner);
    return true;
  }
  float height_threshold(float z) const { return min_height + min_height_per_metre2 * z * z; }
};

/// Method III's result: the plane and the objects on it.
struct PlaneSegmentation {
  DetectStatus status = DetectStatus::kOk;
  std::string message;          ///< one line; empty on success
  Plane3d plane{};              ///< the dominant plane, normal toward the sensor
  std::size_t plane_inliers = 0;
  GridClusters objects;         ///< per-object grid indices (largest first) and per-pixel object numbers
  std::size_t object_points = 0;  ///< points classified as above the plane (before splitting)

  bool ok() const { return status == DetectStatus::kOk; }
  std::size_t size() const { return objects.size(); }
  /// Grid indices of object k.
  Span<const std::uint32_t> object(std::size_t k) const { return objects.cluster(k); }
};

/// Buffers reused across frames by segment_plane_objects.
struct PlaneSegmentationWorkspace {
  std::vector<std::uint8_t> object_mask, band_mask;
  GridClusters band_components;
  ConvexSegmentationWorkspace parts;
};

namespace detail {

/// Object mask (step 2): above the plane, or in a small near-plane piece.
inline std::size_t plane_object_mask(const OrganizedView& view, const PlaneSegmentationOptions& o, const Plane3d& plane,
                                     PlaneSegmentationWorkspace* ws) {
  const std::size_t n = view.size();
  ws->object_mask.assign(n, 0);
  ws->band_mask.assign(n, 0);
  const Vec3f normal = plane.normal.cast<float>();
  const float offset = float(plane.offset);
  std::size_t band_points = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!view.is_valid(i)) continue;
    const Vec3f p = view.point(i);
    const float s = normal.dot(p) + offset;
    if (s > o.height_threshold(p.z())) {
      ws->object_mask[i] = (o.max_height == 0 || s <= o.max_height) ? 1 : 0;
    } else if (s >= -o.plane.band(p.z())) {
      ws->band_mask[i] = 1;
      ++band_points;
    }
  }
  if (o.enclosed_fraction > 0 && band_points > 0) {
    GridClusteringOptions link = o.split_concave ? o.parts.linking : o.clusters;
    link.min_size = 1;
    link.max_size = 0;
    grid_clusters(view, link, ws->band_mask, &ws->band_components);
    const double limit = o.enclosed_fraction * double(band_points);
    for (std::size_t k = 0; k < ws->band_components.size(); ++k) {
      if (double(ws->band_components.cluster_size(k)) >= limit) continue;
      for (std::uint32_t i : ws->band_components.cluster(k)) ws->object_mask[i] = 1;
    }
  }
  std::size_t count = 0;
  for (std::uint8_t m : ws->object_mask) count += m;
  return count;
}

}  // namespace detail

/// Method III on one frame; `ws` keeps the buffers between frames.
inline void segment_plane_objects(const OrganizedView& view, const PlaneSegmentationOptions& options,
                                  PlaneSegmentationWorkspace* ws, PlaneSegmentation* out) {
  out->status = DetectStatus::kOk;
  out->message.clear();
  out->objects.reset(view.size());
  out->plane_inliers = 0;
  out->object_points = 0;
  auto fail = [&](DetectStatus s, const std::string& m) {
    out->status = s;
    out->message = m;
  };
  std::string why;
  if (!options.validate(&why)) return fail(DetectStatus::kInvalidOptions, why);
  if (!view.is_organized()) {
    return fail(DetectStatus::kNotOrganized, "Method III needs an organized cloud, got " + std::to_string(view.width()) +
                                                 "x" + std::to_string(view.height()));
  }
  const DominantPlaneResult plane = find_dominant_plane(view, options.plane);
  if (plane.status == PlaneStatus::kTooFewPoints) {
    return fail(DetectStatus::kNoValidPoints, "the cloud has too few valid points: " + plane.message);
  }
  if (!plane.ok()) return fail(DetectStatus::kNoPlane, "no dominant plane: " + plane.message);
  out->plane = plane.plane;
  out->plane_inliers = plane.inliers;
  out->object_points = detail::plane_object_mask(view, options, plane.plane, ws);
  if (options.split_concave) {
    convex_segmentation(view, options.parts, ws->object_mask, &ws->parts, &out->objects);
  } else {
    grid_clusters(view, options.clusters, ws->object_mask, &out->objects);
  }
}

/// Convenience overload with fresh buffers.
inline PlaneSegmentation segment_plane_objects(const OrganizedView& view, const PlaneSegmentationOptions& options = {}) {
  PlaneSegmentationWorkspace ws;
  PlaneSegmentation out;
  segment_plane_objects(view, options, &ws, &out);
  return out;
}

}  // namespace cpatch
