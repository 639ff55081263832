#include "cpatch/validate/patch_validation.hpp"

#include <gtest/gtest.h>

#include "support/synthetic_patch.hpp"

namespace cpatch {
namespace {

Patchd disk_patch(double k = 10.0) {
  const Mat3d R = so3_exp(Vec3d(0.3, -0.2, 0.4)) * Mat3d(Vec3d(-1, 1, -1).asDiagonal());
  return Patchd(Surface<double>::circular_paraboloid(k), Bound<double>::circle(0.04), RigidTransformd{R, Vec3d(0, 0, 1)});
}

// Points on a fine grid over the disk (about 1200), then a region removed.
template <typename Keep>
std::vector<Vec3d> disk_points(const Patchd& p, Keep keep) {
  std::vector<Vec3d> out;
  for (int i = -35; i <= 35; ++i) {
    for (int j = -35; j <= 35; ++j) {
      const double x = 0.04 * i / 35.0, y = 0.04 * j / 35.0;
      if (p.bound().contains(x, y) && keep(x, y)) out.push_back(p.point_at(x, y));
    }
  }
  return out;
}

TEST(Coverage, FullDiskHoleAndHalfDisk) {
  const Patchd p = disk_patch();
  const ValidationOptions o;
  const auto full = disk_points(p, [](double, double) { return true; });
  const auto hole = disk_points(p, [](double x, double y) { return x * x + y * y > 0.02 * 0.02; });  // 25 % of the area
  const auto half = disk_points(p, [](double x, double) { return x > 0; });
  const double c_full = bound_coverage(p, Span<const Vec3d>(full), o).coverage;
  const double c_hole = bound_coverage(p, Span<const Vec3d>(hole), o).coverage;
  const double c_half = bound_coverage(p, Span<const Vec3d>(half), o).coverage;
  // Cell resolution is r/2, so the hole's and the half's edges blur by
  // about one cell: +-0.1 around the area fractions.
  EXPECT_GT(c_full, 0.97);
  EXPECT_NEAR(c_hole, 0.75, 0.1);
  EXPECT_NEAR(c_half, 0.5, 0.1);
  EXPECT_TRUE(validate_patch(p, Span<const Vec3d>(full), o).accepted());
  EXPECT_EQ(validate_patch(p, Span<const Vec3d>(half), o).verdict, PatchVerdict::kCoverageTooLow);
}

TEST(Coverage, RandomUniformSamplesOf50PointsMostlyPass) {
  // 50 uniform points put ~4 in each full r/2 cell; Poisson gaps leave some
  // cells short, so coverage of a complete neighbourhood is typically ~0.9
  // and should pass the 0.75 threshold in nearly every draw.
  const Patchd p = disk_patch();
  int pass = 0;
  for (int t = 0; t < 200; ++t) {
    const auto s = testing::sample_patch(p, 50, 40 + t);
    pass += bound_coverage(p, Span<const Vec3d>(s.points), ValidationOptions{}).coverage >= 0.75 ? 1 : 0;
  }
  EXPECT_GT(pass, 190);
}

TEST(Coverage, SparseSamplesAreJudgedInBlocks) {
  // 20 uniform points (a far patch) put ~1.6 in each r/2 cell: judged cell
  // by cell, about 45 % of complete neighbourhoods fail by chance (113 of
  // 200 passed). Judged in blocks that expect 3 points, nearly all pass and
  // half of one still fails.
  const Patchd p = disk_patch();
  ValidationOptions cellwise;
  cellwise.coverage_min_expected = 0;
  int pass = 0, pass_cellwise = 0, half_pass = 0;
  for (int t = 0; t < 200; ++t) {
    const auto s = testing::sample_patch(p, 20, 900 + t);
    pass += bound_coverage(p, Span<const Vec3d>(s.points), ValidationOptions{}).coverage >= 0.75 ? 1 : 0;
    pass_cellwise += bound_coverage(p, Span<const Vec3d>(s.points), cellwise).coverage >= 0.75 ? 1 : 0;
    std::vector<Vec3d> half;
    for (const Vec3d& q : testing::sample_patch(p, 40, 1900 + t).points)
      if (p.to_local(q).x() > 0) half.push_back(q);
    half_pass += bound_coverage(p, Span<const Vec3d>(half), ValidationOptions{}).coverage >= 0.75 ? 1 : 0;
  }
  EXPECT_GT(pass, 170);
  EXPECT_LT(pass_cellwise, 140);
  EXPECT_EQ(half_pass, 0);
}

TEST(Coverage, DensePatchesKeepSingleCells) {
  // With ~1200 points every cell expects dozens: blocks change nothing.
  const Patchd p = disk_patch();
  const auto half = disk_points(p, [](double x, double) { return x > 0; });
  ValidationOptions cellwise;
  cellwise.coverage_min_expected = 0;
  const CoverageSummary<double> a = bound_coverage(p, Span<const Vec3d>(half), ValidationOptions{});
  const CoverageSummary<double> b = bound_coverage(p, Span<const Vec3d>(half), cellwise);
  EXPECT_EQ(a.cells, b.cells);
  EXPECT_EQ(a.covered, b.covered);
  EXPECT_EQ(a.coverage, b.coverage);
}

TEST(Residual, IsExactDistanceToTheSurface) {
  const Patchd p = disk_patch();
  auto pts = disk_points(p, [](double, double) { return true; });
  EXPECT_LT(surface_residual(p, Span<const Vec3d>(pts)).rms, 1e-12);
  // Move every point 3 mm along its own surface normal: the residual is 3 mm
  // exactly (the offset stays below the 10 cm radius of curvature).
  for (auto& q : pts) {
    const Vec3d l = p.to_local(q);
    q += 0.003 * p.normal_at(l.x(), l.y());
  }
  const auto r = surface_residual(p, Span<const Vec3d>(pts));
  EXPECT_NEAR(r.rms, 0.003, 1e-9);
  EXPECT_NEAR(r.max, 0.003, 1e-9);
}

TEST(Validation, VerdictsNameTheFailedTest) {
  const Patchd p = disk_patch();
  auto pts = disk_points(p, [](double, double) { return true; });
  ValidationOptions o;
  EXPECT_TRUE(validate_patch(p, Span<const Vec3d>(pts), o).accepted());

  o.max_residual = 1e-3;
  for (std::size_t i = 0; i < pts.size(); i += 2) pts[i] += p.normal() * 0.004;
  auto v = validate_patch(p, Span<const Vec3d>(pts), o);
  EXPECT_EQ(v.verdict, PatchVerdict::kResidualTooLarge);
  EXPECT_NE(v.describe(o).find("residual"), std::string::npos);

  // |k| = 60 1/m over a 4 cm bound: 60 > 1.5 / 0.04 = 37.5.
  const Patchd tight = disk_patch(60.0);
  const auto tp = disk_points(tight, [](double, double) { return true; });
  v = validate_patch(tight, Span<const Vec3d>(tp), ValidationOptions{});
  EXPECT_EQ(v.verdict, PatchVerdict::kCurvatureTooHigh);
  EXPECT_NEAR(v.curvature_limit, 37.5, 1e-9);
}

TEST(Validation, BadInput) {
  const Patchd p = disk_patch();
  const std::vector<Vec3d> none;
  EXPECT_EQ(validate_patch(p, Span<const Vec3d>(none), ValidationOptions{}).verdict, PatchVerdict::kNoPoints);
  const std::vector<Vec3d> nan(10, Vec3d(std::nan(""), 0, 1));
  EXPECT_EQ(validate_patch(p, Span<const Vec3d>(nan), ValidationOptions{}).verdict, PatchVerdict::kNoPoints);
  ValidationOptions bad;
  bad.min_coverage = 2;
  const auto v = validate_patch(p, Span<const Vec3d>(nan), bad);
  EXPECT_EQ(v.verdict, PatchVerdict::kInvalidOptions);
  EXPECT_NE(v.describe(bad).find("min_coverage"), std::string::npos);
  ValidationOptions sparse;
  sparse.coverage_min_expected = -1;
  std::string why;
  EXPECT_FALSE(sparse.validate(&why));
  EXPECT_NE(why.find("coverage_min_expected = -1"), std::string::npos) << why;
  EXPECT_NE(why.find("in [0, 1000]"), std::string::npos) << why;
}

// fit_fuzz (crash_coverage_cells_beyond_int): an ellipse 1e26 times longer
// than wide asked for more grid cells than an int holds; the cast was
// undefined behaviour (UBSan). The cell counts are clamped before it.
TEST(Coverage, ExtremelyElongatedBoundsUseTheMaximumGrid) {
  const Patchd p(Surface<double>::plane(), Bound<double>::ellipse(1e13, 1e-13), RigidTransformd{Mat3d::Identity(), Vec3d(0, 0, 1)});
  std::vector<Vec3d> pts;
  for (int i = 0; i < 50; ++i) pts.emplace_back(1e11 * (i - 25), 0.0, 1.0);
  const ValidationOptions o;
  const CoverageSummary<double> c = bound_coverage(p, Span<const Vec3d>(pts), o);
  EXPECT_EQ(c.points_inside, 50);
  EXPECT_GE(c.cells, 1);
  EXPECT_LE(c.cells, o.coverage_max_cells);  // one row of at most the maximum number of cells
  EXPECT_TRUE(c.coverage >= 0.0 && c.coverage <= 1.0) << c.coverage;
}

}  // namespace
}  // namespace cpatch
