#pragma once
/// \file
/// The geometric residual option (ResidualKind::kGeometric): each point's
/// exact signed Euclidean distance to the surface (core/closest_point.hpp),
/// divided by the point's standard deviation along the surface normal at its
/// foot point. More faithful than the algebraic residual far from the apex,
/// at the price of one closest-point solve per point and evaluation.
///
/// Jacobian, with p the foot point, n its unit normal (toward +z), d = n . (q_l - p):
///
///     dd/dq_l = n,   dd/dK_ii = -p_i^2 / |grad F(p)|,
///
/// chained through the rotation increment and the apex like the algebraic
/// residual. The weight 1/sigma_n is re-evaluated at every evaluation but its
/// derivative is left out: it changes only with the slowly turning normal,
/// and including it would need the derivative of the foot point. So this
/// option minimises sum (d / sigma_n)^2 with an approximate Gauss-Newton
/// matrix; the minimum is the same, convergence a little slower.

#include <cmath>

#include "cpatch/core/closest_point.hpp"
#include "cpatch/fit/point_set.hpp"
#include "cpatch/fit/residual_evaluation.hpp"
#include "cpatch/fit/surface_model.hpp"

namespace cpatch {

namespace detail {

/// A Surface for the state's curvatures (the state may not satisfy the
/// type's invariants mid-solve, e.g. a general paraboloid through zero).
/// Returns true when x and y had to be exchanged to express it.
template <typename S>
bool surface_for_state(SurfaceType type, const Vec3<S>& k, Surface<S>& out) {
  if (!is_paraboloid(type)) {
    const S c = k.y();
    out = c == S(0) ? Surface<S>::plane()
          : type == SurfaceType::kSphere ? Surface<S>::sphere(c) : Surface<S>::circular_cylinder(c);
    return false;
  }
  if (k.y() == S(0) && k.x() != S(0)) {
    out = Surface<S>::cylindric_paraboloid(k.x());
    return true;
  }
  out = Surface<S>::paraboloid(k.x(), k.y());
  return false;
}

}  // namespace detail

/// Cost, J^T J and J^T r of the geometric residual at `state` (see
/// evaluate_algebraic for the parameters).
template <typename S, int P>
bool evaluate_geometric(const PointSet<S>& set, const SurfaceModel<S>& model, const ModelState<S>& state,
                        const Vec3<S>& n0, RobustLoss loss, S loss_scale, NormalEquations<S, P>& ne,
                        Eigen::Matrix<S, Eigen::Dynamic, 8>* jacobian_out = nullptr) {
  const Mat3<S>& R = state.rotation;
  Surface<S> surface;
  const bool swapped = detail::surface_for_state(model.type, state.k, surface);
  const Vec3<S> m = R.transpose() * n0;
  ne.jtj.setZero();
  ne.jtr.setZero();
  ne.cost = S(0);
  if (jacobian_out && jacobian_out->rows() < set.padded_size()) jacobian_out->resize(set.padded_size(), 8);
  for (int i = 0; i < set.size; ++i) {
    Vec3<S> ql = R.transpose() * (set.point(i) - state.apex);
    if (swapped) std::swap(ql.x(), ql.y());
    const ClosestPoint<S> cp = closest_point(surface, ql);
    Vec3<S> p = cp.point;
    Vec3<S> grad = surface.gradient(p);
    if (swapped) {
      std::swap(ql.x(), ql.y());
      std::swap(p.x(), p.y());
      std::swap(grad.x(), grad.y());
    }
    const S gnorm = grad.norm();
    const Vec3<S> n = -grad / gnorm;  // unit normal toward +z at the foot
    const S d = n.dot(ql - p);
    const Vec3<S> ns = R * n;
    S inv = S(1) / std::sqrt(ns.dot(set.covariance(i) * ns));
    S r = d * inv;
    S rho = r * r;
    if (loss != RobustLoss::kNone) {
      const S s = r * r, c2 = loss_scale * loss_scale;
      S w;
      if (loss == RobustLoss::kHuber) {
        rho = s <= c2 ? s : S(2) * loss_scale * std::sqrt(s) - c2;
        w = s <= c2 ? S(1) : std::sqrt(loss_scale / std::max(std::sqrt(s), std::numeric_limits<S>::min()));
      } else {
        rho = c2 * std::log1p(s / c2);
        w = S(1) / std::sqrt(S(1) + s / c2);
      }
      r *= w;
      inv *= w;
    }
    ne.cost += rho;
    Eigen::Matrix<S, P, 1> J;
    const Vec3<S> dk(-p.x() * p.x() / gnorm, -p.y() * p.y() / gnorm, -p.z() * p.z() / gnorm);
    J.template head<2>() = model.curvature_map.transpose() * dk;
    J.template segment<3>(2) = n.cross(ql);
    if constexpr (P == 6) {
      J[5] = -n.dot(m);
    } else {
      J.template tail<3>() = -n;
    }
    J *= inv;
    ne.jtj.template selfadjointView<Eigen::Upper>().rankUpdate(J);
    ne.jtr += J * r;
    if (jacobian_out) jacobian_out->row(i).template head<P>() = J.transpose();
  }
  ne.jtj = ne.jtj.template selfadjointView<Eigen::Upper>();
  return std::isfinite(ne.cost) && ne.jtj.allFinite() && ne.jtr.allFinite();
}

}  // namespace cpatch
