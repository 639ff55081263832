#pragma once
/// \file
/// Object segmentation by method name, for tools and evaluations that pick
/// the method at run time (`cpatch segment --method`, `cpatch evaluate`).
///
/// - plane-clusters:  Method III, dominant plane + convex parts above it;
/// - plane-euclidean: Method III with plain Euclidean clusters above the plane;
/// - grid-clusters:   Euclidean clustering of the whole grid (Method I's first step).

#include <optional>
#include <string>

#include "cpatch/cloud/organized_view.hpp"
#include "cpatch/detect/detect_status.hpp"
#include "cpatch/detect/grid_clustering.hpp"
#include "cpatch/detect/plane_segmentation.hpp"

namespace cpatch {

enum class SegmentationMethod { kPlaneClusters, kPlaneEuclidean, kGridClusters };

inline const char* to_string(SegmentationMethod m) {
  switch (m) {
    case SegmentationMethod::kPlaneClusters: return "plane-clusters";
    case SegmentationMethod::kPlaneEuclidean: return "plane-euclidean";
    case SegmentationMethod::kGridClusters: return "grid-clusters";
  }
  return "unknown";
}

inline std::optional<SegmentationMethod> parse_segmentation_method(const std::string& name) {
  for (auto m : {SegmentationMethod::kPlaneClusters, SegmentationMethod::kPlaneEuclidean, SegmentationMethod::kGridClusters}) {
    if (name == to_string(m)) return m;
  }
  return std::nullopt;
}

/// "plane-clusters, plane-euclidean, grid-clusters" (for help texts).
inline std::string segmentation_method_names() { return "plane-clusters, plane-euclidean, grid-clusters"; }

struct SegmentationRun {
  DetectStatus status = DetectStatus::kOk;
  std::string message;
  GridClusters objects;         ///< objects, largest first, and per-pixel object numbers
  std::optional<Plane3d> plane;  ///< the supporting plane, for the plane methods
  std::size_t plane_inliers = 0;
  bool ok() const { return status == DetectStatus::kOk; }
};

/// Runs `method` with its default options. Fails with kNoValidPoints on an
/// all-NaN cloud and kNotOrganized on a single-row cloud, whatever the method.
inline SegmentationRun run_segmentation(const OrganizedView& view, SegmentationMethod method) {
  SegmentationRun run;
  if (!view.is_organized()) {
    run.status = DetectStatus::kNotOrganized;
    run.message = "segmentation needs an organized cloud, got " + std::to_string(view.width()) + "x" +
                  std::to_string(view.height());
    return run;
  }
  if (method == SegmentationMethod::kGridClusters) {
    if (view.valid_count() == 0) {
      run.status = DetectStatus::kNoValidPoints;
      run.message = "the cloud has no valid points";
      return run;
    }
    run.objects = grid_clusters(view, GridClusteringOptions{0.004f, 0.006f, 4, 200, 0});
    return run;
  }
  PlaneSegmentationOptions o;
  o.split_concave = method == SegmentationMethod::kPlaneClusters;
  PlaneSegmentation seg = segment_plane_objects(view, o);
  run.status = seg.status;
  run.message = seg.message;
  if (seg.ok()) {
    run.plane = seg.plane;
    run.plane_inliers = seg.plane_inliers;
  }
  run.objects = std::move(seg.objects);
  return run;
}

}  // namespace cpatch
