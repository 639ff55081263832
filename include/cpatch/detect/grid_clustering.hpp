#pragma once
/// \file
/// Fast Euclidean clustering of an organized cloud (paper, Stage II step 2):
/// connected components on the pixel grid. Two neighbouring pixels belong to
/// one cluster when both are valid, both are allowed by the optional mask,
/// and their points are closer than a depth-dependent threshold
///
///     max_step(z) = distance_threshold + distance_per_metre2 * z^2
///
/// (z of the first point; the z^2 term follows the sensor's depth noise and
/// quantisation, which grow with the square of depth on a Kinect). One pass
/// of union-find over the grid, then clusters below min_size or above
/// max_size are dropped and the rest are numbered by decreasing size.
///
/// This replaces a k-d tree Euclidean clustering (O(n log n) with radius
/// searches) by O(n) work on the grid: a cluster is a set of pixels linked
/// by short steps, so surfaces seen at grazing angles stay connected only if
/// their pixel-to-pixel steps stay below the threshold.
///
/// Reuse one GridClusters across frames: its buffers are kept.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <string>
#include <vector>

#include "cpatch/cloud/organized_view.hpp"
#include "cpatch/core/span.hpp"

namespace cpatch {

struct GridClusteringOptions {
  float distance_threshold = 0.01f;   ///< max step between neighbouring pixels at z = 0 [m] (> 0)
  float distance_per_metre2 = 0.01f;  ///< growth of the max step with z^2 [1/m] (>= 0)
  int connectivity = 4;               ///< 4 (left, up) or 8 (also the diagonals)
  std::size_t min_size = 100;         ///< smaller clusters are dropped (>= 1)
  std::size_t max_size = 0;           ///< larger clusters are dropped; 0 = no limit

  bool validate(std::string* why = nullptr) const {
    auto fail = [&](const std::string& m) {
      if (why) *why = "GridClusteringOptions." + m;
      return false;
    };
    if (!(std::isfinite(distance_threshold) && distance_threshold > 0))
      return fail("distance_threshold = " + std::to_string(distance_threshold) + ", expected > 0");
    if (!(std::isfinite(distance_per_metre2) && distance_per_metre2 >= 0))
      return fail("distance_per_metre2 = " + std::to_string(distance_per_metre2) + ", expected >= 0");
    if (connectivity != 4 && connectivity != 8)
      return fail("connectivity = " + std::to_string(connectivity) + ", expected 4 or 8");
    if (min_size < 1) return fail("min_size = 0, expected >= 1");
    if (max_size != 0 && max_size < min_size)
      return fail("max_size = " + std::to_string(max_size) + ", expected 0 or >= min_size " + std::to_string(min_size));
    return true;
  }

  /// The max step at depth z [m].
  float max_step(float z) const { return distance_threshold + distance_per_metre2 * z * z; }
};

enum class ClusteringStatus { kOk, kInvalidOptions, kNotOrganized, kMaskSizeMismatch };

inline const char* to_string(ClusteringStatus s) {
  switch (s) {
    case ClusteringStatus::kOk: return "ok";
    case ClusteringStatus::kInvalidOptions: return "invalid_options";
    case ClusteringStatus::kNotOrganized: return "not_organized";
    case ClusteringStatus::kMaskSizeMismatch: return "mask_size_mismatch";
  }
  return "unknown";
}

/// Clusters as grid indices, stored contiguously cluster after cluster
/// (largest first), plus the per-pixel cluster number.
struct GridClusters {
  ClusteringStatus status = ClusteringStatus::kOk;
  std::string message;                 ///< one line; empty on success
  std::vector<std::uint32_t> indices;  ///< grid indices of every clustered point
  std::vector<std::uint32_t> offsets;  ///< cluster k is indices[offsets[k], offsets[k+1])
  std::vector<std::int32_t> labels;    ///< per pixel: cluster number, or -1
  std::size_t dropped_points = 0;      ///< points in clusters outside [min_size, max_size]

