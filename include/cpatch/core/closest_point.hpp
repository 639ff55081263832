#pragma once
/// \file
/// Exact closest point and (signed) distance from a point to a patch surface.
///
/// Every surface is the zero set of F(p) = kx x^2 + ky y^2 + kz z^2 - 2 z
/// (surface.hpp), written with K = diag(kx, ky, kz). The closest point p to a
/// query q minimises |p - q|^2 / 2 subject to F(p) = 0. Lagrange
/// stationarity with multiplier mu (scaled so that the gradient enters as
/// grad F / 2 = K p - e_z) gives
///
///     (I + mu K) p = q + mu e_z,   p_i(mu) = q_i / (1 + mu k_i)   (i = x, y),
///                                  p_z(mu) = (q_z + mu) / (1 + mu kz),
///
/// and mu must solve phi(mu) = F(p(mu)) = 0 (a quintic for the paraboloids,
/// paper section on validation). With a single quadratic constraint the
/// S-lemma says the global minimiser has I + mu K positive semidefinite, so
/// mu lies in the closure of J = {mu : 1 + mu k_i > 0 for every i}. On J,
///
///     phi'(mu) = -2 g^T (I + mu K)^-1 g < 0,   g = K p - e_z,
///
/// so phi has at most one root there. Two facts bound the search:
///   - phi(0) = F(q), so mu* has the sign of F(q);
///   - q - p = mu g and, for the paraboloids (kz = 0), |g| >= 1, so
///     |mu*| <= |q - p*| <= the vertical distance |F(q)| / 2.
/// If the end e of J on that side lies inside this bound, the term of the
/// coordinate j whose curvature defines e has a pole there, unless q_j = 0:
/// then phi stays finite at e and, when it has not changed sign, mu* = e and
/// p_j is free, fixed only by F(p) = 0 (a circle or a pair of closest points:
/// the query is on a symmetry axis, farther out than the centre of
/// curvature). The reference implementations miss this case and return the
/// apex or a non-converged root.
///
/// Solvers, by surface type:
///   - plane: p = (q_x, q_y, 0);
///   - sphere and circular cylinder: the radial projection through the
///     centre (axis), with n - R computed as F(q) / (k (n + R)) to avoid
///     cancellation; a query at the centre (on the axis) gets the apex (the
///     point of that circle below the apex), at distance R;
///   - paraboloids (kz = 0): a bracketed Newton iteration with a bisection
///     fallback, bracket [0, F(q)/2] cut at the pole, warm start
///     mu0 = F(q) / (2 |K q - e_z|^2) (the first-order step). The unknown is
///       * mu itself when no pole lies within twice the bound (then
///         1 + mu k_j >= 1/2 and p(mu) keeps full precision): the common
///         case, 2-4 evaluations for a query near the apex;
///       * u = |p_j| when a pole lies near and q_j != 0: with
///         1 + mu k_j = |q_j| / u the equation G(u) = |k_j| u^2 -
///         s rest(mu(u)) = 0 (rest = phi without the j term, s = sign F(q))
///         is increasing and regular, keeps 1 + mu k_j to full relative
///         precision and is continuous as q_j -> 0;
///       * none for q_j = 0 when rest has not changed sign at the pole (the
///         symmetry-axis case above): mu* = e, p_j = sqrt(s rest(e) / |k_j|).
///     Circular paraboloids are first reduced to the (radius, z) half-plane.
///     Queries far from the apex (|q| ~ 100 / |k|) take about 10
///     evaluations; every solve stops after kClosestPointMaxIterations.
///
/// All functions are deterministic, allocate nothing, never throw and are
/// thread-safe (pure functions of their arguments).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "cpatch/core/surface.hpp"
#include "cpatch/core/types.hpp"

