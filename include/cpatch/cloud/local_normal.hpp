#pragma once
/// \file
/// Surface normal of an organized cloud at a grid point: PCA of its r-ball
/// neighbourhood (neighbourhood.hpp), oriented toward the sensor.

#include <cstddef>

#include "cpatch/cloud/neighbourhood.hpp"
#include "cpatch/cloud/organized_view.hpp"
#include "cpatch/cloud/point_moments.hpp"

namespace cpatch {

struct LocalNormal {
  Vec3f normal = Vec3f::UnitZ();  ///< unit, toward the sensor (n . p < 0)
  float curvature = 0;            ///< surface variation lambda0 / (lambda0 + lambda1 + lambda2)
  std::size_t neighbours = 0;     ///< points in the r-ball
};

/// The normal at grid point `index` from its r-ball of `radius` [m]; false
/// (and `out` untouched) when the query fails or the ball holds fewer than
/// `min_neighbours` points. `scratch` is reused across calls.
inline bool local_normal(const OrganizedView& view, std::size_t index, float radius, std::size_t min_neighbours,
                         Neighbourhood* scratch, LocalNormal* out) {
  if (radius_neighbourhood(view, index, radius, scratch) != NeighbourhoodStatus::kOk) return false;
  if (scratch->size() < std::max<std::size_t>(min_neighbours, 3)) return false;
  PointMoments m;
  for (const Vec3f& p : scratch->points()) m.add(p);
  const PrincipalAxes pa = principal_axes(m);
  Vec3d n = pa.normal();
  if (n.dot(Vec3f(view.point(index)).cast<double>()) > 0) n = -n;
  out->normal = n.cast<float>();
  out->curvature = float(pa.curvature());
  out->neighbours = scratch->size();
  return true;
}

}  // namespace cpatch
