#pragma once
/// \file
/// Patch boundaries: closed convex regions of the local xy plane, centred on
/// the patch apex, as typed values.
///
/// | type        | parameters                              |
/// |-------------|-----------------------------------------|
/// | circle      | r                                       |
/// | ellipse     | rx, ry (semi-axes along local x, y)     |
/// | rectangle   | hx, hy (half-widths along local x, y)   |
/// | convex quad | d1..d4 (half-diagonals), gamma          |
///
/// The convex quadrilateral has vertices d1 (1, 0), d2 (cos g, sin g),
/// -d3 (1, 0), -d4 (cos g, sin g): two diagonals crossing at the origin, the
/// first along local x, the second at angle g in (0, pi) from it. It needs
/// five numbers, so a plane with a quad bound has 11 degrees of freedom (see
/// patch_encoding.hpp).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "cpatch/core/types.hpp"

namespace cpatch {

enum class BoundType : std::uint8_t { kCircle = 0, kEllipse = 1, kRectangle = 2, kConvexQuad = 3 };
constexpr int kBoundTypeCount = 4;

inline const char* to_string(BoundType t) {
  switch (t) {
    case BoundType::kCircle: return "circle";
    case BoundType::kEllipse: return "ellipse";
    case BoundType::kRectangle: return "rectangle";
    case BoundType::kConvexQuad: return "quad";
  }
  return "unknown";
}

template <typename S>
class Bound {
 public:
  static constexpr int kMaxParams = 5;
  using Params = std::array<S, kMaxParams>;

  /// A circle of radius 1 (a placeholder; fitted patches set their own).
  Bound() : Bound(BoundType::kCircle, {S(1), S(0), S(0), S(0), S(0)}) {}

  static Bound circle(S r) {
    require_positive(r, "circle radius");
    return Bound(BoundType::kCircle, {r, S(0), S(0), S(0), S(0)});
  }
  static Bound ellipse(S rx, S ry) {
    require_positive(rx, "ellipse rx");
    require_positive(ry, "ellipse ry");
    return Bound(BoundType::kEllipse, {rx, ry, S(0), S(0), S(0)});
  }
  static Bound rectangle(S hx, S hy) {
    require_positive(hx, "rectangle half-width hx");
    require_positive(hy, "rectangle half-width hy");
    return Bound(BoundType::kRectangle, {hx, hy, S(0), S(0), S(0)});
  }
  static Bound convex_quad(S d1, S d2, S d3, S d4, S gamma) {
    require_positive(d1, "quad half-diagonal d1");
    require_positive(d2, "quad half-diagonal d2");
    require_positive(d3, "quad half-diagonal d3");
    require_positive(d4, "quad half-diagonal d4");
    if (!(gamma > S(0) && gamma < kPi<S>)) {
      throw std::invalid_argument("quad diagonal angle must be in (0, pi), got " + std::to_string(gamma));
    }
    return Bound(BoundType::kConvexQuad, {d1, d2, d3, d4, gamma});
  }
  /// Builds a bound from its type and its first parameters (as in params());
  /// throws std::invalid_argument when they break the type's invariants.
  static Bound make(BoundType type, const Params& p) {
    switch (type) {
      case BoundType::kCircle: return circle(p[0]);
      case BoundType::kEllipse: return ellipse(p[0], p[1]);
      case BoundType::kRectangle: return rectangle(p[0], p[1]);
      case BoundType::kConvexQuad: return convex_quad(p[0], p[1], p[2], p[3], p[4]);
    }
    throw std::invalid_argument("unknown bound type " + std::to_string(static_cast<int>(type)));
  }

  BoundType type() const { return type_; }
  const Params& params() const { return p_; }
  /// Number of meaningful entries of params() for this type.
  int param_count() const { return param_count(type_); }
  static constexpr int param_count(BoundType t) {
    return t == BoundType::kCircle ? 1 : t == BoundType::kConvexQuad ? 5 : 2;
  }

  /// True when the local point (x, y) lies inside or on the boundary.
  bool contains(S x, S y) const {
    switch (type_) {
      case BoundType::kCircle: return x * x + y * y <= p_[0] * p_[0];
      case BoundType::kEllipse: {
        const S u = x / p_[0], v = y / p_[1];
        return u * u + v * v <= S(1);
      }
      case BoundType::kRectangle: return std::abs(x) <= p_[0] && std::abs(y) <= p_[1];
      case BoundType::kConvexQuad: {
        const auto v = quad_vertices();
        for (int i = 0; i < 4; ++i) {  // counter-clockwise: inside is left of every edge
          const Vec2<S>& a = v[i];
          const Vec2<S>& b = v[(i + 1) % 4];
          if ((b.x() - a.x()) * (y - a.y()) - (b.y() - a.y()) * (x - a.x()) < S(0)) return false;
        }
        return true;
      }
    }
    return false;
  }
  bool contains(const Vec2<S>& p) const { return contains(p.x(), p.y()); }

  /// Area of the region [m^2].
  S area() const {
    switch (type_) {
      case BoundType::kCircle: return kPi<S> * p_[0] * p_[0];
      case BoundType::kEllipse: return kPi<S> * p_[0] * p_[1];
      case BoundType::kRectangle: return S(4) * p_[0] * p_[1];
      case BoundType::kConvexQuad: return (p_[0] + p_[2]) * (p_[1] + p_[3]) * std::sin(p_[4]) / S(2);
    }
    return S(0);
  }