  bool ok() const { return status == ClusteringStatus::kOk; }
  /// Empties the result for a grid of `pixels` points (buffers are kept).
  void reset(std::size_t pixels) {
    reset_unlabelled(pixels);
    std::fill(labels.begin(), labels.end(), -1);
  }
  /// As reset, but the label values are left to a pass that writes every pixel.
  void reset_unlabelled(std::size_t pixels) {
    status = ClusteringStatus::kOk;
    message.clear();
    indices.clear();
    offsets.assign(1, 0);
    labels.resize(pixels);
    dropped_points = 0;
  }
  std::size_t size() const { return offsets.empty() ? 0 : offsets.size() - 1; }
  bool empty() const { return size() == 0; }
  Span<const std::uint32_t> cluster(std::size_t k) const {
    return {indices.data() + offsets[k], std::size_t(offsets[k + 1] - offsets[k])};
  }
  std::size_t cluster_size(std::size_t k) const { return offsets[k + 1] - offsets[k]; }

  /// Per-pixel labels 0 (no cluster) and 1..K, as written to a label image.
  std::vector<std::uint32_t> label_image() const {
    std::vector<std::uint32_t> out(labels.size());
    for (std::size_t i = 0; i < labels.size(); ++i) out[i] = static_cast<std::uint32_t>(labels[i] + 1);
    return out;
  }
};

namespace detail {

inline std::int32_t uf_find(std::int32_t* parent, std::int32_t i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];  // path halving
    i = parent[i];
  }
  return i;
}

inline bool grid_linked(const float* p, const float* q, float step2) {
  const float dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
  return dx * dx + dy * dy + dz * dz <= step2;  // false for NaN
}

/// Whether labels i to i + 3 exist and are all -1 (no point, or masked out):
/// most of a plant wall's pixels after plane removal, in long runs, which
/// the passes after link_grid skip four at a time.
inline bool four_unclustered(const std::int32_t* labels, std::size_t i, std::size_t n) {
  if (i + 4 > n) return false;
  std::uint64_t a, b;
  std::memcpy(&a, labels + i, sizeof a);
  std::memcpy(&b, labels + i + 2, sizeof b);
  return (a & b) == ~std::uint64_t(0);
}

/// Union-find pass: parent[i] = -1 for pixels that are invalid or masked out.
/// The trees' roots are their component's smallest index.
///
/// The root of the pixel being linked is kept in a local, so a linked
/// neighbour costs one find, not a union's two, and the grid is read
/// through local pointers. Measured against a union per link through the
/// view's accessors (detect_benchmark, medians): 1.62 -> 1.30-1.35 ms on
/// the unmasked MOSD frames. Masked-out pixels, most of them after plane
/// removal, are skipped 8 at a time: 1.03-1.05 -> 0.85-0.88 ms with the
/// plant walls' masks.
inline void link_grid(const OrganizedView& view, const std::uint8_t* mask, const GridClusteringOptions& o,
                      std::int32_t* parent) {
  const int w = view.width(), h = view.height();
  const std::size_t stride = view.stride(), row = std::size_t(w);
  const float* const xyz = view.raw(0);
  const bool diagonal = o.connectivity == 8;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = std::size_t(v) * row + std::size_t(u);
      if (mask && u + 8 <= w) {  // a run of 8 masked-out pixels
        std::uint64_t eight;
        std::memcpy(&eight, mask + i, sizeof eight);
        if (eight == 0) {
          std::fill(parent + i, parent + i + 8, -1);
          u += 7;
          continue;
        }
      }
      const float* p = xyz + i * stride;
      if ((mask && !mask[i]) || !OrganizedView::is_valid_xyz(p)) {  // the mask first: after plane removal most pixels are out
        parent[i] = -1;
        continue;
      }
      std::int32_t root = static_cast<std::int32_t>(i);
      parent[i] = root;
      const float step = o.max_step(p[2]);
      const float step2 = step * step;
      auto try_link = [&](std::size_t j) {
        if (parent[j] < 0 || !grid_linked(p, xyz + j * stride, step2)) return;
        const std::int32_t r = uf_find(parent, std::int32_t(j));
        if (r < root) {  // the first linked tree always: r < i
          parent[root] = r;
          root = r;
        } else if (r > root) {
          parent[r] = root;
        }
      };
      if (u > 0) try_link(i - 1);
      if (v > 0) {
        try_link(i - row);
        if (diagonal) {
          if (u > 0) try_link(i - row - 1);
          if (u + 1 < w) try_link(i - row + 1);
        }
      }
    }
  }
}

}  // namespace detail

