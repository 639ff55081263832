// bound_coverage's shortcuts (per-coordinate shares, whole cells decided
// from their extreme samples) against the definition in coverage.hpp, run
// literally: every cell's 4 x 4 samples tested with Bound::contains. The
// shortcuts are exact, so the results must be equal, not close.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "cpatch/validate/coverage.hpp"

namespace cpatch {
namespace {

CoverageSummary<double> reference_coverage(const Patchd& patch, const std::vector<Vec3d>& points,
                                           const ValidationOptions& o) {
  const Bound<double>& bound = patch.bound();
  Vec2<double> lo = Vec2<double>::Zero(), hi = Vec2<double>::Zero();
  bound.extent(lo, hi);
  const double side0 = o.coverage_cell_fraction * bound.equivalent_radius();
  const int nx = std::clamp(static_cast<int>(std::ceil((hi.x() - lo.x()) / side0)), 1, o.coverage_max_cells);
  const int ny = std::clamp(static_cast<int>(std::ceil((hi.y() - lo.y()) / side0)), 1, o.coverage_max_cells);
  const double sx = (hi.x() - lo.x()) / nx, sy = (hi.y() - lo.y()) / ny;
  std::vector<int> count(nx * ny, 0), inside(nx * ny, 0);
  CoverageSummary<double> out;
  for (const Vec3d& q : points) {
    const Vec3d l = patch.to_local(q);
    if (!bound.contains(l.x(), l.y())) continue;
    const int ix = std::clamp(static_cast<int>((l.x() - lo.x()) / sx), 0, nx - 1);
    const int iy = std::clamp(static_cast<int>((l.y() - lo.y()) / sy), 0, ny - 1);
    ++count[iy * nx + ix];
    ++out.points_inside;
  }
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      for (int a = 0; a < 4; ++a) {
        for (int b = 0; b < 4; ++b) {
          const double x = lo.x() + (ix + (a + 0.5) / 4) * sx, y = lo.y() + (iy + (b + 0.5) / 4) * sy;
          inside[iy * nx + ix] += bound.contains(x, y) ? 1 : 0;
        }
      }
    }
  }
  const double per_cell = out.points_inside * sx * sy / bound.area();
  int m = 1;
  while (m < std::max(nx, ny) && m * m * per_cell < o.coverage_min_expected) ++m;
  double total = 0, covered = 0;
  for (int by = 0; by < ny; by += m) {
    for (int bx = 0; bx < nx; bx += m) {
      int k = 0, n = 0;
      for (int iy = by; iy < std::min(ny, by + m); ++iy) {
        for (int ix = bx; ix < std::min(nx, bx + m); ++ix) {
          k += inside[iy * nx + ix];
          n += count[iy * nx + ix];
        }
      }
      if (k == 0) continue;
      const double fraction = double(k) / (16 * m * m);
      ++out.cells;
      total += fraction;
      const double per_block = m * m * per_cell;
      if (n >= o.coverage_min_fill * per_block * fraction && out.points_inside > 0) {
        ++out.covered;
        covered += fraction;
      }
    }
  }
  out.coverage = total > 0 ? covered / total : 0.0;
  return out;
}

TEST(Coverage, EqualsTheCellByCellDefinition) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int compared = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const double a = 0.01 + 0.05 * u(rng), b = 0.01 + 0.05 * u(rng);
    Bound<double> bound = Bound<double>::circle(a);
    switch (trial % 4) {
      case 1: bound = Bound<double>::ellipse(a, b); break;
      case 2: bound = Bound<double>::rectangle(a, b); break;
      case 3: bound = Bound<double>::convex_quad(a, b, 0.5 * (a + b), 0.02 + 0.03 * u(rng), 1.0 + u(rng)); break;
      default: break;
    }
    // Quads go with planes only.
    const Surface<double> surface =
        bound.type() == BoundType::kConvexQuad ? Surface<double>::plane() : Surface<double>::elliptic_paraboloid(5.0, 12.0);
    const Patchd patch(surface, bound,
                       RigidTransformd{so3_exp(Vec3d(u(rng), u(rng), u(rng))), Vec3d(0.1, -0.2, 1.0)});
    // A blob of some size and density, off centre, so cells are full,
    // empty and partly filled; a few points fall outside the bound.
    const int n = 5 + static_cast<int>(300 * u(rng));
    const double cx = (u(rng) - 0.5) * a, cy = (u(rng) - 0.5) * b, spread = 0.3 + u(rng);
    std::vector<Vec3d> points;
    for (int i = 0; i < n; ++i) {
      const double x = cx + spread * a * (2 * u(rng) - 1), y = cy + spread * b * (2 * u(rng) - 1);
      points.push_back(patch.point_at(x, y));
    }
    ValidationOptions o;
    o.coverage_cell_fraction = 0.2 + 0.8 * u(rng);
    o.coverage_max_cells = 4 + trial % 29;
    const CoverageSummary<double> fast = bound_coverage(patch, Span<const Vec3d>(points), o);
    const CoverageSummary<double> ref = reference_coverage(patch, points, o);
    ASSERT_EQ(fast.points_inside, ref.points_inside) << "trial " << trial;
    ASSERT_EQ(fast.cells, ref.cells) << "trial " << trial;
    ASSERT_EQ(fast.covered, ref.covered) << "trial " << trial;
    ASSERT_EQ(fast.coverage, ref.coverage) << "trial " << trial;
    ++compared;
  }
  EXPECT_EQ(compared, 400);
}

}  // namespace
}  // namespace cpatch
