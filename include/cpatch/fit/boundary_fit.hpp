#pragma once
/// \file
/// The patch boundary from the second moments of the points projected on
/// the patch's local xy plane (step 5 of the fit), scaled so that it would
/// contain a given fraction of a Gaussian with those moments.
///
/// - curved patches: ellipse radii lambda (sqrt<x^2>, sqrt<y^2>) about the
///   apex, lambda = sqrt(2) erfinv(fraction) (1.96 for 0.95); a circle takes
///   the larger principal second moment, which does not depend on the
///   frame's spin about the normal (a gauge freedom of the symmetric
///   surfaces that circles go with, so the spin is arbitrary);
/// - cylindric surfaces are invariant along local x, so the apex first slides
///   to the points' mean x and the rectangle's x half-width uses the standard
///   deviation;
/// - planes are invariant in-plane: the apex moves to the points' mean, the
///   frame spins to their principal axes (major along x), and the radii use
///   the chi-square(2) quantile sqrt(-2 ln(1 - fraction) eigenvalue).

#include <algorithm>
#include <cmath>
#include <optional>

#include <Eigen/Eigenvalues>

#include "cpatch/core/bound.hpp"
#include "cpatch/core/surface.hpp"
#include "cpatch/fit/point_set.hpp"

namespace cpatch {

/// Inverse error function on (-1, 1): Giles' single-precision rational
/// approximation polished by two Newton steps on erf.
template <typename S>
S erf_inverse(S y) {
  const double x = static_cast<double>(y);
  double w = -std::log((1.0 - x) * (1.0 + x)), p;
  if (w < 5.0) {
    w -= 2.5;
    p = 2.81022636e-08;
    for (double c : {3.43273939e-07, -3.5233877e-06, -4.39150654e-06, 0.00021858087, -0.00125372503,
                     -0.00417768164, 0.246640727, 1.50140941}) p = c + p * w;
  } else {
    w = std::sqrt(w) - 3.0;
    p = -0.000200214257;
    for (double c : {0.000100950558, 0.00134934322, -0.00367342844, 0.00573950773, -0.0076224613,
                     0.00943887047, 1.00167406, 2.83297682}) p = c + p * w;
  }
  double r = p * x;
  for (int i = 0; i < 2; ++i) {  // Newton: erf'(r) = 2/sqrt(pi) exp(-r^2)
    r -= (std::erf(r) - x) / (1.1283791670955126 * std::exp(-r * r));
  }
  return static_cast<S>(r);
}

/// The boundary and the in-plane frame change that goes with it.
template <typename S>
struct BoundaryFit {
  Bound<S> bound;
  Vec2<S> apex_shift = Vec2<S>::Zero();  ///< new apex in the old local frame's xy [m]
  S spin = S(0);                         ///< rotation of the frame about local z [rad]
};

/// A plane's quad: half-diagonals along the principal axes from the
/// one-sided second moments (so an off-centre blob gets an asymmetric quad).
template <typename S, typename Xs, typename Ys>
Bound<S> quad_from_moments(const Xs& xs, const Ys& ys, S mx, S my, S spin, S lambda, S floor) {
  const S c = std::cos(spin), s = std::sin(spin);
  S m[4] = {0, 0, 0, 0};
  int cnt[4] = {0, 0, 0, 0};
  for (Eigen::Index i = 0; i < xs.size(); ++i) {
    const S u = c * (xs[i] - mx) + s * (ys[i] - my);
    const S v = -s * (xs[i] - mx) + c * (ys[i] - my);
    const int iu = u >= S(0) ? 0 : 2, iv = v >= S(0) ? 1 : 3;
    m[iu] += u * u;
    ++cnt[iu];
    m[iv] += v * v;
    ++cnt[iv];
  }
  S d[4];
  for (int k = 0; k < 4; ++k) d[k] = std::max(cnt[k] ? lambda * std::sqrt(m[k] / S(cnt[k])) : S(0), floor);
  return Bound<S>::convex_quad(d[0], d[1], d[2], d[3], kPi<S> / S(2));
}

/// The boundary of points with local coordinates (x[i], y[i]), i < n, for a
/// surface of type `type`; `forced` overrides the default bound type.
template <typename S>
BoundaryFit<S> fit_boundary(const ArrayX<S>& x, const ArrayX<S>& y, int n, SurfaceType type,
                            std::optional<BoundType> forced, S fraction) {
  // sqrt(2) erfinv(fraction), cached per thread: the fraction rarely changes
  // and the inverse costs a log, two erf and two exp.
  thread_local S cached_fraction = S(-1), cached_lambda = S(0);
  if (fraction != cached_fraction) {
    cached_lambda = std::sqrt(S(2)) * erf_inverse(fraction);
    cached_fraction = fraction;
  }
  const S lambda = cached_lambda;
  const S floor = S(1e-9);  // keeps sizes positive for degenerate spreads
  BoundaryFit<S> out;
  const auto xs = x.head(n), ys = y.head(n);
  const bool cylindric = type == SurfaceType::kCylindricParaboloid || type == SurfaceType::kCircularCylinder;

  if (type == SurfaceType::kPlane) {
    const S mx = xs.mean(), my = ys.mean();
    Mat2<S> C;
    C(0, 0) = (xs - mx).square().mean();
    C(1, 1) = (ys - my).square().mean();
    C(0, 1) = C(1, 0) = ((xs - mx) * (ys - my)).mean();
    Eigen::SelfAdjointEigenSolver<Mat2<S>> eig(C);
    const Vec2<S> major = eig.eigenvectors().col(1);
    out.apex_shift = Vec2<S>(mx, my);
    out.spin = std::atan2(major.y(), major.x());
    const S s_major = std::sqrt(std::max(eig.eigenvalues()[1], S(0)));
    const S s_minor = std::sqrt(std::max(eig.eigenvalues()[0], S(0)));
    const S chi = std::sqrt(-S(2) * std::log(S(1) - fraction));
    switch (forced.value_or(BoundType::kEllipse)) {
      case BoundType::kCircle: out.bound = Bound<S>::circle(std::max(chi * s_major, floor)); break;
      case BoundType::kEllipse:
        out.bound = Bound<S>::ellipse(std::max(chi * s_major, floor), std::max(chi * s_minor, floor));
        break;
      case BoundType::kRectangle:
        out.bound = Bound<S>::rectangle(std::max(lambda * s_major, floor), std::max(lambda * s_minor, floor));
        break;
      case BoundType::kConvexQuad: out.bound = quad_from_moments(xs, ys, mx, my, out.spin, lambda, floor); break;
    }
    return out;
  }

  S mean_x = S(0);
  if (cylindric) {
    mean_x = xs.mean();
    out.apex_shift = Vec2<S>(mean_x, S(0));
  }
  const S sx = std::sqrt((xs - mean_x).square().mean());
  const S sy = std::sqrt(ys.square().mean());
  const BoundType kind = forced.value_or(type == SurfaceType::kCircularParaboloid || type == SurfaceType::kSphere
                                             ? BoundType::kCircle
                                             : cylindric ? BoundType::kRectangle : BoundType::kEllipse);
  switch (kind) {
    case BoundType::kCircle: {
      // sqrt of the larger eigenvalue of [[<x^2>, <xy>], [<xy>, <y^2>]].
      const S cxx = sx * sx, cyy = sy * sy, cxy = ((xs - mean_x) * ys).mean();
      const S major = S(0.5) * (cxx + cyy) + std::hypot(S(0.5) * (cxx - cyy), cxy);
      out.bound = Bound<S>::circle(std::max(lambda * std::sqrt(major), floor));
      break;
    }
    case BoundType::kEllipse: out.bound = Bound<S>::ellipse(std::max(lambda * sx, floor), std::max(lambda * sy, floor)); break;
    case BoundType::kRectangle:
      out.bound = Bound<S>::rectangle(std::max(lambda * sx, floor), std::max(lambda * sy, floor));
      break;
    case BoundType::kConvexQuad:  // rejected by FitOptions::validate; keep an ellipse if reached
      out.bound = Bound<S>::ellipse(std::max(lambda * sx, floor), std::max(lambda * sy, floor));
      break;
  }
  return out;
}

}  // namespace cpatch
