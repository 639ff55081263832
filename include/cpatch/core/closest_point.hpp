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
///   - paraboloids (kz = 0), the common case, max |k_i| |F(q)| / 2 < 1/2
///     (no pole within twice the bound, so 1 + mu k_i stays in (1/2, 3/2);
///     every point within a few mm of a patch near its apex): Halley's step
///     from mu = 0 (where phi, phi', phi'' are known without division), then
///     2 (double) or 1 (float) Halley steps, one more if not converged, in
///     straight-line code (detail::near_apex_lanes); closest_points() runs
///     four queries through it in lockstep;
///   - paraboloids otherwise, or when that did not converge: a bracketed
///     Newton or Halley iteration with a bisection fallback on the bracket
///     [0, F(q)/2] cut at the pole, warm-started the same way, in one of
///     three forms:
///       * unknown mu, with Halley steps (phi'' costs a few products), when
///         no pole lies within twice the bound (p(mu) keeps full precision);
///       * unknown u = |p_j| when a pole lies near and q_j != 0: with
///         1 + mu k_j = |q_j| / u the equation G(u) = |k_j| u^2 -
///         s rest(mu(u)) = 0 (rest = phi without the j term, s = sign F(q))
///         is increasing and regular, keeps 1 + mu k_j to full relative
///         precision and is continuous as q_j -> 0;
///       * none for q_j = 0 when rest has not changed sign at the pole (the
///         symmetry-axis case above): mu* = e, p_j = sqrt(s rest(e) / |k_j|).
///     Circular paraboloids are reduced to the (radius, z) half-plane first.
///     Queries far from the apex (|q| ~ 100 / |k|) take about 10
///     evaluations; every solve stops after kClosestPointMaxIterations.
///
/// Cost (closest_point_benchmark, 50 near-surface points of a 4 cm patch,
/// one 2-core EPYC VM under load): paraboloids 47 ns (double) / 27 ns
/// (float) per query with closest_point(), 23 / 16 ns with
/// closest_points(); spheres and cylinders 6-7 ns, planes 3 ns.
///
/// All functions are deterministic, allocate nothing, never throw and are
/// thread-safe (pure functions of their arguments).

