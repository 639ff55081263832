#include "cpatch/core/patch_sampling.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "support/test_helpers.hpp"

namespace cpatch {
namespace {

using testing::describe;

template <typename S>
RigidTransform<S> some_pose() {
  return RigidTransform<S>::from_rotation_vector(Vec3<S>(S(0.4), S(-0.3), S(1.1)), Vec3<S>(S(0.2), S(-0.1), S(0.9)));
}

/// One patch per surface type, with the bound types each can carry (quads
/// only on planes), sized like a hand-sized patch.
template <typename S>
std::vector<Patch<S>> sampled_patches() {
  const auto pose = some_pose<S>();
  const std::vector<Bound<S>> bounds = {Bound<S>::circle(S(0.02)), Bound<S>::ellipse(S(0.03), S(0.015)),
                                        Bound<S>::rectangle(S(0.025), S(0.012))};
  const std::vector<Surface<S>> surfaces = {
      Surface<S>::plane(),           Surface<S>::elliptic_paraboloid(S(10), S(25)), Surface<S>::hyperbolic_paraboloid(S(-12), S(20)),
      Surface<S>::cylindric_paraboloid(S(-30)), Surface<S>::circular_paraboloid(S(15)), Surface<S>::sphere(S(20)),
      Surface<S>::circular_cylinder(S(-25))};
  std::vector<Patch<S>> patches;
  for (const auto& s : surfaces) {
    for (const auto& b : bounds) patches.emplace_back(s, b, pose);
  }
  patches.emplace_back(Surface<S>::plane(), Bound<S>::convex_quad(S(0.03), S(0.02), S(0.015), S(0.025), S(1.2)), pose);
  return patches;
}

template <typename S>
class PatchSampling : public ::testing::Test {
 protected:
  // Rounding of a sensor-frame point of a patch 1 m from the sensor, mapped
  // back to the local frame: a few units of epsilon [m].
  static constexpr double kPointTol = sizeof(S) == 4 ? 2e-6 : 1e-14;
  // Relative shrink toward the apex before the containment test, for
  // samples exactly on the boundary.
  static constexpr S kShrink = sizeof(S) == 4 ? S(1e-4) : S(1e-10);
};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(PatchSampling, Scalars);

template <typename S>
void expect_on_patch(const Patch<S>& patch, const Vec3<S>& p_sensor, double tol, S shrink) {
  const Vec3<S> q = patch.to_local(p_sensor);
  const double off = std::abs(double(patch.surface().implicit(q))) / double(patch.surface().gradient(q).norm());
  EXPECT_LE(off, tol) << describe(patch);
  EXPECT_TRUE(patch.bound().contains(q.x() * (S(1) - shrink), q.y() * (S(1) - shrink)))
      << describe(patch) << " at (" << q.x() << ", " << q.y() << ")";
}

// ---- Grid ------------------------------------------------------------------

TYPED_TEST(PatchSampling, GridPointsLieOnTheSurfaceInsideTheBound) {
  using S = TypeParam;
  for (const auto& patch : sampled_patches<S>()) {
    const auto points = sample_grid(patch, 20);
    ASSERT_FALSE(points.empty()) << describe(patch);
    for (const auto& p : points) expect_on_patch(patch, p, this->kPointTol, this->kShrink);
  }
}

TYPED_TEST(PatchSampling, GridIsALatticeThroughTheApexInRowMajorOrder) {
  using S = TypeParam;
  const Patch<S> patch(Surface<S>::elliptic_paraboloid(S(10), S(20)), Bound<S>::ellipse(S(0.03), S(0.02)), some_pose<S>());
  const int cells = 12;
  const auto points = sample_grid(patch, cells);
  const double h = 0.06 / cells;  // the longer side of the bounding box / cells
  bool apex = false;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3<S> q = patch.to_local(points[i]);
    EXPECT_NEAR(double(q.x()) / h, std::round(double(q.x()) / h), 1e-3);
    EXPECT_NEAR(double(q.y()) / h, std::round(double(q.y()) / h), 1e-3);
    apex = apex || q.norm() < S(1e-6);
    if (i > 0) {
      const Vec3<S> prev = patch.to_local(points[i - 1]);
      const bool next_row = q.y() > prev.y() + S(h / 2);
      EXPECT_TRUE(next_row || (std::abs(q.y() - prev.y()) < S(h / 2) && q.x() > prev.x()));
    }
  }
  EXPECT_TRUE(apex);
}

TYPED_TEST(PatchSampling, GridCountIsProportionalToTheArea) {
  using S = TypeParam;
  const auto pose = some_pose<S>();
  for (const auto& bound : {Bound<S>::circle(S(0.02)), Bound<S>::ellipse(S(0.04), S(0.01)), Bound<S>::rectangle(S(0.02), S(0.03)),
                            Bound<S>::convex_quad(S(0.03), S(0.02), S(0.015), S(0.025), S(1.2))}) {
    const Patch<S> patch(Surface<S>::plane(), bound, pose);
    Vec2<S> lo = Vec2<S>::Zero(), hi = Vec2<S>::Zero();
    bound.extent(lo, hi);
    double perimeter = 0;
    for (int i = 0; i < 400; ++i) {
      perimeter += double((bound.boundary_point(S(i + 1) / S(400)) - bound.boundary_point(S(i) / S(400))).norm());
    }
    for (const int cells : {10, 40, 160}) {
      const double h = double(std::max(hi.x() - lo.x(), hi.y() - lo.y())) / cells;
      const double n = double(sample_grid(patch, cells).size());
      // Lattice points of a convex region: |N h^2 - A| <= perimeter h + O(h^2).
      EXPECT_LE(std::abs(n * h * h - double(bound.area())), perimeter * h + 4 * h * h)
          << to_string(bound.type()) << " cells=" << cells;
    }
  }
}

TYPED_TEST(PatchSampling, GridDropsPointsOffASphereSmallerThanItsBound) {
  using S = TypeParam;
  const Patch<S> patch(Surface<S>::sphere(S(50)), Bound<S>::circle(S(0.05)), some_pose<S>());  // R = 2 cm
  const auto points = sample_grid(patch, 100);                                             // h = 1 mm
  const double expected = kPi<double> * 0.02 * 0.02 / 1e-6;                               // nodes within R
  EXPECT_NEAR(double(points.size()), expected, 2 * kPi<double> * 0.02 / 1e-3 + 4);
  for (const auto& p : points) {
    const Vec3<S> q = patch.to_local(p);
    EXPECT_LE(std::hypot(double(q.x()), double(q.y())), 0.02 + 1e-6);
    EXPECT_TRUE(q.allFinite());
  }
}

TYPED_TEST(PatchSampling, GridRejectsBadCellCounts) {
  using S = TypeParam;
  const Patch<S> patch(Surface<S>::plane(), Bound<S>::circle(S(0.02)), some_pose<S>());
  EXPECT_TRUE(sample_grid(patch, 0).empty());
  EXPECT_TRUE(sample_grid(patch, -3).empty());
  EXPECT_TRUE(sample_grid(patch, kMaxGridCellsAcross + 1).empty());
  std::vector<Vec3<S>> out(5, Vec3<S>::Ones());
  sample_grid(patch, 0, out);
  EXPECT_TRUE(out.empty());  // cleared, not left stale
  // One cell across: the apex alone.
  const auto one = sample_grid(patch, 1);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_LE((one[0] - patch.center()).norm(), S(1e-6));
}

// ---- Mesh ------------------------------------------------------------------

template <typename S>
double mesh_area(const PatchMesh<S>& mesh) {
  double area = 0;
  for (const auto& t : mesh.triangles) {
    const Vec3d a = mesh.vertices[t[0]].template cast<double>(), b = mesh.vertices[t[1]].template cast<double>(),
                c = mesh.vertices[t[2]].template cast<double>();
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

TYPED_TEST(PatchSampling, MeshVerticesLieOnTheSurfaceInsideTheBoundWithTheirNormals) {
  using S = TypeParam;
  for (const auto& patch : sampled_patches<S>()) {
    const auto mesh = triangulate(patch, 6, 24);
    ASSERT_EQ(mesh.vertices.size(), mesh.normals.size());
    ASSERT_GE(mesh.vertices.size(), 1u + 6 * 24) << describe(patch);  // polygons may add up to 4 samples per ring
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      expect_on_patch(patch, mesh.vertices[i], this->kPointTol, this->kShrink);
      const Vec3<S> q = patch.to_local(mesh.vertices[i]);
      EXPECT_NEAR(double(mesh.normals[i].norm()), 1.0, 4 * std::numeric_limits<S>::epsilon());
      EXPECT_LE(double((mesh.normals[i] - patch.normal_at(q.x(), q.y())).norm()), 16 * std::numeric_limits<S>::epsilon());
    }
    EXPECT_LE(double((mesh.vertices[0] - patch.center()).norm()), this->kPointTol);
  }
}

TYPED_TEST(PatchSampling, MeshCountsAndIndices) {
  using S = TypeParam;
  const Patch<S> patch(Surface<S>::circular_paraboloid(S(15)), Bound<S>::circle(S(0.02)), some_pose<S>());
  const auto mesh = triangulate(patch, 5, 17);
  EXPECT_EQ(mesh.vertices.size(), 1u + 5 * 17);
  EXPECT_EQ(mesh.triangles.size(), 17u * (2 * 5 - 1));  // the fan, then two per cell
  for (const auto& patch2 : sampled_patches<S>()) {
    const auto m = triangulate(patch2, 3, 12);
    for (const auto& t : m.triangles) {
      for (const int v : t) {
        EXPECT_GE(v, 0);
        EXPECT_LT(v, static_cast<int>(m.vertices.size()));
      }
      EXPECT_TRUE(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
    }
  }
}

TYPED_TEST(PatchSampling, MeshTrianglesAreCounterClockwiseSeenFromPlusZ) {
  using S = TypeParam;
  for (const auto& patch : sampled_patches<S>()) {
    const auto mesh = triangulate(patch, 6, 24);
    ASSERT_FALSE(mesh.triangles.empty());
    for (const auto& t : mesh.triangles) {
      const Vec3d a = mesh.vertices[t[0]].template cast<double>(), b = mesh.vertices[t[1]].template cast<double>(),
                  c = mesh.vertices[t[2]].template cast<double>();
      const Vec3d n = (mesh.normals[t[0]] + mesh.normals[t[1]] + mesh.normals[t[2]]).template cast<double>();
      EXPECT_GT((b - a).cross(c - a).dot(n), 0.0) << describe(patch);
      // And in the local frame, seen down the apex normal: positive area in xy.
      const Vec3<S> la = patch.to_local(mesh.vertices[t[0]]), lb = patch.to_local(mesh.vertices[t[1]]),
                    lc = patch.to_local(mesh.vertices[t[2]]);
      EXPECT_GT(double((lb - la).x() * (lc - la).y() - (lb - la).y() * (lc - la).x()), 0.0) << describe(patch);
    }
  }
}

TYPED_TEST(PatchSampling, PolygonCornersAreMeshVertices) {
  // detail::boundary_params() depends on how Bound::boundary_point() walks a
  // polygon; its corner parameters must give the corners.
  using S = TypeParam;
  const S tol = sizeof(S) == 4 ? S(1e-6) : S(1e-15);
  const Bound<S> rect = Bound<S>::rectangle(S(0.03), S(0.01));
  const Bound<S> quad = Bound<S>::convex_quad(S(0.03), S(0.02), S(0.015), S(0.025), S(1.2));
  const auto qv = quad.quad_vertices();
  const std::vector<std::vector<Vec2<S>>> corners = {
      {Vec2<S>(S(0.03), S(-0.01)), Vec2<S>(S(0.03), S(0.01)), Vec2<S>(S(-0.03), S(0.01)), Vec2<S>(S(-0.03), S(-0.01))},
      {qv[0], qv[1], qv[2], qv[3]}};
  const Bound<S>* bounds[] = {&rect, &quad};
  for (int b = 0; b < 2; ++b) {
    const auto t = detail::boundary_params(*bounds[b], 32);
    for (const Vec2<S>& corner : corners[b]) {
      S best = S(1);
      for (const S ti : t) best = std::min(best, (bounds[b]->boundary_point(ti) - corner).norm());
      EXPECT_LE(best, tol) << to_string(bounds[b]->type());
    }
  }
}

TYPED_TEST(PatchSampling, PlaneMeshAreaIsTheBoundArea) {
  using S = TypeParam;
  const double tol = sizeof(S) == 4 ? 2e-6 : 1e-13;  // relative, rounding only
  const auto pose = some_pose<S>();
  // Polygons: exact at any resolution.
  for (const auto& bound : {Bound<S>::rectangle(S(0.02), S(0.03)), Bound<S>::convex_quad(S(0.03), S(0.02), S(0.015), S(0.025), S(1.2))}) {
    for (const int segments : {4, 7, 32}) {
      const double a = mesh_area(triangulate(Patch<S>(Surface<S>::plane(), bound, pose), 3, segments));
      EXPECT_NEAR(a / double(bound.area()), 1.0, tol) << to_string(bound.type()) << " segments=" << segments;
    }
  }
  // Circles and ellipses: the inscribed polygon (an affine image of the
  // regular one for an ellipse), converging as segments^-2.
  for (const auto& bound : {Bound<S>::circle(S(0.02)), Bound<S>::ellipse(S(0.04), S(0.01))}) {
    for (const int segments : {8, 32, 128}) {
      const double a = mesh_area(triangulate(Patch<S>(Surface<S>::plane(), bound, pose), 4, segments));
      const double polygon = segments / (2 * kPi<double>) * std::sin(2 * kPi<double> / segments);
      EXPECT_NEAR(a / double(bound.area()), polygon, tol) << to_string(bound.type()) << " segments=" << segments;
      EXPECT_LE(1 - polygon, 7.0 / (segments * segments));  // 2 pi^2 / (3 n^2)
    }
  }
}

TYPED_TEST(PatchSampling, CurvedMeshAreaConvergesToTheSurfaceArea) {
  using S = TypeParam;
  const auto pose = some_pose<S>();
  struct Case {
    Patch<S> patch;
    double area;  // analytic surface area of the bounded patch [m^2]
  };
  const double k = 15, r = 0.02, R = 1 / 20.0, hx = 0.025, hy = 0.015, Rc = 1 / 25.0;
  const Case cases[] = {
      // Paraboloid of revolution over a disc: 2 pi / (3 k^2) ((1 + k^2 r^2)^(3/2) - 1).
      {Patch<S>(Surface<S>::circular_paraboloid(S(k)), Bound<S>::circle(S(r)), pose),
       2 * kPi<double> / (3 * k * k) * (std::pow(1 + k * k * r * r, 1.5) - 1)},
      // Spherical cap over a disc: 2 pi R (R - sqrt(R^2 - r^2)).
      {Patch<S>(Surface<S>::sphere(S(20)), Bound<S>::circle(S(r)), pose), 2 * kPi<double> * R * (R - std::sqrt(R * R - r * r))},
      // Cylinder over a rectangle: 2 hx * 2 R asin(hy / R).
      {Patch<S>(Surface<S>::circular_cylinder(S(-25)), Bound<S>::rectangle(S(hx), S(hy)), pose), 4 * hx * Rc * std::asin(hy / Rc)},
  };
  for (const Case& c : cases) {
    double previous_error = 1;
    for (const int level : {1, 2, 4, 8}) {
      const double a = mesh_area(triangulate(c.patch, 8 * level, 32 * level));
      const double error = std::abs(a / c.area - 1);
      EXPECT_LT(error, previous_error) << describe(c.patch) << " level=" << level;
      previous_error = error;
    }
    // 64 rings x 256 samples: the discretisation error is O(h^2), ~1e-4.
    EXPECT_LT(previous_error, sizeof(S) == 4 ? 1e-3 : 3e-4) << describe(c.patch);
  }
  // Saddles and elliptic paraboloids: Cauchy convergence of the sequence.
  for (const auto& surface : {Surface<S>::hyperbolic_paraboloid(S(-12), S(20)), Surface<S>::elliptic_paraboloid(S(10), S(25))}) {
    const Patch<S> patch(surface, Bound<S>::ellipse(S(0.03), S(0.015)), pose);
    const double a1 = mesh_area(triangulate(patch, 16, 64)), a2 = mesh_area(triangulate(patch, 32, 128)),
                 a3 = mesh_area(triangulate(patch, 64, 256));
    EXPECT_LT(std::abs(a3 - a2), 0.5 * std::abs(a2 - a1)) << describe(patch);
    EXPECT_LT(std::abs(a3 - a2) / a3, 1e-3) << describe(patch);
    EXPECT_GT(a3, double(patch.area()));  // a curved surface has more area than its projection
  }
}

TYPED_TEST(PatchSampling, MeshLeavesOutVerticesOffASmallSphere) {
  using S = TypeParam;
  const Patch<S> patch(Surface<S>::sphere(S(45)), Bound<S>::circle(S(0.05)), some_pose<S>());  // R = 2.2 cm < 5 cm
  const auto mesh = triangulate(patch, 10, 16);
  // Rings 1..4 (radius 0.5 .. 2.0 cm) reach the sheet, ring 5 (2.5 cm) does not.
  EXPECT_EQ(mesh.vertices.size(), 1u + 4 * 16);
  EXPECT_EQ(mesh.triangles.size(), 16u * (2 * 4 - 1));
  for (const auto& v : mesh.vertices) EXPECT_TRUE(v.allFinite());
}

TYPED_TEST(PatchSampling, MeshRejectsBadResolutions) {
  using S = TypeParam;
  const Patch<S> patch(Surface<S>::plane(), Bound<S>::circle(S(0.02)), some_pose<S>());
  for (const auto& [rings, segments] : {std::pair{0, 32}, std::pair{8, 2}, std::pair{-1, 8}, std::pair{1 << 20, 1 << 10}}) {
    const auto mesh = triangulate(patch, rings, segments);
    EXPECT_TRUE(mesh.vertices.empty() && mesh.normals.empty() && mesh.triangles.empty()) << rings << " x " << segments;
  }
  const auto smallest = triangulate(patch, 1, 3);
  EXPECT_EQ(smallest.vertices.size(), 4u);
  EXPECT_EQ(smallest.triangles.size(), 3u);
}

}  // namespace
}  // namespace cpatch
