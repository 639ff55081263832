#pragma once
/// \file
/// Sampling a bounded patch: a regular grid of surface points (coverage,
/// synthetic clouds, tests) and a triangle mesh (visualisation: PLY output,
/// viewers).
///
/// Both work in the patch's local frame, where the surface is the sheet
/// z = height(x, y) through the apex (Surface::height) over the bound's
/// region of the xy plane, and return sensor-frame geometry
/// (Patch::to_sensor). Where a sphere or cylinder is smaller than its bound,
/// the sheet does not reach the whole region: those samples are dropped.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "cpatch/core/bound.hpp"
#include "cpatch/core/patch.hpp"
#include "cpatch/core/types.hpp"

namespace cpatch {

/// Largest `cells_across` that sample_grid() accepts (about 1.3e7 nodes).
constexpr int kMaxGridCellsAcross = 4096;

/// Surface points of a patch on a regular grid in local xy, into `out`
/// (cleared first; its capacity is reused).
///
/// The grid step is h = (the longer side of the bound's bounding box) /
/// cells_across; the nodes are the integer multiples (i h, j h), a lattice
/// through the apex, kept when Bound::contains(i h, j h) holds and the
/// surface height there is finite. They come in rows of ascending y, each
/// of ascending x, as sensor-frame points. Their number is about
/// area / h^2 (plus a boundary term of order perimeter / h), so about
/// cells_across^2 times the fraction of the bounding box the region fills.
///
/// Preconditions: 1 <= cells_across <= kMaxGridCellsAcross, else `out` is
/// left empty.
template <typename S>
void sample_grid(const Patch<S>& patch, int cells_across, std::vector<Vec3<S>>& out) {
  out.clear();
  if (cells_across < 1 || cells_across > kMaxGridCellsAcross) return;
  Vec2<S> lo = Vec2<S>::Zero(), hi = Vec2<S>::Zero();
  patch.bound().extent(lo, hi);
  const S h = std::max(hi.x() - lo.x(), hi.y() - lo.y()) / S(cells_across);
  const int i0 = static_cast<int>(std::ceil(lo.x() / h)), i1 = static_cast<int>(std::floor(hi.x() / h));
  const int j0 = static_cast<int>(std::ceil(lo.y() / h)), j1 = static_cast<int>(std::floor(hi.y() / h));
  for (int j = j0; j <= j1; ++j) {
    const S y = S(j) * h;
    for (int i = i0; i <= i1; ++i) {
      const S x = S(i) * h;
      if (!patch.bound().contains(x, y)) continue;
      const S z = patch.surface().height(x, y);
      if (std::isfinite(z)) out.push_back(patch.to_sensor(Vec3<S>(x, y, z)));
    }
  }
}

/// sample_grid() into a new vector.
template <typename S>
std::vector<Vec3<S>> sample_grid(const Patch<S>& patch, int cells_across) {
  std::vector<Vec3<S>> out;
  sample_grid(patch, cells_across, out);
  return out;
}

/// An indexed triangle mesh of a patch, sensor frame.
template <typename S>
struct PatchMesh {
  std::vector<Vec3<S>> vertices;              ///< on the surface, sensor frame [m]
  std::vector<Vec3<S>> normals;               ///< unit surface normal per vertex, toward the patch's +z side
  std::vector<std::array<int, 3>> triangles;  ///< vertex indices, counter-clockwise seen from the +z side
};

/// Largest number of vertices triangulate() builds (rings * segments + 1).
constexpr int kMaxMeshVertices = 1 << 22;

namespace detail {

/// Boundary parameters t (Bound::boundary_point) of the mesh's angular
/// samples, counter-clockwise from t = 0. Circles and ellipses: uniform in
/// t. Rectangles and quads: every corner, and each edge split evenly into
/// a number of pieces proportional to its length (at least one), so that
/// the mesh of a planar polygon is the polygon itself. Relies on
/// boundary_point() walking the polygon by arc length from the vertex at
/// t = 0 (the rectangle's (hx, -hy), the quad's first vertex); the tests
/// check that the corners come out as corners.
template <typename S>
std::vector<S> boundary_params(const Bound<S>& bound, int segments) {
  std::vector<S> t;
  const auto& p = bound.params();
  std::array<S, 4> len{};
  switch (bound.type()) {
    case BoundType::kCircle:
    case BoundType::kEllipse:
      for (int s = 0; s < segments; ++s) t.push_back(S(s) / S(segments));
      return t;
    case BoundType::kRectangle: len = {S(2) * p[1], S(2) * p[0], S(2) * p[1], S(2) * p[0]}; break;
    case BoundType::kConvexQuad: {
      const auto v = bound.quad_vertices();
      for (int e = 0; e < 4; ++e) len[e] = (v[(e + 1) % 4] - v[e]).norm();
      break;
    }
  }
  const S perimeter = len[0] + len[1] + len[2] + len[3];
  S start = S(0);
  for (int e = 0; e < 4; ++e) {
    const int pieces = std::max(1, static_cast<int>(std::lround(S(segments) * len[e] / perimeter)));
    for (int k = 0; k < pieces; ++k) t.push_back((start + len[e] * S(k) / S(pieces)) / perimeter);
    start += len[e];
  }
  return t;
}

}  // namespace detail

/// A triangle mesh of the bounded patch on a polar grid: the apex, and
/// `rings` copies of the boundary curve scaled by r / rings (r = 1..rings)
/// about the apex, each sampled at the same boundary parameters (about
/// `segments` of them, uniform for circles and ellipses, through every
/// corner of rectangles and quads; see detail::boundary_params). Every
/// bound is convex around the apex, so the rings nest and the triangles
/// tile the region: a fan around the apex, then two triangles per cell
/// between rings. Vertices are surface points (Surface::height) in the
/// sensor frame, normals Surface::unit_normal there; triangles are
/// counter-clockwise seen from the +z side, i.e. their right-hand normals
/// point like the vertex normals.
///
/// Vertices off the sheet (a sphere or cylinder smaller than its bound) are
/// left out, with the triangles that use them. The mesh area tends to the
/// bounded surface's area as rings and segments grow; for a plane with a
/// rectangle or quad bound it is bound.area() at any resolution, with a
/// circle or ellipse the inscribed polygon's (segments / 2 pi) sin(2 pi /
/// segments) times bound.area().
///
/// Preconditions: rings >= 1, segments >= 3, rings * segments + 1 <=
/// kMaxMeshVertices; else the mesh is empty.
template <typename S>
PatchMesh<S> triangulate(const Patch<S>& patch, int rings = 8, int segments = 32) {
  PatchMesh<S> mesh;
  if (rings < 1 || segments < 3 || static_cast<long long>(rings) * (segments + 4) + 1 > kMaxMeshVertices) return mesh;
  const std::vector<S> t = detail::boundary_params(patch.bound(), segments);
  const int n = static_cast<int>(t.size());
  std::vector<Vec2<S>> boundary(n);
  for (int s = 0; s < n; ++s) boundary[s] = patch.bound().boundary_point(t[s]);
  // Polar grid index: 0 the apex, 1 + (r - 1) n + s ring r, sample s.
  std::vector<int> index(1 + static_cast<std::size_t>(rings) * n, -1);
  const auto add = [&](int grid, const Vec2<S>& xy) {
    const Vec3<S> p = patch.surface().point_at(xy.x(), xy.y());
    if (!p.allFinite()) return;
    index[grid] = static_cast<int>(mesh.vertices.size());
    mesh.vertices.push_back(patch.to_sensor(p));
    mesh.normals.push_back(patch.pose().rotation * patch.surface().unit_normal(p));
  };
  add(0, Vec2<S>::Zero());
  for (int r = 1; r <= rings; ++r) {
    for (int s = 0; s < n; ++s) add(1 + (r - 1) * n + s, boundary[s] * (S(r) / S(rings)));
  }
  const auto tri = [&](int a, int b, int c) {
    if (index[a] >= 0 && index[b] >= 0 && index[c] >= 0) mesh.triangles.push_back({index[a], index[b], index[c]});
  };
  for (int s = 0; s < n; ++s) tri(0, 1 + s, 1 + (s + 1) % n);
  for (int r = 1; r < rings; ++r) {
    for (int s = 0; s < n; ++s) {
      const int a = 1 + (r - 1) * n + s, d = 1 + (r - 1) * n + (s + 1) % n;  // inner ring
      const int b = a + n, c = d + n;                                       // outer ring
      tri(a, b, c);
      tri(a, c, d);
    }
  }
  return mesh;
}

}  // namespace cpatch
