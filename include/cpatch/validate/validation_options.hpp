#pragma once
/// \file
/// Thresholds of patch validation (the paper's Step 9; patch_algorithms.md
/// section 3), with `validate()` naming the bad field.

#include <cmath>
#include <string>

namespace cpatch {

struct ValidationOptions {
  /// Reject when the RMS Euclidean distance of the points to the surface is
  /// above this [m]. The references use 0.2 x the neighbourhood radius
  /// (1 cm for a 5 cm ball).
  double max_residual = 0.01;
  /// Reject when less than this fraction of the bound's area is covered by
  /// cells holding enough points, in [0, 1] (reference 0.75).
  double min_coverage = 0.75;
  /// Reject when a principal curvature exceeds this over the neighbourhood
  /// radius (|k| <= 1.5 / r in the references): a patch bent more tightly
  /// than its own size is noise, not surface.
  double max_curvature_factor = 1.5;
  /// Radius of the neighbourhood the patch was fitted to [m]; 0 takes the
  /// bound's circumradius.
  double neighbourhood_radius = 0.0;

  /// Coverage cells are squares of this fraction of the bound's equivalent
  /// radius (the references: about half the patch radius), in (0, 1].
  double coverage_cell_fraction = 0.5;
  /// A cell is covered when it holds at least this fraction of the points
  /// it should hold if they were spread uniformly over the bound, in (0, 1].
  double coverage_min_fill = 0.5;
  /// Upper limit of cells along each side of the grid (1..32).
  int coverage_max_cells = 16;
  /// Sparse neighbourhoods (few points, e.g. far from the sensor) merge the
  /// cells in m x m blocks until a full block expects at least this many
  /// points, in [0, 1000] (0: never merge). Below that an empty cell is
  /// chance, not a hole: a uniform spread leaves a cell expecting 3 points
  /// empty with probability e^-3 = 5 %, one expecting 1 point with 37 %.
  double coverage_min_expected = 3.0;

  bool validate(std::string* why = nullptr) const {
    auto fail = [&](const char* field, double value, const char* expected) {
      if (why) *why = std::string("ValidationOptions.") + field + " = " + std::to_string(value) + ", expected " + expected;
      return false;
    };
    if (!(max_residual > 0)) return fail("max_residual", max_residual, "> 0");
    if (!(min_coverage >= 0 && min_coverage <= 1)) return fail("min_coverage", min_coverage, "in [0, 1]");
    if (!(max_curvature_factor > 0)) return fail("max_curvature_factor", max_curvature_factor, "> 0");
    if (!(neighbourhood_radius >= 0 && std::isfinite(neighbourhood_radius)))
      return fail("neighbourhood_radius", neighbourhood_radius, ">= 0 (0 = from the bound)");
    if (!(coverage_cell_fraction > 0 && coverage_cell_fraction <= 1))
      return fail("coverage_cell_fraction", coverage_cell_fraction, "in (0, 1]");
    if (!(coverage_min_fill > 0 && coverage_min_fill <= 1))
      return fail("coverage_min_fill", coverage_min_fill, "in (0, 1]");
    if (coverage_max_cells < 1 || coverage_max_cells > 32)
      return fail("coverage_max_cells", coverage_max_cells, "in [1, 32]");
    if (!(coverage_min_expected >= 0 && coverage_min_expected <= 1000))
      return fail("coverage_min_expected", coverage_min_expected, "in [0, 1000]");
    return true;
  }
};

}  // namespace cpatch
