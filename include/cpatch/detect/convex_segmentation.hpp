#pragma once
/// \file
/// Splits the points of a mask into convex parts on the pixel grid: objects
/// that touch (a box on a box, a lid on a jar, a handle on a pot, a can on a
/// tin) are separated where their surfaces meet in a concave crease, while
/// the convex edges of one object (a box's corners) stay inside one part.
///
/// It follows the locally convex connected patches idea of Stein et al.
/// (LCCP, CVPR 2014) with grid cells in place of supervoxels:
/// 1. distance components: grid clustering of the mask (max_step(z));
/// 2. patches: each cell_size x cell_size cell split by component, with the
///    centroid and PCA normal (toward the sensor) of its points;
/// 3. adjacency: two patches are adjacent when a pixel link of step 1
///    crosses between them; the link count is the edge's weight;
/// 4. an edge is kept when the patches are smooth (normals within
///    concave_tolerance_deg) or convex, (n_a - n_b) . (c_a - c_b) > 0, and
///    the convex connection is sane: the centroid offset is not within
///    sanity_angle_deg of the planes' intersection line (which is what an
///    occlusion step looks like);
/// 5. patches with fewer than min_patch_points points (unreliable normals)
///    join their most-linked reliable neighbour; connected components of the
///    kept edges are the parts; parts below min_size join the large part they
///    share the most links with, if any, else are dropped.
///
/// Cost: one pass over the mask pixels plus work per patch (a few hundred
/// per frame); no per-point allocation.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cpatch/cloud/organized_view.hpp"
#include "cpatch/cloud/point_moments.hpp"
#include "cpatch/core/span.hpp"
#include "cpatch/detect/grid_clustering.hpp"

namespace cpatch {

struct ConvexSegmentationOptions {
  /// Pixel links (distance criterion; its min_size and max_size are ignored).
  GridClusteringOptions linking{0.004f, 0.006f, 4, 1, 0};
  int cell_size = 8;                    ///< patch cell side [px] (>= 2)
  double concave_tolerance_deg = 30.0;  ///< concave edges with a smaller normal angle are kept, in [0, 90]
  double sanity_angle_deg = 60.0;       ///< convex edges this close to the planes' intersection line are cut, in [0, 90]; 0 = off
  int min_patch_points = 8;             ///< patches with fewer points have no reliable normal (>= 3)
  double max_patch_curvature = 0.15;    ///< patches with more surface variation straddle a crease: no reliable normal, in (0, 1/3]
  std::size_t min_size = 200;           ///< smaller parts join a neighbour or are dropped (>= 1)
  std::size_t max_size = 0;             ///< larger parts are dropped; 0 = no limit