namespace cpatch {

/// The closest point on a surface to a query point, both in the patch's
/// local frame.
template <typename S>
struct ClosestPoint {
  Vec3<S> point;  ///< on the surface, local frame [m]
  S distance;     ///< |q - point| >= 0 [m]
};

/// Upper bound on the function evaluations of one paraboloid solve (the
/// tests see at most about 20).
constexpr int kClosestPointMaxIterations = 100;

namespace detail {

/// Which solver produced a closest point (diagnostics for tests and benchmarks).
enum class ClosestPointMethod : std::uint8_t {
  kNonFinite,    ///< the query had a NaN or Inf coordinate; the result is NaN
  kOnSurface,    ///< F(q) == 0: the query itself
  kPlane,        ///< orthogonal projection onto z = 0
  kRadial,       ///< sphere / circular cylinder, projection through the centre or axis
  kCentre,       ///< query at the sphere's centre or on the cylinder's axis
  kNewtonMu,     ///< Newton in the multiplier mu
  kNewtonAxial,  ///< Newton in u = |p_j|, a pole of coordinate j near the bracket
  kAxisExact,    ///< query exactly on a symmetry axis beyond the centre of curvature
};

/// A closest point with the solver's diagnostics.
template <typename S>
struct ClosestPointSolve {
  Vec3<S> point;
  S distance;
  int iterations;  ///< function evaluations of the Newton iteration (0 for closed forms)
  ClosestPointMethod method;
};

template <typename S>
bool strictly_between(S x, S a, S b) {
  return (x - a) * (x - b) < S(0);  // false for NaN
}

/// The point that splits a bracket: the geometric mean when both ends have
/// one sign and differ by more than a factor 8 (far queries put the root
/// orders of magnitude from one end), else the midpoint.
template <typename S>
S bisection_point(S a, S b) {
  const S lo = std::min(std::abs(a), std::abs(b)), hi = std::max(std::abs(a), std::abs(b));
  if (a * b > S(0) && hi > S(8) * lo) return std::copysign(std::sqrt(lo) * std::sqrt(hi), a);
  return a + (b - a) / S(2);
}

/// Root of a scalar function on a bracket: f(a) >= 0 >= f(b) (a, b in any
/// order, f need not be evaluable at an end it does not start from).
/// Newton from x (in [a, b], else the midpoint), replaced by bisection_point() when
/// the step leaves the bracket or does not halve the step before last
/// (Numerical Recipes' rtsafe rule). Stops when |f| <= f_tol (the rounding
/// floor of f at x), when the step is below 4 eps |x| + abs_tol, or after
/// kClosestPointMaxIterations evaluations. `eval(x, f, df, f_tol)` sets
/// f(x), f'(x) and f_tol.
template <typename S, typename Eval>
S bracketed_newton(const Eval& eval, S a, S b, S x, S abs_tol, int& iterations) {
  constexpr S kRelTol = S(4) * std::numeric_limits<S>::epsilon();
  S step_prev = std::abs(b - a), step_prev2 = step_prev;
  if (!((x - a) * (x - b) <= S(0))) x = a + (b - a) / S(2);
  for (int it = 1; it <= kClosestPointMaxIterations; ++it) {
    iterations = it;
    S f, df, f_tol;
    eval(x, f, df, f_tol);
    if (std::abs(f) <= f_tol) return x;
    (f > S(0) ? a : b) = x;
    const S tol = kRelTol * std::abs(x) + abs_tol;
    S x_new = x - f / df;
    // Converged Newton steps may round onto x itself: test them first.
    if (std::abs(x_new - x) <= tol) return x_new;
    if (!strictly_between(x_new, a, b) || std::abs(x_new - x) > step_prev2 / S(2)) {
      x_new = bisection_point(a, b);
      if (std::abs(b - a) <= S(2) * tol) return x_new;
    }
    step_prev2 = step_prev;
    step_prev = std::abs(x_new - x);
    x = x_new;
  }
  return x;
}

/// q / t, with 0 for q == 0 even at t == 0 (a coordinate on its symmetry
/// plane stays there, also at the pole that coordinate defines).
template <typename S>
S zero_safe_div(S q, S t) {
  return q == S(0) ? S(0) : q / t;
}

/// The Lagrange system of a paraboloid z = (k0 x^2 + k1 y^2) / 2 (kz = 0)
/// for one query.
template <typename S>
struct ParaboloidLagrange {
  S k[2];
  S q[2];
  S qz;