/// Clusters the valid points of `view` (restricted to pixels with a nonzero
/// `mask` entry when the mask is non-empty; it must then have width*height
/// entries). `out` is overwritten; its buffers are reused.
inline void grid_clusters(const OrganizedView& view, const GridClusteringOptions& options, Span<const std::uint8_t> mask,
                          GridClusters* out) {
  out->reset_unlabelled(view.size());  // link_grid writes every label
  auto fail = [&](ClusteringStatus s, const std::string& m) {
    std::fill(out->labels.begin(), out->labels.end(), -1);
    out->status = s;
    out->message = m;
  };
  std::string why;
  if (!options.validate(&why)) return fail(ClusteringStatus::kInvalidOptions, why);
  if (!view.is_organized() && !view.empty()) {
    return fail(ClusteringStatus::kNotOrganized, "grid clustering needs an organized cloud, got " +
                                                     std::to_string(view.width()) + "x" + std::to_string(view.height()));
  }
  if (!mask.empty() && mask.size() != view.size()) {
    return fail(ClusteringStatus::kMaskSizeMismatch,
                "mask has " + std::to_string(mask.size()) + " entries, the cloud " + std::to_string(view.size()));
  }
  // `labels` doubles as the union-find forest, then holds root sizes, then cluster numbers.
  std::int32_t* parent = out->labels.data();
  detail::link_grid(view, mask.empty() ? nullptr : mask.data(), options, parent);
  const std::size_t n = view.size();
  // Roots are their own component's smallest index, so one forward pass
  // resolves every pixel (a non-root's root lies before it and is final).
  std::vector<std::uint32_t> sizes;  // per root, in order of first pixel
  for (std::size_t i = 0; i < n; ++i) {
    if (detail::four_unclustered(parent, i, n)) {  // ahead of i, -1 is the only negative value
      i += 3;
      continue;
    }
    if (parent[i] < 0) continue;
    if (parent[i] == std::int32_t(i)) {
      parent[i] = -2 - std::int32_t(sizes.size());  // encode the slot of a root
      sizes.push_back(1);
    } else {
      std::int32_t r = parent[i];
      while (r >= 0) r = parent[r];  // at most a few hops: earlier pixels point at roots or at slots
      parent[i] = r;
      ++sizes[std::size_t(-2 - r)];
    }
  }
  // Keep clusters in [min_size, max_size], numbered by decreasing size (ties: first pixel).
  std::vector<std::uint32_t> order;
  for (std::uint32_t s = 0; s < sizes.size(); ++s) {
    const bool keep = sizes[s] >= options.min_size && (options.max_size == 0 || sizes[s] <= options.max_size);
    if (keep) order.push_back(s);
    else out->dropped_points += sizes[s];
  }
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return sizes[a] > sizes[b]; });
  std::vector<std::int32_t> number(sizes.size(), -1);
  for (std::size_t k = 0; k < order.size(); ++k) number[order[k]] = std::int32_t(k);
  out->offsets.resize(order.size() + 1);
  out->offsets[0] = 0;
  for (std::size_t k = 0; k < order.size(); ++k) out->offsets[k + 1] = out->offsets[k] + sizes[order[k]];
  out->indices.resize(out->offsets.back());
  std::vector<std::uint32_t> fill(out->offsets.begin(), out->offsets.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    if (detail::four_unclustered(parent, i, n)) {
      i += 3;
      continue;
    }
    const std::int32_t slot_code = parent[i];
    if (slot_code == -1) continue;
    const std::int32_t k = number[std::size_t(-2 - slot_code)];
    parent[i] = k;
    if (k >= 0) out->indices[fill[std::size_t(k)]++] = static_cast<std::uint32_t>(i);
  }
}

/// Convenience: clusters into a fresh result.
inline GridClusters grid_clusters(const OrganizedView& view, const GridClusteringOptions& options = {},
                                  Span<const std::uint8_t> mask = {}) {
  GridClusters out;
  grid_clusters(view, options, mask, &out);
  return out;
}

}  // namespace cpatch