  bool validate(std::string* why = nullptr) const {
    auto fail = [&](const std::string& m) {
      if (why) *why = "ConvexSegmentationOptions." + m;
      return false;
    };
    GridClusteringOptions l = linking;
    l.min_size = 1;
    l.max_size = 0;
    std::string inner;
    if (!l.validate(&inner)) return fail("linking: " + inner);
    if (cell_size < 2) return fail("cell_size = " + std::to_string(cell_size) + ", expected >= 2");
    if (!(concave_tolerance_deg >= 0 && concave_tolerance_deg <= 90))
      return fail("concave_tolerance_deg = " + std::to_string(concave_tolerance_deg) + ", expected in [0, 90]");
    if (!(sanity_angle_deg >= 0 && sanity_angle_deg <= 90))
      return fail("sanity_angle_deg = " + std::to_string(sanity_angle_deg) + ", expected in [0, 90]");
    if (min_patch_points < 3) return fail("min_patch_points = " + std::to_string(min_patch_points) + ", expected >= 3");
    if (!(max_patch_curvature > 0 && max_patch_curvature <= 1.0 / 3 + 1e-12))
      return fail("max_patch_curvature = " + std::to_string(max_patch_curvature) + ", expected in (0, 1/3]");
    if (min_size < 1) return fail("min_size = 0, expected >= 1");
    if (max_size != 0 && max_size < min_size)
      return fail("max_size = " + std::to_string(max_size) + ", expected 0 or >= min_size");
    return true;
  }
};

namespace detail {

struct GridPatch {
  PointMoments moments;
  Vec3d centroid = Vec3d::Zero();
  Vec3d normal = Vec3d::UnitZ();  ///< toward the sensor
  bool reliable = false;
};

inline std::int32_t patch_find(std::vector<std::int32_t>& parent, std::int32_t i) {
  while (parent[std::size_t(i)] != i) {
    parent[std::size_t(i)] = parent[std::size_t(parent[std::size_t(i)])];
    i = parent[std::size_t(i)];
  }
  return i;
}
inline void patch_union(std::vector<std::int32_t>& parent, std::int32_t a, std::int32_t b) {
  a = patch_find(parent, a);
  b = patch_find(parent, b);
  if (a != b) parent[std::size_t(std::max(a, b))] = std::min(a, b);
}

/// Step 2: patch id per pixel (-1 outside the components) and patch moments.
inline void build_patches(const OrganizedView& view, const std::vector<std::int32_t>& component, int cell,
                          std::vector<std::int32_t>* pixel_patch, std::vector<GridPatch>* patches) {
  const int w = view.width(), h = view.height();
  pixel_patch->assign(view.size(), -1);
  patches->clear();
  std::int32_t local_comp[64], local_patch[64];
  for (int cv = 0; cv < h; cv += cell) {
    for (int cu = 0; cu < w; cu += cell) {
      int used = 0;
      for (int v = cv; v < std::min(cv + cell, h); ++v) {
        for (int u = cu; u < std::min(cu + cell, w); ++u) {
          const std::size_t i = view.index(u, v);
          const std::int32_t c = component[i];
          if (c < 0) continue;
          int k = 0;
          while (k < used && local_comp[k] != c) ++k;
          if (k == used) {
            if (used == 64) k = 63;  // more than 64 components in one cell: share the last patch
            else {
              local_comp[used] = c;
              local_patch[used] = std::int32_t(patches->size());
              patches->emplace_back();
              ++used;
            }
          }
          (*pixel_patch)[i] = local_patch[k];
          (*patches)[std::size_t(local_patch[k])].moments.add(Vec3f(view.point(i)));
        }
      }
    }
  }
}

/// Step 3: (patch a < patch b, link count) for every pair joined by pixel links.
inline void patch_edges(const OrganizedView& view, const std::vector<std::int32_t>& component,
                        const std::vector<std::int32_t>& pixel_patch, const GridClusteringOptions& link,
                        std::vector<std::uint64_t>* keys, std::vector<std::pair<std::uint64_t, std::uint32_t>>* edges) {
  const int w = view.width(), h = view.height();
  keys->clear();
  auto consider = [&](std::size_t i, std::size_t j) {
    const std::int32_t a = pixel_patch[i], b = pixel_patch[j];
    if (b < 0 || a == b || component[i] != component[j]) return;
    const float step = link.max_step(view.raw(i)[2]);
    if (!grid_linked(view.raw(i), view.raw(j), step * step)) return;
    keys->push_back((std::uint64_t(std::uint32_t(std::min(a, b))) << 32) | std::uint32_t(std::max(a, b)));
  };
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = view.index(u, v);
      if (pixel_patch[i] < 0) continue;
      if (u > 0) consider(i, i - 1);
      if (v > 0) consider(i, i - std::size_t(w));
    }
  }
  std::sort(keys->begin(), keys->end());
  edges->clear();
  for (std::size_t k = 0; k < keys->size();) {
    std::size_t e = k;
    while (e < keys->size() && (*keys)[e] == (*keys)[k]) ++e;
    edges->emplace_back((*keys)[k], std::uint32_t(e - k));
    k = e;
  }
}

