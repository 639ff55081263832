#pragma once
/// \file
/// Real roots of a low-degree polynomial inside an interval, by bracketing:
/// the roots of p lie one per interval between consecutive roots of p' (where
/// p is monotone), so the roots of p' (found the same way, recursively down to
/// the quadratic) split [lo, hi] into monotone pieces, and each piece whose
/// ends differ in sign holds exactly one root, found by Newton's method kept
/// inside the bracket (bisection when a step leaves it). Unlike the closed
/// forms (Ferrari for quartics) this never loses a root to cancellation: a
/// ray that dips into a torus tube by a micrometre still changes the sign.

#include <cmath>

namespace cpatch::sim::detail {

/// p(x) and p'(x) for p = c[0] + c[1] x + ... + c[N] x^N (Horner).
template <int N>
inline void poly_eval(const double* c, double x, double* p, double* dp) {
  double v = c[N], d = 0.0;
  for (int i = N - 1; i >= 0; --i) {
    d = d * x + v;
    v = v * x + c[i];
  }
  *p = v;
  *dp = d;
}

template <int N>
inline double poly_value(const double* c, double x) {
  double v = c[N];
  for (int i = N - 1; i >= 0; --i) v = v * x + c[i];
  return v;
}

/// The root of p in [a, b], where p is monotone and p(a), p(b) differ in sign.
template <int N>
inline double bracketed_root(const double* c, double a, double b, double pa, double tol) {
  double lo = a, hi = b;
  const bool lo_positive = pa > 0.0;
  double x = 0.5 * (a + b);
  for (int iter = 0; iter < 80; ++iter) {
    double p = 0.0, dp = 0.0;
    poly_eval<N>(c, x, &p, &dp);
    if (p == 0.0) return x;
    if ((p > 0.0) == lo_positive) {
      lo = x;
    } else {
      hi = x;
    }
    double next = dp != 0.0 ? x - p / dp : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // Newton left the bracket
    if (std::abs(next - x) <= tol || hi - lo <= tol) return next;
    x = next;
  }
  return x;
}

/// Roots of the quadratic c[0] + c[1] x + c[2] x^2 in [lo, hi], ascending
/// (the cancellation-free form of the formula). Returns the count.
inline int quadratic_roots_in(const double* c, double lo, double hi, double* out) {
  double r[2];
  int n = 0;
  if (c[2] == 0.0) {
    if (c[1] != 0.0) r[n++] = -c[0] / c[1];
  } else {
    const double disc = c[1] * c[1] - 4.0 * c[2] * c[0];
    if (disc >= 0.0) {
      const double q = -0.5 * (c[1] + std::copysign(std::sqrt(disc), c[1]));
      const double r0 = q / c[2];
      const double r1 = q != 0.0 ? c[0] / q : r0;
      r[n++] = r0 < r1 ? r0 : r1;
      r[n++] = r0 < r1 ? r1 : r0;
    }
  }
  int m = 0;
  for (int i = 0; i < n; ++i) {
    if (r[i] >= lo && r[i] <= hi) out[m++] = r[i];
  }
  return m;
}

/// Roots of the degree-N polynomial c in [lo, hi], ascending, each to `tol`
/// in x; `out` needs N + 1 slots (a root at an interval end can be reported
/// by two neighbouring pieces when rounding makes p vanish twice). A double root where p touches zero without changing sign is found
/// only when p is exactly zero there (a ray tangent to a surface).
template <int N>
inline int polynomial_roots_in(const double* c, double lo, double hi, double tol, double* out) {
  if constexpr (N <= 2) {
    (void)tol;
    return quadratic_roots_in(c, lo, hi, out);
  } else {
    double d[N];
    for (int i = 0; i < N; ++i) d[i] = (i + 1) * c[i + 1];
    double ends[N + 1];
    ends[0] = lo;
    const int n_crit = polynomial_roots_in<N - 1>(d, lo, hi, tol, ends + 1);
    ends[n_crit + 1] = hi;
    int m = 0;
    double pa = poly_value<N>(c, lo);
    if (pa == 0.0) out[m++] = lo;
    for (int k = 0; k <= n_crit; ++k) {
      const double a = ends[k], b = ends[k + 1];
      const double pb = poly_value<N>(c, b);
      if (pb == 0.0) {
        if (m == 0 || out[m - 1] != b) out[m++] = b;
      } else if (pa != 0.0 && (pa > 0.0) != (pb > 0.0)) {
        out[m++] = bracketed_root<N>(c, a, b, pa, tol);
      }
      pa = pb;
    }
    return m;
  }
}

}  // namespace cpatch::sim::detail