  /// Half-extents of the axis-aligned box around the region: the region lies
  /// in [min.x, max.x] x [min.y, max.y].
  void extent(Vec2<S>& min, Vec2<S>& max) const {
    switch (type_) {
      case BoundType::kCircle: max = Vec2<S>(p_[0], p_[0]); min = -max; return;
      case BoundType::kEllipse:
      case BoundType::kRectangle: max = Vec2<S>(p_[0], p_[1]); min = -max; return;
      case BoundType::kConvexQuad: {
        const auto v = quad_vertices();
        min = max = v[0];
        for (int i = 1; i < 4; ++i) {
          min = min.cwiseMin(v[i]);
          max = max.cwiseMax(v[i]);
        }
        return;
      }
    }
  }

  /// Largest distance from the centre to the boundary [m].
  S circumradius() const {
    switch (type_) {
      case BoundType::kCircle: return p_[0];
      case BoundType::kEllipse: return std::max(p_[0], p_[1]);
      case BoundType::kRectangle: return std::hypot(p_[0], p_[1]);
      case BoundType::kConvexQuad: return *std::max_element(p_.begin(), p_.begin() + 4);
    }
    return S(0);
  }

  /// Radius of the circle with the same area, a size measure for any type.
  S equivalent_radius() const { return std::sqrt(area() / kPi<S>); }

  /// The point of the boundary curve at parameter t in [0, 1), going
  /// counter-clockwise from the +x axis (uniform in angle for circles and
  /// ellipses, in arc length per edge for polygons).
  Vec2<S> boundary_point(S t) const {
    t -= std::floor(t);
    switch (type_) {
      case BoundType::kCircle:
      case BoundType::kEllipse: {
        const S a = S(2) * kPi<S> * t;
        const S ry = type_ == BoundType::kCircle ? p_[0] : p_[1];
        return {p_[0] * std::cos(a), ry * std::sin(a)};
      }
      case BoundType::kRectangle: {
        const std::array<Vec2<S>, 4> v{Vec2<S>(p_[0], -p_[1]), Vec2<S>(p_[0], p_[1]), Vec2<S>(-p_[0], p_[1]),
                                       Vec2<S>(-p_[0], -p_[1])};
        return polygon_point(v, t);
      }
      case BoundType::kConvexQuad: return polygon_point(quad_vertices(), t);
    }
    return Vec2<S>::Zero();
  }

  /// The quad's vertices, counter-clockwise (only meaningful for quads).
  std::array<Vec2<S>, 4> quad_vertices() const {
    const Vec2<S> u(S(1), S(0)), w(std::cos(p_[4]), std::sin(p_[4]));
    return {p_[0] * u, p_[1] * w, -p_[2] * u, -p_[3] * w};
  }

  /// The same region after mirroring local y (y -> -y), as needed when the
  /// patch frame is turned half a turn about x.
  Bound mirrored_y() const {
    if (type_ != BoundType::kConvexQuad) return *this;
    return convex_quad(p_[0], p_[3], p_[2], p_[1], kPi<S> - p_[4]);
  }
  /// The same region in a frame turned +90 degrees about z (x' = y, y' = -x).
  Bound rotated_quarter() const {
    switch (type_) {
      case BoundType::kCircle: return *this;
      case BoundType::kEllipse: return ellipse(p_[1], p_[0]);
      case BoundType::kRectangle: return rectangle(p_[1], p_[0]);
      case BoundType::kConvexQuad:
        // A quarter turn moves both diagonals off local x, which this
        // parameterisation cannot express; quads only bound planes, and
        // planes never need the canonical swap.
        throw std::domain_error("a convex quad bound cannot be turned a quarter about z");
    }
    return *this;
  }

  template <typename T>
  Bound<T> cast() const {
    typename Bound<T>::Params q{};
    for (int i = 0; i < kMaxParams; ++i) q[i] = static_cast<T>(p_[i]);
    return Bound<T>::make(type_, q);
  }

  friend bool operator==(const Bound& a, const Bound& b) { return a.type_ == b.type_ && a.p_ == b.p_; }

 private:
  Bound(BoundType type, const Params& p) : type_(type), p_(p) {}

  static void require_positive(S v, const char* what) {
    if (!(std::isfinite(v) && v > S(0))) {
      throw std::invalid_argument(std::string(what) + " must be finite and > 0, got " + std::to_string(v));
    }
  }

  template <std::size_t N>
  static Vec2<S> polygon_point(const std::array<Vec2<S>, N>& v, S t) {
    S perimeter = S(0);
    for (std::size_t i = 0; i < N; ++i) perimeter += (v[(i + 1) % N] - v[i]).norm();
    S s = t * perimeter;
    for (std::size_t i = 0; i < N; ++i) {
      const S len = (v[(i + 1) % N] - v[i]).norm();
      if (s <= len || i + 1 == N) return v[i] + (v[(i + 1) % N] - v[i]) * (len > S(0) ? s / len : S(0));
      s -= len;
    }
    return v[0];
  }

  BoundType type_;
  Params p_;
};

}  // namespace cpatch