/// Step 4: the LCCP edge test between two reliable patches.
inline bool convex_or_smooth(const GridPatch& a, const GridPatch& b, double cos_tolerance, double cos_sanity) {
  Vec3d d = a.centroid - b.centroid;
  const double dn = d.norm();
  if (dn < 1e-9) return true;
  d /= dn;
  if (a.normal.dot(b.normal) >= cos_tolerance) return true;  // smooth
  if ((a.normal - b.normal).dot(d) <= 0) return false;       // concave beyond the tolerance
  if (cos_sanity >= 1.0) return true;
  const Vec3d s = a.normal.cross(b.normal);
  const double sn = s.norm();
  return sn < 1e-9 || std::abs(d.dot(s) / sn) <= cos_sanity;
}

}  // namespace detail

/// Reusable buffers of convex_segmentation (keep one per thread).
struct ConvexSegmentationWorkspace {
  GridClusters components;
  std::vector<std::int32_t> pixel_patch;
  std::vector<detail::GridPatch> patches;
  std::vector<std::uint64_t> keys;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> edges;
  std::vector<std::int32_t> parent;
};

namespace detail {

/// Step 5: parts below min_size join the large part they share most links with.
inline void absorb_small_parts(const ConvexSegmentationOptions& o, ConvexSegmentationWorkspace* ws,
                               std::vector<std::size_t>* part_size) {
  auto& parent = ws->parent;
  part_size->assign(ws->patches.size(), 0);
  for (std::size_t k = 0; k < ws->patches.size(); ++k) {
    (*part_size)[std::size_t(patch_find(parent, std::int32_t(k)))] += std::size_t(ws->patches[k].moments.count);
  }
  std::vector<std::int32_t> best(ws->patches.size(), -1);
  std::vector<std::uint32_t> best_links(ws->patches.size(), 0);
  for (const auto& [key, links] : ws->edges) {
    const std::int32_t a = patch_find(parent, std::int32_t(key >> 32)), b = patch_find(parent, std::int32_t(key & 0xffffffffu));
    if (a == b) continue;
    for (const auto& [small, large] : {std::make_pair(a, b), std::make_pair(b, a)}) {
      if ((*part_size)[std::size_t(small)] < o.min_size && (*part_size)[std::size_t(large)] >= o.min_size &&
          links > best_links[std::size_t(small)]) {
        best_links[std::size_t(small)] = links;
        best[std::size_t(small)] = large;
      }
    }
  }
  for (std::size_t r = 0; r < best.size(); ++r) {
    if (best[r] >= 0) patch_union(parent, std::int32_t(r), best[r]);
  }
}

/// Writes the final parts of the patch forest into `out` (largest first).
inline void emit_parts(const ConvexSegmentationOptions& o, ConvexSegmentationWorkspace* ws, GridClusters* out) {
  auto& parent = ws->parent;
  const std::size_t np = ws->patches.size();
  std::vector<std::size_t> size(np, 0);
  for (std::size_t k = 0; k < np; ++k) size[std::size_t(patch_find(parent, std::int32_t(k)))] += std::size_t(ws->patches[k].moments.count);
  std::vector<std::int32_t> roots;
  for (std::size_t k = 0; k < np; ++k) {
    if (parent[k] != std::int32_t(k)) continue;
    if (size[k] >= o.min_size && (o.max_size == 0 || size[k] <= o.max_size)) roots.push_back(std::int32_t(k));
    else out->dropped_points += size[k];
  }
  std::stable_sort(roots.begin(), roots.end(), [&](std::int32_t a, std::int32_t b) { return size[std::size_t(a)] > size[std::size_t(b)]; });
  std::vector<std::int32_t> number(np, -1);
  out->offsets.assign(roots.size() + 1, 0);
  for (std::size_t k = 0; k < roots.size(); ++k) {
    number[std::size_t(roots[k])] = std::int32_t(k);
    out->offsets[k + 1] = out->offsets[k] + std::uint32_t(size[std::size_t(roots[k])]);
  }
  out->indices.resize(out->offsets.back());
  std::vector<std::uint32_t> fill(out->offsets.begin(), out->offsets.end() - 1);
  for (std::size_t i = 0; i < ws->pixel_patch.size(); ++i) {
    const std::int32_t p = ws->pixel_patch[i];
    const std::int32_t k = p < 0 ? -1 : number[std::size_t(patch_find(parent, p))];
    out->labels[i] = k;
    if (k >= 0) out->indices[fill[std::size_t(k)]++] = std::uint32_t(i);
  }
}

}  // namespace detail

