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

#include "cpatch/fit/lane_ops.hpp"
#include "cpatch/fit/plane_fit.hpp"
#include "cpatch/fit/residual_evaluation.hpp"
#include "cpatch/fit/simd_level.hpp"
#include "cpatch/fit/small_cholesky.hpp"
#include "cpatch/fit/surface_model.hpp"

namespace cpatch {

namespace detail {

/// The quadric's normal equations need only 21 weighted sums: A(r, c) =
/// sum w phi_r phi_c takes the 15 monomials x^p y^q of degree p + q <= 4
/// (sum w x^2 y^2 is both A(0, 2) and A(1, 1), and so on), b(r) = sum w z
/// phi_r six more. Sums [0, 15): monomial x^p y^q at d (d + 1) / 2 + q with
/// d = p + q (1; x, y; x^2, xy, y^2; ...); sums [15, 21): z phi_r in phi's
/// order.
constexpr int kQuadricSums = 21;
constexpr int quadric_monomial(int p, int q) { return (p + q) * (p + q + 1) / 2 + q; }

/// The 21 sums over the points in the plane frame, weights 1 / (n^T Sigma
/// n), on the lanes of `Ops` (lane_ops.hpp): one body for the baseline and
/// the dispatched levels.
template <typename Ops, typename S>
void quadric_sums_body(const PointSet<S>& set, const PlaneEstimate<S>& plane, S* sums) {
  static_assert(PointSet<S>::kLanes % Ops::kLanes == 0, "padding must cover whole blocks");
  using V = typename Ops::V;
  constexpr int L = Ops::kLanes;
  const Mat3<S>& F = plane.frame;
  const S f00 = F(0, 0), f01 = F(0, 1), f02 = F(0, 2), f10 = F(1, 0), f11 = F(1, 1), f12 = F(1, 2);
  const S f20 = F(2, 0), f21 = F(2, 1), f22 = F(2, 2);
  const Vec3<S> n = plane.normal();
  const S nxx = n.x() * n.x(), nyy = n.y() * n.y(), nzz = n.z() * n.z();
  const S nxy2 = S(2) * n.x() * n.y(), nxz2 = S(2) * n.x() * n.z(), nyz2 = S(2) * n.y() * n.z();
  V acc[kQuadricSums];
  for (V& a : acc) Ops::zero(a);
  for (int i = 0; i < set.padded_size(); i += L) {
    const PointBlock<Ops, S> p(set, i);
    const V x = f00 * p.x + f10 * p.y + f20 * p.z;
    const V y = f01 * p.x + f11 * p.y + f21 * p.z;
    const V z = f02 * p.x + f12 * p.y + f22 * p.z;
    const V var = nxx * p.sxx + nyy * p.syy + nzz * p.szz + nxy2 * p.sxy + nxz2 * p.sxz + nyz2 * p.syz;
    const V w = p.valid / var;  // 0 on padding (identity covariance there)
    const V wx = w * x, wy = w * y;
    const V wxx = wx * x, wxy = wx * y, wyy = wy * y;
    const V wxxx = wxx * x, wxxy = wxx * y, wxyy = wxy * y, wyyy = wyy * y;
    acc[0] += w;
    acc[1] += wx;
    acc[2] += wy;
    acc[3] += wxx;
    acc[4] += wxy;
    acc[5] += wyy;
    acc[6] += wxxx;
    acc[7] += wxxy;
    acc[8] += wxyy;
    acc[9] += wyyy;
    acc[10] += wxxx * x;
    acc[11] += wxxx * y;
    acc[12] += wxxy * y;
    acc[13] += wxyy * y;
    acc[14] += wyyy * y;
    acc[15] += wxx * z;  // z phi in phi's order (x^2, xy, y^2, x, y, 1)
    acc[16] += wxy * z;
    acc[17] += wyy * z;
    acc[18] += wx * z;
    acc[19] += wy * z;
    acc[20] += w * z;
  }
  for (int k = 0; k < kQuadricSums; ++k) sums[k] = Ops::sum(acc[k]);
}

#if CPATCH_WIDE_KERNELS
template <typename S>
__attribute__((target("avx512f"), flatten)) void quadric_sums_avx512(const PointSet<S>& set,
                                                                    const PlaneEstimate<S>& plane, S* sums) {
  quadric_sums_body<WideLaneOps<S, 64 / static_cast<int>(sizeof(S))>>(set, plane, sums);
}
template <typename S>
__attribute__((target("avx2,fma"), flatten)) void quadric_sums_avx2(const PointSet<S>& set,
                                                                  const PlaneEstimate<S>& plane, S* sums) {
  quadric_sums_body<WideLaneOps<S, 32 / static_cast<int>(sizeof(S))>>(set, plane, sums);
}
#endif

}  // namespace detail

/// Weighted normal equations of the height-field quadric in the plane frame,
/// phi = (x^2, xy, y^2, x, y, 1), weights 1 / (n^T Sigma n). The sums run
/// on the instruction set `level` (simd_level.hpp); levels differ in the
/// last bits only.
template <typename S>
void accumulate_quadric_normal_equations(const PointSet<S>& set, const PlaneEstimate<S>& plane,
                                         Eigen::Matrix<S, 6, 6>& A, Eigen::Matrix<S, 6, 1>& b,
                                         SimdLevel level = simd_level()) {
  S sums[detail::kQuadricSums];
  bool wide = false;
#if CPATCH_WIDE_KERNELS
  wide = level != SimdLevel::kBaseline;
  if (level == SimdLevel::kAvx512) detail::quadric_sums_avx512(set, plane, sums);
  if (level == SimdLevel::kAvx2) detail::quadric_sums_avx2(set, plane, sums);
#else
  (void)level;
#endif
  if (!wide) detail::quadric_sums_body<detail::BaselineLaneOps<S>>(set, plane, sums);
  // phi_r = x^px[r] y^py[r]
  constexpr int px[6] = {2, 1, 0, 1, 0, 0}, py[6] = {0, 1, 2, 0, 1, 0};
  for (int r = 0; r < 6; ++r) {
    b[r] = sums[15 + r];
    for (int c = 0; c < 6; ++c) A(r, c) = sums[detail::quadric_monomial(px[r] + px[c], py[r] + py[c])];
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
/// if the quadric system is singular. `level`: the instruction set of the
/// quadric's sums.
template <typename S>
ModelState<S> quadric_initial_state(const PointSet<S>& set, const PlaneEstimate<S>& plane,
                                    const SurfaceModel<S>& model, SimdLevel level = simd_level()) {
  ModelState<S> state;
  state.rotation = plane.frame;
  state.apex.setZero();
  if (model.type == SurfaceType::kPlane) return state;

  Eigen::Matrix<S, 6, 6> A;
  Eigen::Matrix<S, 6, 1> b;
  accumulate_quadric_normal_equations(set, plane, A, b, level);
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