  /// phi(mu) = F(p(mu)) and its derivative (two independent divisions; a
  /// shared 1 / (t0 t1) would turn the pole of one coordinate into NaN for
  /// the other).
  void phi(S mu, S& f, S& df) const {
    const S i0 = S(1) / (S(1) + mu * k[0]), i1 = S(1) / (S(1) + mu * k[1]);
    // A coordinate on its symmetry plane contributes nothing, also at its pole.
    const S p0 = q[0] == S(0) ? S(0) : q[0] * i0, p1 = q[1] == S(0) ? S(0) : q[1] * i1;
    const S g0 = k[0] * p0, g1 = k[1] * p1;
    const S w0 = q[0] == S(0) ? S(0) : g0 * g0 * i0, w1 = q[1] == S(0) ? S(0) : g1 * g1 * i1;
    f = g0 * p0 + g1 * p1 - S(2) * (qz + mu);
    df = S(-2) * (w0 + w1 + S(1));
  }
  /// phi without the term of coordinate j (the pole's coordinate), its
  /// derivative in mu, and the sum of the magnitudes of its terms (for the
  /// rounding floor); smooth at the pole of j.
  void rest(int j, S mu, S& f, S& df, S& magnitude) const {
    const int i = 1 - j;
    const S ti = S(1) + mu * k[i];
    const S pi = zero_safe_div(q[i], ti);
    const S gi = k[i] * pi;
    f = gi * pi - S(2) * (qz + mu);
    df = S(-2) * (zero_safe_div(gi * gi, ti) + S(1));
    magnitude = std::abs(gi * pi) + S(2) * (std::abs(qz) + std::abs(mu));
  }
  Vec3<S> point(S mu) const {
    return {zero_safe_div(q[0], S(1) + mu * k[0]), zero_safe_div(q[1], S(1) + mu * k[1]), qz + mu};
  }
  /// The point for 1 + mu k_j = t, with p_j = q_j / t exact near the pole.
  Vec3<S> point_from_t(int j, S t) const {
    const S mu = (t - S(1)) / k[j];
    Vec3<S> p;
    p[j] = zero_safe_div(q[j], t);
    p[1 - j] = zero_safe_div(q[1 - j], S(1) + mu * k[1 - j]);
    p.z() = qz + mu;
    return p;
  }
};

/// Unknown mu on phi, bracket [0, end] with phi(0) of sign s, phi(end) of
/// sign -s, phi finite on it. Used where 1 + mu k_j >= 1/2 on the bracket
/// (or q_j = 0), so that p(mu) keeps full precision.
template <typename S>
S solve_in_mu(const ParaboloidLagrange<S>& L, S s, S end, S mu0, int& iterations) {
  const auto eval = [&](S mu, S& f, S& df, S& f_tol) {
    L.phi(mu, f, df);
    f *= s;
    df *= s;
    f_tol = S(0);  // stop on the step: p_z = q_z + mu is no more precise than eps |q_z|
  };
  const S abs_tol = S(2) * std::numeric_limits<S>::epsilon() * std::abs(L.qz);
  return bracketed_newton(eval, S(0), end, mu0, abs_tol, iterations);
}

/// Unknown u = |p_j| > 0 for a pole e = -1/k_j of coordinate j (q_j != 0)
/// near the bracket: 1 + mu k_j = |q_j| / u keeps its relative precision as
/// the root nears the pole, and G(u) = |k_j| u^2 - s rest(mu(u)) = -s F(p)
/// increases from -|F(q)| at u = |q_j| to +inf, with its root below
/// sqrt(s rest(0) / |k_j|) (rest decreases along mu).
/// Warm start: rest linear in mu near e gives the model
/// |k_j| u^3 = A u + c (A = s rest(e), c = |rest'(e)| |q_j| / |k_j|), whose
/// root lies within a factor 2 of the value taken below; the first-order
/// mu0 is used instead when it leaves the pole far (1 + mu0 k_j >= 1/2).
template <typename S>
Vec3<S> solve_axial(const ParaboloidLagrange<S>& L, S s, int j, S mu0, int& iterations) {
  const S kj = L.k[j], akj = std::abs(kj), aqj = std::abs(L.q[j]);
  const int i = 1 - j;
  S rest_e, drest_e, unused;
  L.rest(j, S(-1) / kj, rest_e, drest_e, unused);
  const S A = s * rest_e, c = std::abs(drest_e) * aqj / akj;
  const S rest_0 = L.k[i] * L.q[i] * L.q[i] - S(2) * L.qz;
  const S u_lo = aqj;
  const S u_hi = std::max(u_lo, std::sqrt(std::max(s * rest_0, S(0)) / akj));
  const S cube = std::cbrt(c / akj);
  S u0 = A >= S(0) ? std::max(std::sqrt(A / akj), cube) : std::min(cube, c / -A);
  const S t0 = S(1) + mu0 * kj;
  if (t0 >= S(0.5)) u0 = aqj / t0;
  const auto eval = [&](S v, S& f, S& df, S& f_tol) {
    const S t = aqj / v;
    S r, dr, magnitude;
    L.rest(j, (t - S(1)) / kj, r, dr, magnitude);
    const S jterm = akj * v * v;
    f = s * r - jterm;                               // -G = s F(p): >= 0 at u_lo, <= 0 at u_hi
    df = -(S(2) * akj * v + s * dr * t / (v * kj));  // dmu/du = -t / (u k_j)
    // F(p) at the rounding floor: p is on the surface as far as S can tell
    // (u itself may still move, e.g. u ~ 1e-100 beside a distance ~ 0.05).
    f_tol = S(2) * std::numeric_limits<S>::epsilon() * (magnitude + jterm);
  };
  const S u0c = std::min(u_hi, std::max(u_lo, u0));
  const S u = u_hi > u_lo ? bracketed_newton(eval, u_lo, u_hi, u0c, S(0), iterations) : u_lo;
  return L.point_from_t(j, aqj / u);
}

/// Closest point on z = (k0 x^2 + k1 y^2) / 2 to a finite q, with k0 != k1
/// or k0 == 0 (circular paraboloids come reduced to (0, k)).
template <typename S>
ClosestPointSolve<S> solve_paraboloid(S k0, S k1, const Vec3<S>& q) {
  const ParaboloidLagrange<S> L{{k0, k1}, {q.x(), q.y()}, q.z()};
  const S F0 = k0 * q.x() * q.x() + k1 * q.y() * q.y() - S(2) * q.z();
  if (F0 == S(0)) return {q, S(0), 0, ClosestPointMethod::kOnSurface};
  const S s = F0 > S(0) ? S(1) : S(-1);
  const S bound = F0 / S(2);  // mu* lies between 0 and bound
  // The end of J on the side of mu*: the pole of the coordinate whose
  // curvature has the sign -s and the largest magnitude.
  int j = -1;
  for (int n = 0; n < 2; ++n) {
    if (s * L.k[n] < S(0) && (j < 0 || std::abs(L.k[n]) > std::abs(L.k[j]))) j = n;
  }
  const S g0 = k0 * q.x(), g1 = k1 * q.y();
  const S mu0 = F0 / (S(2) * (g0 * g0 + g1 * g1 + S(1)));  // first-order step, between 0 and bound
  int iterations = 0;
  const auto finish = [&](const Vec3<S>& p, ClosestPointMethod m) {
    return ClosestPointSolve<S>{p, (q - p).norm(), iterations, m};
  };
  // Common case: no pole within twice the bound, so 1 + mu k_j >= 1/2.
  if (j < 0 || std::abs(L.k[j] * bound) < S(0.5)) {
    return finish(L.point(solve_in_mu(L, s, bound, mu0, iterations)), ClosestPointMethod::kNewtonMu);
  }
  if (L.q[j] != S(0)) return finish(solve_axial(L, s, j, mu0, iterations), ClosestPointMethod::kNewtonAxial);
  // On the symmetry plane of j: phi = rest, finite up to the pole e.
  const S e = S(-1) / L.k[j];
  S rest_e, unused, unused2;
  L.rest(j, e, rest_e, unused, unused2);
  if (s * rest_e >= S(0)) {  // no root before e: mu* = e and p_j = +-sqrt(s rest(e) / |k_j|)
    Vec3<S> p = L.point(e);
    p[j] = std::sqrt(s * rest_e / std::abs(L.k[j]));
    return finish(p, ClosestPointMethod::kAxisExact);
  }
  const S end = std::abs(e) < std::abs(bound) ? e : bound;
  return finish(L.point(solve_in_mu(L, s, end, mu0, iterations)), ClosestPointMethod::kNewtonMu);
}

/// Circular paraboloid z = k (x^2 + y^2) / 2, solved in the (radius, z)
/// half-plane, where it is the cylindric paraboloid (0, k).
template <typename S>
ClosestPointSolve<S> solve_circular_paraboloid(S k, const Vec3<S>& q) {
  const S rho = std::sqrt(q.x() * q.x() + q.y() * q.y());
  ClosestPointSolve<S> r = solve_paraboloid(S(0), k, Vec3<S>(S(0), rho, q.z()));
  const S pr = r.point.y();
  if (rho > S(0)) {
    r.point = Vec3<S>(pr * (q.x() / rho), pr * (q.y() / rho), r.point.z());
  } else {
    r.point = Vec3<S>(pr, S(0), r.point.z());  // on the axis: any point of the circle
  }
  r.distance = (q - r.point).norm();
  return r;
}

/// Sphere (`dims` = 3) or cylinder with axis along x (`dims` = 2, the y and
/// z coordinates): centre (0, 0, 1/k), radius 1/|k|.
template <typename S>
ClosestPointSolve<S> solve_radial(S k, const Vec3<S>& q, bool sphere) {
  const S c = S(1) / k, R = std::abs(c);
  Vec3<S> v(sphere ? q.x() : S(0), q.y(), q.z() - c);
  const S n = v.norm();
  if (!(n >= std::numeric_limits<S>::min())) {  // the centre / the axis: the apex is one closest point
    return {Vec3<S>(sphere ? S(0) : q.x(), S(0), S(0)), R, 0, ClosestPointMethod::kCentre};
  }
  const S F = k * (v.x() * v.x() + q.y() * q.y() + q.z() * q.z()) - S(2) * q.z();  // F(q); v.x() = 0 on the cylinder
  const S dn = F / (k * (n + R));  // n - R without cancellation
  return {q - (dn / n) * v, std::abs(dn), 0, ClosestPointMethod::kRadial};
}

/// closest_point() with diagnostics.
template <typename S>
ClosestPointSolve<S> closest_point_solve(const Surface<S>& surface, const Vec3<S>& q) {
  if (!q.allFinite()) {
    const S nan = std::numeric_limits<S>::quiet_NaN();
    return {Vec3<S>::Constant(nan), nan, 0, ClosestPointMethod::kNonFinite};
  }
  const S kx = surface.kx(), ky = surface.ky();
  switch (surface.type()) {
    case SurfaceType::kPlane: return {Vec3<S>(q.x(), q.y(), S(0)), std::abs(q.z()), 0, ClosestPointMethod::kPlane};
    case SurfaceType::kSphere: return solve_radial(kx, q, true);
    case SurfaceType::kCircularCylinder: return solve_radial(ky, q, false);
    default: break;
  }
  if (kx == ky) return solve_circular_paraboloid(kx, q);  // also an elliptic paraboloid built with kx == ky
  return solve_paraboloid(kx, ky, q);
}

}  // namespace detail

/// Exact closest point on the (unbounded) surface to q_local.
///
/// Frames: q_local and the result are in the patch's local frame (use
/// Patch::to_local first for sensor-frame points). The bound is ignored.
/// The whole zero set of F counts: for a sphere or circular cylinder both
/// sides of it, for the paraboloids the graph over the whole plane.
///
/// Where the closest point is not unique (q on a symmetry axis beyond the
/// centre of curvature, or at a sphere's centre / on a cylinder's axis) one
/// of them is returned; the distance is exact either way.
///
/// Accuracy: the distance to within a few units of epsilon(S) times
/// (|q| + distance), the point on the surface to the same order.
/// Preconditions: none; a query with a NaN or Inf coordinate gives NaN.
/// Cost: closed form for planes, spheres and cylinders; 2-4 Newton steps for
/// paraboloids near the apex, at most kClosestPointMaxIterations.
template <typename S>
ClosestPoint<S> closest_point(const Surface<S>& surface, const Vec3<S>& q_local) {
  const detail::ClosestPointSolve<S> r = detail::closest_point_solve(surface, q_local);
  return {r.point, r.distance};
}

/// The distance of closest_point(), signed: > 0 on the +z side (where the
/// apex normal points: F(q) < 0), < 0 on the other, 0 on the surface.
/// For a sphere or cylinder with k > 0 the +z side is the inside.
/// NaN for a non-finite query.
template <typename S>
S signed_distance(const Surface<S>& surface, const Vec3<S>& q_local) {
  const S d = closest_point(surface, q_local).distance;
  return surface.implicit(q_local) > S(0) ? -d : d;
}

}  // namespace cpatch