/// Convex parts of the pixels with a nonzero `mask` entry (all valid pixels
/// when the mask is empty). Statuses as grid_clusters.
inline void convex_segmentation(const OrganizedView& view, const ConvexSegmentationOptions& options,
                                Span<const std::uint8_t> mask, ConvexSegmentationWorkspace* ws, GridClusters* out) {
  std::string why;
  if (!options.validate(&why)) {
    out->reset(view.size());
    out->status = ClusteringStatus::kInvalidOptions;
    out->message = why;
    return;
  }
  GridClusteringOptions link = options.linking;
  link.min_size = 1;
  link.max_size = 0;
  grid_clusters(view, link, mask, &ws->components);  // step 1
  if (!ws->components.ok()) {
    *out = ws->components;
    return;
  }
  out->reset(view.size());
  detail::build_patches(view, ws->components.labels, options.cell_size, &ws->pixel_patch, &ws->patches);
  for (auto& p : ws->patches) {
    if (p.moments.count < 3) continue;
    const PrincipalAxes pa = principal_axes(p.moments);
    p.centroid = pa.centroid;
    p.normal = pa.normal().dot(pa.centroid) > 0 ? Vec3d(-pa.normal()) : pa.normal();
    p.reliable = p.moments.count >= options.min_patch_points && pa.curvature() <= options.max_patch_curvature;
  }
  detail::patch_edges(view, ws->components.labels, ws->pixel_patch, link, &ws->keys, &ws->edges);
  const double cos_tol = std::cos(options.concave_tolerance_deg * kPi<double> / 180.0);
  const double cos_sanity = options.sanity_angle_deg > 0 ? std::cos(options.sanity_angle_deg * kPi<double> / 180.0) : 1.0;
  ws->parent.resize(ws->patches.size());
  for (std::size_t k = 0; k < ws->parent.size(); ++k) ws->parent[k] = std::int32_t(k);
  std::vector<std::int32_t> host(ws->patches.size(), -1);  // unreliable patch -> most-linked reliable neighbour
  std::vector<std::uint32_t> host_links(ws->patches.size(), 0);
  for (const auto& [key, links] : ws->edges) {
    const auto a = std::int32_t(key >> 32), b = std::int32_t(key & 0xffffffffu);
    const auto& pa = ws->patches[std::size_t(a)];
    const auto& pb = ws->patches[std::size_t(b)];
    if (pa.reliable && pb.reliable) {
      if (detail::convex_or_smooth(pa, pb, cos_tol, cos_sanity)) detail::patch_union(ws->parent, a, b);
      continue;
    }
    for (const auto& [weak, strong] : {std::make_pair(a, b), std::make_pair(b, a)}) {
      if (!ws->patches[std::size_t(weak)].reliable && ws->patches[std::size_t(strong)].reliable &&
          links > host_links[std::size_t(weak)]) {
        host_links[std::size_t(weak)] = links;
        host[std::size_t(weak)] = strong;
      }
    }
  }
  for (std::size_t k = 0; k < host.size(); ++k) {
    if (host[k] >= 0) detail::patch_union(ws->parent, std::int32_t(k), host[k]);
  }
  std::vector<std::size_t> part_size;
  detail::absorb_small_parts(options, ws, &part_size);
  detail::emit_parts(options, ws, out);
}

/// Convenience overload with fresh buffers.
inline GridClusters convex_segmentation(const OrganizedView& view, const ConvexSegmentationOptions& options = {},
                                        Span<const std::uint8_t> mask = {}) {
  ConvexSegmentationWorkspace ws;
  GridClusters out;
  convex_segmentation(view, options, mask, &ws, &out);
  return out;
}

}  // namespace cpatch
