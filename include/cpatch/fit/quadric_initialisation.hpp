#pragma once
/// \file
/// A closed-form starting point for the paraboloid: a weighted linear least
/// squares fit of the height field z = a x^2 + b xy + c y^2 + d x + e y + h
/// in the plane frame. Its Hessian gives the principal curvatures and
/// directions, its slope at the normal line the tilt, and h the apex offset,
/// each to first order in the tilt. Starting there, Levenberg-Marquardt
/// needs two or three iterations instead of the references' ten or more from
/// k = 0 (and never starts on the k = 0 saddle where rotation about the
/// normal is undetermined).

#include <cmath>

#include "cpatch/fit/plane_fit.hpp"
#include "cpatch/fit/residual_evaluation.hpp"
#include "cpatch/fit/small_cholesky.hpp"
#include "cpatch/fit/surface_model.hpp"

namespace cpatch {

/// Weighted normal equations of the height-field quadric in the plane frame,
/// phi = (x^2, xy, y^2, x, y, 1), weights 1 / (n^T Sigma n). Vectorised over
/// blocks of points like the residual kernel.
template <typename S>
void accumulate_quadric_normal_equations(const PointSet<S>& set, const PlaneEstimate<S>& plane,
                                         Eigen::Matrix<S, 6, 6>& A, Eigen::Matrix<S, 6, 1>& b) {
  constexpr int L = detail::simd_lanes<S>();
  using V = Eigen::Array<S, L, 1>;
  const Mat3<S>& F = plane.frame;
  const Vec3<S> n = plane.normal();
  V acc[21], accb[6];
  for (auto& a : acc) a.setZero();
  for (auto& a : accb) a.setZero();
  for (int i = 0; i < set.padded_size(); i += L) {
    const V x0 = V::Map(set.x.data() + i), y0 = V::Map(set.y.data() + i), z0 = V::Map(set.z.data() + i);
    const V x = F(0, 0) * x0 + F(1, 0) * y0 + F(2, 0) * z0;
    const V y = F(0, 1) * x0 + F(1, 1) * y0 + F(2, 1) * z0;
    const V z = F(0, 2) * x0 + F(1, 2) * y0 + F(2, 2) * z0;
    const V var = n.x() * n.x() * V::Map(set.sxx.data() + i) + n.y() * n.y() * V::Map(set.syy.data() + i) +
                  n.z() * n.z() * V::Map(set.szz.data() + i) +
                  S(2) * (n.x() * n.y() * V::Map(set.sxy.data() + i) + n.x() * n.z() * V::Map(set.sxz.data() + i) +
                          n.y() * n.z() * V::Map(set.syz.data() + i));
    const V w = V::Map(set.valid.data() + i) / var;
    const V phi[6] = {x * x, x * y, y * y, x, y, V::Ones()};
    int k = 0;
    for (int r = 0; r < 6; ++r) {
      const V wr = w * phi[r];
      accb[r] += wr * z;
      for (int c = r; c < 6; ++c) acc[k++] += wr * phi[c];
    }
  }
  int k = 0;
  for (int r = 0; r < 6; ++r) {
    b[r] = accb[r].sum();
    for (int c = r; c < 6; ++c) A(r, c) = A(c, r) = acc[k++].sum();
  }
}

/// The eigen-decomposition of a height field's Hessian [[hxx, hxy], [hxy, hyy]]
/// in closed form: curvatures ordered |kx| <= |ky| (ties keep kx the
/// smaller), and the unit direction of kx, its sign chosen so that its first
/// nonzero coordinate is positive (a deterministic choice of the frame's
/// half-turn gauge).
template <typename S>
struct PrincipalCurvatures {
  S kx = S(0), ky = S(0);
  Vec2<S> x_direction = Vec2<S>::UnitX();
};

template <typename S>
PrincipalCurvatures<S> principal_curvatures(S hxx, S hxy, S hyy) {
  const S mean = S(0.5) * (hxx + hyy), half_diff = S(0.5) * (hxx - hyy);
  const S radius = std::sqrt(half_diff * half_diff + hxy * hxy);  // std::hypot costs more than the rest
  const S lower = mean - radius, upper = mean + radius;
  // The upper eigenvalue's vector, from whichever row of H - upper I has
  // no cancellation; the lower one's is perpendicular to it.
  Vec2<S> v_upper = half_diff >= S(0) ? Vec2<S>(half_diff + radius, hxy) : Vec2<S>(hxy, radius - half_diff);
  const S norm = v_upper.norm();
  // Umbilic or flat (radius 0): any direction is principal; the fallback
  // makes the lower curvature's direction the start frame's x.
  v_upper = norm > S(0) && std::isfinite(norm) ? Vec2<S>(v_upper / norm) : Vec2<S>(Vec2<S>::UnitY());
  PrincipalCurvatures<S> pc;
  if (std::abs(lower) <= std::abs(upper)) {
    pc.kx = lower;
    pc.ky = upper;
    pc.x_direction = Vec2<S>(-v_upper.y(), v_upper.x());
  } else {
    pc.kx = upper;
    pc.ky = lower;
    pc.x_direction = v_upper;
  }
  if (pc.x_direction.x() < S(0) || (pc.x_direction.x() == S(0) && pc.x_direction.y() < S(0))) {
    pc.x_direction = -pc.x_direction;
  }
  return pc;
}

/// The initial state for `model`: the plane's frame turned to the principal
/// directions and tilted to the slope at the normal line, the apex at height
/// h on that line, curvatures projected onto the model's map. `set` must be
/// centred on the plane's centroid. Falls back to the plane itself (k = 0)
/// if the quadric system is singular.
template <typename S>
ModelState<S> quadric_initial_state(const PointSet<S>& set, const PlaneEstimate<S>& plane,
                                    const SurfaceModel<S>& model) {
  ModelState<S> state;
  state.rotation = plane.frame;
  state.apex.setZero();
  if (model.type == SurfaceType::kPlane) return state;

  Eigen::Matrix<S, 6, 6> A;
  Eigen::Matrix<S, 6, 1> b;
  accumulate_quadric_normal_equations(set, plane, A, b);
  detail::SmallCholesky<S, 6> chol;
  if (!chol.compute(A)) return state;
  Eigen::Matrix<S, 6, 1> q = b;
  chol.solve_in_place(q);
  if (!q.allFinite()) return state;

  // Principal curvatures and directions from the Hessian [[2a, b], [b, 2c]],
  // canonical |kx| <= |ky|.
  const PrincipalCurvatures<S> pc = principal_curvatures(S(2) * q[0], q[1], S(2) * q[2]);
  const Vec2<S> k(pc.kx, pc.ky);
  // Frame: tilted normal from the slope (d, e) at the line, x along the first principal direction.
  const Mat3<S>& F = plane.frame;
  const Vec3<S> nrm = plane.normal();
  const Vec3<S> z_new = F * Vec3<S>(-q[3], -q[4], S(1)).normalized();
  Vec3<S> x_new = F * Vec3<S>(pc.x_direction.x(), pc.x_direction.y(), S(0));
  x_new = (x_new - x_new.dot(z_new) * z_new).normalized();
  state.rotation.col(0) = x_new;
  state.rotation.col(1) = z_new.cross(x_new);
  state.rotation.col(2) = z_new;
  state.apex = q[5] * nrm;

  // Project (kx, ky) onto the model's curvature parameters by least squares
  // on the x and y rows: kz does not show in the apex curvature.
  const Eigen::Matrix<S, 3, 2>& M = model.curvature_map;
  Vec2<S> ab = Vec2<S>::Zero();
  for (int j = 0; j < 2; ++j) {
    const S norm2 = M.col(j).template head<2>().squaredNorm();
    if (norm2 > S(0)) ab[j] = M.col(j).template head<2>().dot(k) / norm2;
  }
  state.k = M * ab;
  return state;
}

}  // namespace cpatch