#include <algorithm>
#include <cmath>
#include <cstddef>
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
  kNearApex,     ///< the common case: fixed Halley steps in mu (near_apex_lanes)
  kNewtonMu,     ///< bracketed Newton/Halley in the multiplier mu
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
/// Newton (kHalley: Halley, with the second derivative) from x (in [a, b],
/// else the midpoint), replaced by bisection_point() when the step leaves
/// the bracket or does not halve the step before last (Numerical Recipes'
/// rtsafe rule). Stops when |f| <= f_tol (the rounding floor of f at x),
/// when the step is below tol = 4 eps |x| + abs_tol, when the error left
/// after the step, estimated as |f'' / (2 f')| step^2 (Halley only), is
/// below tol, or after kClosestPointMaxIterations evaluations.
/// `eval(x, f, df, d2f, f_tol)` sets f(x), f'(x), f''(x) (kHalley) and f_tol.
template <bool kHalley, typename S, typename Eval>
S bracketed_root(const Eval& eval, S a, S b, S x, S abs_tol, int& iterations) {
  constexpr S kRelTol = S(4) * std::numeric_limits<S>::epsilon();
  S step_prev = std::abs(b - a), step_prev2 = step_prev;
  if (!((x - a) * (x - b) <= S(0))) x = a + (b - a) / S(2);
  for (int it = 1; it <= kClosestPointMaxIterations; ++it) {
    iterations = it;
    S f, df, d2f = S(0), f_tol;
    eval(x, f, df, d2f, f_tol);
    if (std::abs(f) <= f_tol) return x;
    (f > S(0) ? a : b) = x;
    const S tol = kRelTol * std::abs(x) + abs_tol;
    S step = f / df;
    if (kHalley) {
      // x - 2 f f' / (2 f'^2 - f f''), used while f f'' < f'^2 (at most
      // twice the Newton step; beyond, the quadratic model is poor).
      const S denom = S(2) * df * df - f * d2f;
      if (denom > df * df) step = S(2) * f * df / denom;
    }
    S x_new = x - step;
    // Converged steps may round onto x itself: test them first.
    if (std::abs(step) <= tol) return x_new;
    if (!strictly_between(x_new, a, b) || std::abs(step) > step_prev2 / S(2)) {
      x_new = bisection_point(a, b);
      if (std::abs(b - a) <= S(2) * tol) return x_new;
    } else if (kHalley && std::abs(d2f / (S(2) * df)) * step * step <= tol) {
      return x_new;  // the next step would be below tol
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

  /// phi(mu) = F(p(mu)), its first two derivatives,
  ///     phi' = -2 (sum k_i^2 p_i^2 / t_i + 1),  phi'' = 6 sum k_i^3 p_i^2 / t_i^2
  /// (t_i = 1 + mu k_i), and p_i. Two independent divisions: a shared
  /// 1 / (t0 t1) would turn the pole of one coordinate into NaN for the other.
  struct PhiEval {
    S f, df, d2f, p0, p1;
  };
  PhiEval phi(S mu) const {
    const S i0 = S(1) / (S(1) + mu * k[0]), i1 = S(1) / (S(1) + mu * k[1]);
    // A coordinate on its symmetry plane contributes nothing, also at its pole.
    const bool z0 = q[0] == S(0), z1 = q[1] == S(0);
    PhiEval r;
    r.p0 = z0 ? S(0) : q[0] * i0;
    r.p1 = z1 ? S(0) : q[1] * i1;
    const S g0 = k[0] * r.p0, g1 = k[1] * r.p1;
    const S w0 = z0 ? S(0) : g0 * g0 * i0, w1 = z1 ? S(0) : g1 * g1 * i1;
    r.f = g0 * r.p0 + g1 * r.p1 - S(2) * (qz + mu);
    r.df = S(-2) * (w0 + w1 + S(1));
    r.d2f = S(6) * ((z0 ? S(0) : w0 * k[0] * i0) + (z1 ? S(0) : w1 * k[1] * i1));
    return r;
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
  const auto eval = [&](S mu, S& f, S& df, S& d2f, S& f_tol) {
    const auto r = L.phi(mu);
    f = s * r.f;
    df = s * r.df;
    d2f = s * r.d2f;
    f_tol = S(0);  // stop on the step: p_z = q_z + mu is no more precise than eps |q_z|
  };
  const S abs_tol = S(2) * std::numeric_limits<S>::epsilon() * std::abs(L.qz);
  return bracketed_root<true>(eval, S(0), end, mu0, abs_tol, iterations);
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
  const auto eval = [&](S v, S& f, S& df, S& /*d2f*/, S& f_tol) {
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
  const S u = u_hi > u_lo ? bracketed_root<false>(eval, u_lo, u_hi, u0c, S(0), iterations) : u_lo;
  return L.point_from_t(j, aqj / u);
}

/// Queries solved in lockstep by closest_points().
constexpr int kClosestPointLanes = 4;

/// Halley's step from mu = 0 on phi, where phi = F(q), phi' = -2 |K q - e_z|^2
/// and phi'' = 6 sum k_i^3 q_i^2 need no division (Newton's where
/// F phi'' >= phi'^2); `newton` receives Newton's step -F / phi', which
/// always lies between 0 and F(q) / 2.
template <typename S>
S halley_from_zero(S k0, S k1, S qx, S qy, S F0, S& newton) {
  const S g0 = k0 * qx, g1 = k1 * qy;
  const S d1 = S(-2) * (g0 * g0 + g1 * g1 + S(1)), d2 = S(6) * (g0 * g0 * k0 + g1 * g1 * k1);
  const S d1_2 = d1 * d1, den = S(2) * d1_2 - F0 * d2;
  newton = -F0 / d1;
  return S(-2) * F0 * d1 / (den > d1_2 ? den : S(2) * d1_2);
}

/// The common case of a paraboloid (kz = 0) for kLanes queries in lockstep:
/// max |k_i| |F(q)| / 2 < 1/2, so no pole lies within twice the bound and
/// 1 + mu k_i stays in (1/2, 3/2) on the bracket [0, F(q)/2]. The state of
/// near_apex_lanes(); straight-line code without data-dependent branches
/// per lane, so that independent queries overlap in the processor.
template <typename S, int kLanes>
struct NearApexLanes {
  S k0, k1;
  const Vec3<S>* q;
  S mu[kLanes], lo[kLanes], hi[kLanes], step[kLanes], df[kLanes], d2f[kLanes];
  bool good[kLanes];  ///< in the common case, finite, every iterate in the bracket

  /// The bracket and Halley's start from mu = 0, clamped to the bracket.
  void start() {
    const S k_max = std::max(std::abs(k0), std::abs(k1));
    for (int l = 0; l < kLanes; ++l) {
      const S qx = q[l].x(), qy = q[l].y();
      const S F0 = k0 * qx * qx + k1 * qy * qy - S(2) * q[l].z(), bound = F0 / S(2);
      lo[l] = std::min(S(0), bound);
      hi[l] = std::max(S(0), bound);
      S newton;
      mu[l] = std::min(hi[l], std::max(lo[l], halley_from_zero(k0, k1, qx, qy, F0, newton)));
      good[l] = k_max * std::abs(bound) < S(0.5);  // false for NaN
    }
  }
  /// One Halley step (Newton's where f f'' >= f'^2) on every lane, with phi
  /// as in ParaboloidLagrange::phi(); t_i > 1/2 on the bracket, so no
  /// zero-safe division is needed.
  void halley_step() {
    for (int l = 0; l < kLanes; ++l) {
      const S i0 = S(1) / (S(1) + mu[l] * k0), i1 = S(1) / (S(1) + mu[l] * k1);
      const S p0 = q[l].x() * i0, p1 = q[l].y() * i1, g0 = k0 * p0, g1 = k1 * p1;
      const S w0 = g0 * g0 * i0, w1 = g1 * g1 * i1;
      const S f = g0 * p0 + g1 * p1 - S(2) * (q[l].z() + mu[l]);
      df[l] = S(-2) * (w0 + w1 + S(1));
      d2f[l] = S(6) * (w0 * k0 * i0 + w1 * k1 * i1);
      const S df2 = df[l] * df[l], den = S(2) * df2 - f * d2f[l];
      step[l] = S(2) * f * df[l] / (den > df2 ? den : S(2) * df2);
      mu[l] -= step[l];
      good[l] = good[l] & (mu[l] >= lo[l]) & (mu[l] <= hi[l]);
    }
  }
  /// ok[l]: good and the error left after the last step, |f'' / (2 f')|
  /// step^2, below tol = 4 eps |mu| + 2 eps |q_z|. True when no good lane
  /// needs another step.
  bool converged(bool* ok) const {
    constexpr S kEps = std::numeric_limits<S>::epsilon();
    bool all = true;
    for (int l = 0; l < kLanes; ++l) {
      const S tol = S(4) * kEps * std::abs(mu[l]) + S(2) * kEps * std::abs(q[l].z());
      ok[l] = good[l] & (std::abs(d2f[l]) * step[l] * step[l] <= S(2) * std::abs(df[l]) * tol);
      all = all & (ok[l] | !good[l]);
    }
    return all;
  }
  /// p(mu) and |q - p| for every lane.
  void write(ClosestPoint<S>* out) const {
    for (int l = 0; l < kLanes; ++l) {
      const S t0 = S(1) + mu[l] * k0, t1 = S(1) + mu[l] * k1;
      Vec3<S> p(q[l].x() / t0, q[l].y() / t1, q[l].z() + mu[l]);
      if (sizeof(S) == 4 && kLanes == 1) {
        // One shared reciprocal (safe: t_i > 1/2). With two, GCC 12 pairs
        // the float divisions into a partial-vector divps fed by a
        // store-forwarding stall: 64 instead of 28 ns per query.
        const S r = S(1) / (t0 * t1);
        p.x() = q[l].x() * (t1 * r);
        p.y() = q[l].y() * (t0 * r);
      }
      const S dx = q[l].x() - p.x(), dy = q[l].y() - p.y();
      out[l] = {p, std::sqrt(dx * dx + dy * dy + mu[l] * mu[l])};
    }
  }
};

/// The common case for kLanes queries: Halley's start, then 2 (double) or
/// 1 (float) Halley steps, enough near the apex, and one more for all lanes
/// if any has not converged. Returns the number of evaluations; ok[l] is
/// false, and out[l] unset, when a query is outside the common case or not
/// finite, when a step left the bracket, or when the last step was not
/// converged: those go to the bracketed solver.
template <typename S, int kLanes>
int near_apex_lanes(S k0, S k1, const Vec3<S>* q, ClosestPoint<S>* out, bool* ok) {
  constexpr int kSteps = sizeof(S) == 4 ? 1 : 2;
  NearApexLanes<S, kLanes> lanes{k0, k1, q, {}, {}, {}, {}, {}, {}, {}};
  lanes.start();
  int evaluations = kSteps;
  for (int it = 0; it < kSteps; ++it) lanes.halley_step();
  if (!lanes.converged(ok)) {
    lanes.halley_step();
    lanes.converged(ok);
    ++evaluations;
  }
  lanes.write(out);
  return evaluations;
}

template <typename S>
ClosestPointSolve<S> solve_circular_paraboloid(S k, const Vec3<S>& q);

/// A pole of coordinate j lies near the bracket [0, bound] on the side of
/// mu* (s = sign F(q)): the unknown u = |p_j|, or the exact symmetry-axis
/// solution for q_j = 0.
template <typename S>
ClosestPointSolve<S> solve_near_pole(const ParaboloidLagrange<S>& L, const Vec3<S>& q, S s, S bound, int j, S mu0) {
  int iterations = 0;
  const auto finish = [&](const Vec3<S>& p, ClosestPointMethod m) {
    return ClosestPointSolve<S>{p, (q - p).norm(), iterations, m};
  };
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

/// Closest point on z = (k0 x^2 + k1 y^2) / 2 to a finite q by the
/// bracketed solvers (near_apex_lanes() comes first in closest_point()).
template <typename S>
ClosestPointSolve<S> solve_paraboloid(S k0, S k1, const Vec3<S>& q) {
  const ParaboloidLagrange<S> L{{k0, k1}, {q.x(), q.y()}, q.z()};
  const S F0 = k0 * q.x() * q.x() + k1 * q.y() * q.y() - S(2) * q.z();
  if (F0 == S(0)) return {q, S(0), 0, ClosestPointMethod::kOnSurface};
  const S s = std::copysign(S(1), F0);
  const S bound = F0 / S(2);  // mu* lies between 0 and bound
  S newton;
  const S halley = halley_from_zero(k0, k1, q.x(), q.y(), F0, newton);
  const S mu0 = halley * (halley - bound) <= S(0) ? halley : newton;
  // The end of J on the side of mu*: the pole of the coordinate whose
  // curvature has the sign -s and the largest magnitude.
  int j = -1;
  for (int n = 0; n < 2; ++n) {
    if (s * L.k[n] < S(0) && (j < 0 || std::abs(L.k[n]) > std::abs(L.k[j]))) j = n;
  }
  // No pole on the side of mu* within twice the bound: 1 + mu k_j >= 1/2.
  if (j < 0 || std::abs(L.k[j] * bound) < S(0.5)) {
    int iterations = 0;
    const Vec3<S> p = L.point(solve_in_mu(L, s, bound, mu0, iterations));
    return {p, (q - p).norm(), iterations, ClosestPointMethod::kNewtonMu};
  }
  if (k0 == k1) return solve_circular_paraboloid(k0, q);  // one pole for both coordinates
  return solve_near_pole(L, q, s, bound, j, mu0);
}

/// Circular paraboloid z = k (x^2 + y^2) / 2 away from the common case,
/// solved in the (radius, z) half-plane, where it is the cylindric
/// paraboloid (0, k) with its single pole.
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

/// Sphere (`sphere`) or cylinder with axis along x (the y and z coordinates
/// only): centre (0, 0, 1/k), radius 1/|k|. Scalars, not a Vec3 with a
/// zeroed x: that costs a store-forwarding stall.
template <typename S>
ClosestPointSolve<S> solve_radial(S k, const Vec3<S>& q, bool sphere) {
  const S c = S(1) / k, R = std::abs(c);
  const S vx = sphere ? q.x() : S(0), vy = q.y(), vz = q.z() - c;
  const S n = std::sqrt(vx * vx + vy * vy + vz * vz);
  if (!(n >= std::numeric_limits<S>::min())) {  // the centre / the axis: the apex is one closest point
    return {Vec3<S>(sphere ? S(0) : q.x(), S(0), S(0)), R, 0, ClosestPointMethod::kCentre};
  }
  const S F = k * (vx * vx + vy * vy + q.z() * q.z()) - S(2) * q.z();  // F(q)
  const S dn = F / (k * (n + R));                                     // n - R without cancellation
  const S f = dn / n;
  return {Vec3<S>(q.x() - f * vx, q.y() - f * vy, q.z() - f * vz), std::abs(dn), 0, ClosestPointMethod::kRadial};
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
  ClosestPoint<S> fast;
  bool ok;
  const int evaluations = near_apex_lanes<S, 1>(kx, ky, &q, &fast, &ok);
  if (ok) return {fast.point, fast.distance, evaluations, ClosestPointMethod::kNearApex};
  return solve_paraboloid(kx, ky, q);  // also an elliptic paraboloid built with kx == ky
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

/// closest_point() for n queries on one surface: out[i] for q_local[i],
/// i < n. Runs detail::kClosestPointLanes queries at a time in lockstep
/// through the near-apex path, the rest one by one; results equal
/// closest_point()'s to rounding. On the validation workload (near-surface
/// points of a 4 cm patch) this has about twice the throughput of a loop
/// over closest_point() (closest_point_benchmark, BM_ClosestPoints).
/// Preconditions: q_local and out point to n elements each (either may be
/// null when n == 0); they do not overlap.
template <typename S>
void closest_points(const Surface<S>& surface, const Vec3<S>* q_local, std::size_t n, ClosestPoint<S>* out) {
  constexpr int kLanes = detail::kClosestPointLanes;
  std::size_t i = 0;
  if (is_paraboloid(surface.type()) && surface.type() != SurfaceType::kPlane) {
    for (; i + kLanes <= n; i += kLanes) {
      bool ok[kLanes];
      detail::near_apex_lanes<S, kLanes>(surface.kx(), surface.ky(), q_local + i, out + i, ok);
      for (int l = 0; l < kLanes; ++l) {
        if (!ok[l]) out[i + l] = closest_point(surface, q_local[i + l]);
      }
    }
  }
  for (; i < n; ++i) out[i] = closest_point(surface, q_local[i]);
}

}  // namespace cpatch
