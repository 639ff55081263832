#pragma once
/// \file
/// Boundary coverage (patch_algorithms.md section 3): how much of the bound's
/// area actually holds points. A grid of square cells is laid over the
/// bound's extent; a cell is covered when it holds at least `min_fill` of
/// the points a uniform spread over the bound would put in it (its expected
/// count scaled by the fraction of the cell inside the bound). Coverage is
/// the covered share of the bound's area: cells count by the fraction of
/// them that lies inside the bound, so the thin slivers at a curved edge
/// neither help nor hurt. Patches fitted across holes, edges and one-sided
/// neighbourhoods score low; a uniformly sampled disk scores near 1.
///
/// Sparse points (a far patch holds a few dozen) would leave many cells
/// empty by chance, the partial cells at the edge above all, so cells are
/// judged in m x m blocks, m the smallest size at which a full block
/// expects ValidationOptions::coverage_min_expected points. Dense patches
/// keep m = 1, the grid above.

#include <algorithm>
#include <array>
#include <cmath>

#include "cpatch/core/patch.hpp"
#include "cpatch/core/span.hpp"
#include "cpatch/validate/validation_options.hpp"

namespace cpatch {

template <typename S>
struct CoverageSummary {
  S coverage = S(0);   ///< covered share of the bound area, [0, 1]
  int cells = 0;       ///< cells (blocks of m x m when sparse) that overlap the bound
  int covered = 0;     ///< of those, cells holding enough points
  int points_inside = 0;  ///< finite points whose projection lies inside the bound
};

/// Coverage of the bound of `patch` by the finite `points` (sensor frame).
template <typename S, typename P>
CoverageSummary<S> bound_coverage(const Patch<S>& patch, Span<const Vec3<P>> points, const ValidationOptions& o) {
  constexpr int kMax = 32;
  const Bound<S>& bound = patch.bound();
  Vec2<S> lo = Vec2<S>::Zero(), hi = Vec2<S>::Zero();
  bound.extent(lo, hi);
  const S side0 = S(o.coverage_cell_fraction) * bound.equivalent_radius();
  const int max_cells = std::clamp(o.coverage_max_cells, 1, kMax);
  // Clamped before the cast: a very elongated bound asks for more cells
  // than an int holds (and the cast of that is undefined); NaN gives 1.
  auto cells_along = [&](S extent) {
    const S c = std::ceil(extent / side0);
    return c >= S(max_cells) ? max_cells : c >= S(1) ? static_cast<int>(c) : 1;
  };
  const int nx = cells_along(hi.x() - lo.x()), ny = cells_along(hi.y() - lo.y());
  const S sx = (hi.x() - lo.x()) / S(nx), sy = (hi.y() - lo.y()) / S(ny);

  // Only the nx x ny corner of the fixed-size grids is used; clearing all
  // of them cost more than the whole point loop.
  std::array<int, kMax * kMax> count;
  for (int iy = 0; iy < ny; ++iy) std::fill_n(count.begin() + iy * kMax, nx, 0);
  CoverageSummary<S> out;
  for (const auto& q : points) {
    if (!q.allFinite()) continue;
    const Vec3<S> l = patch.to_local(q.template cast<S>());
    if (!bound.contains(l.x(), l.y())) continue;
    const int ix = std::clamp(static_cast<int>((l.x() - lo.x()) / sx), 0, nx - 1);
    const int iy = std::clamp(static_cast<int>((l.y() - lo.y()) / sy), 0, ny - 1);
    ++count[iy * kMax + ix];
    ++out.points_inside;
  }
  // Fraction of each cell inside the bound, from a 4x4 sample of its area.
  // The sample coordinates repeat along rows and columns, so for the
  // separable tests (circle, ellipse, rectangle) each coordinate's share of
  // Bound::contains is computed once: tx[i] + ty[j] <= limit is exactly
  // contains(x_i, y_j) (the same operations in the same order).
  constexpr int kSub = 4;
  std::array<S, kMax * kSub> xs, ys, tx, ty;  // first nx (ny) * kSub entries written before use
  for (int i = 0; i < nx * kSub; ++i) xs[i] = lo.x() + (S(i / kSub) + (S(i % kSub) + S(0.5)) / S(kSub)) * sx;
  for (int j = 0; j < ny * kSub; ++j) ys[j] = lo.y() + (S(j / kSub) + (S(j % kSub) + S(0.5)) / S(kSub)) * sy;
  const auto& p = bound.params();
  const bool separable = bound.type() != BoundType::kConvexQuad;
  S limit = S(1);
  auto share = [&](S c, S half, bool second) {
    switch (bound.type()) {
      case BoundType::kCircle: return c * c;
      case BoundType::kEllipse: {
        const S u = c / (second ? p[1] : p[0]);
        return u * u;
      }
      default: return std::abs(c) <= half ? S(0) : S(2);  // rectangle: both inside iff sum <= 1
    }
  };
  if (separable) {
    if (bound.type() == BoundType::kCircle) limit = p[0] * p[0];
    for (int i = 0; i < nx * kSub; ++i) tx[i] = share(xs[i], p[0], false);
    for (int j = 0; j < ny * kSub; ++j) ty[j] = share(ys[j], p[1], true);
  }
  // Per column (row) of cells, the least and greatest share of its samples:
  // rounding is monotonic, so when the greatest shares sum to at most the
  // limit every sample of the cell passes, and when the least ones exceed
  // it none does. Only the cells the boundary crosses test their samples.
  std::array<S, kMax> tx_min, tx_max, ty_min, ty_max;
  if (separable) {
    auto extremes = [&](const std::array<S, kMax * kSub>& t, int cells, std::array<S, kMax>& lo_t,
                        std::array<S, kMax>& hi_t) {
      for (int c = 0; c < cells; ++c) {
        lo_t[c] = hi_t[c] = t[c * kSub];
        for (int a = 1; a < kSub; ++a) {
          lo_t[c] = std::min(lo_t[c], t[c * kSub + a]);
          hi_t[c] = std::max(hi_t[c], t[c * kSub + a]);
        }
      }
    };
    extremes(tx, nx, tx_min, tx_max);
    extremes(ty, ny, ty_min, ty_max);
  }
  // Inside-samples per cell, then the cells judged in m x m blocks.
  std::array<unsigned char, kMax * kMax> inside;  // the nx x ny corner is written below
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      if (separable) {  // whole cells first; the 16 samples only where the boundary crosses
        if (tx_max[ix] + ty_max[iy] <= limit) {
          inside[iy * kMax + ix] = kSub * kSub;
          continue;
        }
        if (tx_min[ix] + ty_min[iy] > limit) {
          inside[iy * kMax + ix] = 0;
          continue;
        }
      }
      int k = 0;
      for (int a = 0; a < kSub; ++a) {
        for (int b = 0; b < kSub; ++b) {
          const int i = ix * kSub + a, j = iy * kSub + b;
          k += (separable ? tx[i] + ty[j] <= limit : bound.contains(xs[i], ys[j])) ? 1 : 0;
        }
      }
      inside[iy * kMax + ix] = static_cast<unsigned char>(k);
    }
  }
  const S per_cell = S(out.points_inside) * sx * sy / bound.area();  // expected points in a full cell
  int m = 1;
  const S wanted = S(o.coverage_min_expected);
  while (m < std::max(nx, ny) && S(m * m) * per_cell < wanted) ++m;
  const S per_block = S(m * m) * per_cell;
  S area_total = S(0), area_covered = S(0);
  for (int by = 0; by < ny; by += m) {
    for (int bx = 0; bx < nx; bx += m) {
      int k = 0, n = 0;
      for (int iy = by; iy < std::min(ny, by + m); ++iy) {
        for (int ix = bx; ix < std::min(nx, bx + m); ++ix) {
          k += inside[iy * kMax + ix];
          n += count[iy * kMax + ix];
        }
      }
      if (k == 0) continue;
      const S fraction = S(k) / S(kSub * kSub * m * m);  // of a full block
      ++out.cells;
      area_total += fraction;
      if (S(n) >= S(o.coverage_min_fill) * per_block * fraction && out.points_inside > 0) {
        ++out.covered;
        area_covered += fraction;
      }
    }
  }
  out.coverage = area_total > S(0) ? area_covered / area_total : S(0);
  return out;
}

}  // namespace cpatch
