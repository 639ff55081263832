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
  ResidualSummary<S> out;
  S sum = S(0);
  for (const auto& q : points) {
    if (!q.allFinite()) continue;
    const S d = closest_point(patch.surface(), patch.to_local(q.template cast<S>())).distance;
    sum += d * d;
    out.max = std::max(out.max, d);
    ++out.points;
  }
  out.rms = out.points > 0 ? std::sqrt(sum / S(out.points)) : std::numeric_limits<S>::quiet_NaN();
  return out;
}

}  // namespace cpatch
