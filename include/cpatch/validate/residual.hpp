#pragma once
/// \file
/// The fit residual of validation: the RMS Euclidean distance from each
/// point to the closest point of the (unbounded) patch surface, exact (see
/// core/closest_point.hpp), not the algebraic or vertical approximation.

#include <algorithm>
#include <cmath>
#include <limits>

#include "cpatch/core/closest_point.hpp"
#include "cpatch/core/patch.hpp"
#include "cpatch/core/span.hpp"

namespace cpatch {

template <typename S>
struct ResidualSummary {
  S rms = S(0);      ///< RMS distance [m]; NaN when no point is finite
  S max = S(0);      ///< largest distance [m]
  int points = 0;    ///< finite points measured
};

/// RMS and maximum distance of the finite `points` (sensor frame) to the
/// patch surface. P is the points' scalar.
template <typename S, typename P>
ResidualSummary<S> surface_residual(const Patch<S>& patch, Span<const Vec3<P>> points) {
  // Chunks of local points on the stack feed the lockstep batch solver.
  constexpr int kChunk = 16;
  Vec3<S> local[kChunk];
  ClosestPoint<S> foot[kChunk];
  ResidualSummary<S> out;
  S sum = S(0);
  std::size_t i = 0;
  while (i < points.size()) {
    int m = 0;
    for (; i < points.size() && m < kChunk; ++i) {
      if (points[i].allFinite()) local[m++] = patch.to_local(points[i].template cast<S>());
    }
    closest_points(patch.surface(), local, static_cast<std::size_t>(m), foot);
    for (int j = 0; j < m; ++j) {
      sum += foot[j].distance * foot[j].distance;
      out.max = std::max(out.max, foot[j].distance);
    }
    out.points += m;
  }
  out.rms = out.points > 0 ? std::sqrt(sum / S(out.points)) : std::numeric_limits<S>::quiet_NaN();
  return out;
}

}  // namespace cpatch
