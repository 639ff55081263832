#pragma once
/// \file
/// The patch surfaces, as a typed value in the patch's local frame.
///
/// All surfaces are the zero set of one quadric through the local origin with
/// normal +z there:
///
///     F(p) = kx x^2 + ky y^2 + kz z^2 - 2 z = 0
///
/// | type                 | (kx, ky, kz)  | invariant                    |
/// |----------------------|---------------|------------------------------|
/// | plane                | (0, 0, 0)     |                              |
/// | elliptic paraboloid  | (kx, ky, 0)   | kx ky > 0                    |
/// | hyperbolic paraboloid| (kx, ky, 0)   | kx ky < 0                    |
/// | cylindric paraboloid | (0, k, 0)     | k != 0, axis along local x   |
/// | circular paraboloid  | (k, k, 0)     | k != 0                       |
/// | sphere               | (k, k, k)     | k != 0, centre (0, 0, 1/k)   |
/// | circular cylinder    | (0, k, k)     | k != 0, axis along local x   |
///
/// kx, ky are the principal curvatures at the apex [1/m]; positive curvature
/// bends the surface toward +z (a bowl seen from +z).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "cpatch/core/types.hpp"

namespace cpatch {

enum class SurfaceType : std::uint8_t {
  kPlane = 0,
  kEllipticParaboloid = 1,
  kHyperbolicParaboloid = 2,
  kCylindricParaboloid = 3,
  kCircularParaboloid = 4,
  kSphere = 5,
  kCircularCylinder = 6,
};
constexpr int kSurfaceTypeCount = 7;

inline const char* to_string(SurfaceType t) {
  switch (t) {
    case SurfaceType::kPlane: return "plane";
    case SurfaceType::kEllipticParaboloid: return "elliptic_paraboloid";
    case SurfaceType::kHyperbolicParaboloid: return "hyperbolic_paraboloid";
    case SurfaceType::kCylindricParaboloid: return "cylindric_paraboloid";
    case SurfaceType::kCircularParaboloid: return "circular_paraboloid";
    case SurfaceType::kSphere: return "sphere";
    case SurfaceType::kCircularCylinder: return "circular_cylinder";
  }
  return "unknown";
}

/// True for the surfaces of the form z = (kx x^2 + ky y^2) / 2 (plane included).
constexpr bool is_paraboloid(SurfaceType t) {
  return t != SurfaceType::kSphere && t != SurfaceType::kCircularCylinder;
}

template <typename S>
class Surface {
 public:
  /// The plane z = 0.
  Surface() = default;

  static Surface plane() { return {}; }
  static Surface elliptic_paraboloid(S kx, S ky) {
    require(std::isfinite(kx) && std::isfinite(ky) && same_sign(kx, ky),
            "elliptic paraboloid needs finite curvatures of the same sign, got kx=", kx, ky);
    return Surface(SurfaceType::kEllipticParaboloid, kx, ky);
  }
  static Surface hyperbolic_paraboloid(S kx, S ky) {
    require(std::isfinite(kx) && std::isfinite(ky) && same_sign(kx, -ky),
            "hyperbolic paraboloid needs finite curvatures of opposite signs, got kx=", kx, ky);
    return Surface(SurfaceType::kHyperbolicParaboloid, kx, ky);
  }
  /// z = k y^2 / 2: curved across local y, straight along local x.
  static Surface cylindric_paraboloid(S k) {
    require(nonzero(k), "cylindric paraboloid needs a finite nonzero curvature, got k=", k, S(0));
    return Surface(SurfaceType::kCylindricParaboloid, S(0), k);
  }
  static Surface circular_paraboloid(S k) {
    require(nonzero(k), "circular paraboloid needs a finite nonzero curvature, got k=", k, k);
    return Surface(SurfaceType::kCircularParaboloid, k, k);
  }
  /// Sphere of radius 1/|k| touching the origin, centre at (0, 0, 1/k).
  static Surface sphere(S k) {
    require(nonzero(k), "sphere needs a finite nonzero curvature, got k=", k, k);
    return Surface(SurfaceType::kSphere, k, k);
  }
  /// Cylinder of radius 1/|k| with axis along local x through (0, 0, 1/k).
  static Surface circular_cylinder(S k) {
    require(nonzero(k), "circular cylinder needs a finite nonzero curvature, got k=", k, S(0));
    return Surface(SurfaceType::kCircularCylinder, S(0), k);
  }
  /// The paraboloid z = (kx x^2 + ky y^2)/2, classified exactly from the
  /// values (use the fitter's type decision for a tolerance-aware choice).
  /// A zero curvature in x only is cylindric; zero in y only is a cylindric
  /// paraboloid only after the canonical 90 degree swap, so it throws here.
  static Surface paraboloid(S kx, S ky) {
    require(std::isfinite(kx) && std::isfinite(ky), "paraboloid needs finite curvatures, got kx=", kx, ky);
    if (kx == S(0) && ky == S(0)) return plane();
    if (kx == S(0)) return cylindric_paraboloid(ky);
    if (kx == ky) return circular_paraboloid(kx);
    if (ky == S(0)) {
      throw std::invalid_argument("paraboloid with ky=0 and kx!=0 is not canonical: swap the axes (Patch::canonical)");
    }
    return same_sign(kx, ky) ? elliptic_paraboloid(kx, ky) : hyperbolic_paraboloid(kx, ky);
  }
  /// Builds a surface of a given type from its stored curvatures (as in
  /// type(), kx(), ky()); throws std::invalid_argument if they break the type.
  static Surface make(SurfaceType type, S kx, S ky) {
    switch (type) {
      case SurfaceType::kPlane:
        require(kx == S(0) && ky == S(0), "plane needs kx=ky=0, got kx=", kx, ky);
        return plane();
      case SurfaceType::kEllipticParaboloid: return elliptic_paraboloid(kx, ky);
      case SurfaceType::kHyperbolicParaboloid: return hyperbolic_paraboloid(kx, ky);
      case SurfaceType::kCylindricParaboloid:
        require(kx == S(0), "cylindric paraboloid needs kx=0, got kx=", kx, ky);
        return cylindric_paraboloid(ky);
      case SurfaceType::kCircularParaboloid:
        require(kx == ky, "circular paraboloid needs kx=ky, got kx=", kx, ky);
        return circular_paraboloid(kx);
      case SurfaceType::kSphere:
        require(kx == ky, "sphere needs kx=ky, got kx=", kx, ky);
        return sphere(kx);
      case SurfaceType::kCircularCylinder:
        require(kx == S(0), "circular cylinder needs kx=0, got kx=", kx, ky);
        return circular_cylinder(ky);
    }
    throw std::invalid_argument("unknown surface type " + std::to_string(static_cast<int>(type)));
  }

  SurfaceType type() const { return type_; }
  S kx() const { return kx_; }
  S ky() const { return ky_; }
  /// The z^2 coefficient: k for spheres and cylinders, 0 for paraboloids.
  S kz() const { return is_paraboloid(type_) ? S(0) : ky_; }
  Vec3<S> curvature_diagonal() const { return {kx_, ky_, kz()}; }
  /// Largest principal curvature magnitude at the apex [1/m].
  S max_abs_curvature() const { return std::max(std::abs(kx_), std::abs(ky_)); }

  /// F(p); zero on the surface, negative on the +z side near the apex.
  S implicit(const Vec3<S>& p) const {
    return kx_ * p.x() * p.x() + ky_ * p.y() * p.y() + kz() * p.z() * p.z() - S(2) * p.z();
  }
  /// grad F(p) = 2 (K p - e_z).
  Vec3<S> gradient(const Vec3<S>& p) const {
    return S(2) * Vec3<S>(kx_ * p.x(), ky_ * p.y(), kz() * p.z() - S(1));
  }
  /// Unit normal of the level set through p, oriented like +z at the apex
  /// (toward the side the patch faces). Undefined at a sphere's centre.
  Vec3<S> unit_normal(const Vec3<S>& p) const { return -gradient(p).normalized(); }

  /// z of the surface sheet through the apex above (x, y); NaN where that
  /// sheet does not reach (outside a sphere's or cylinder's silhouette).
  S height(S x, S y) const {
    const S q = kx_ * x * x + ky_ * y * y;  // = 2 z for paraboloids
    const S c = kz();
    if (c == S(0)) return q / S(2);
    // Root of c z^2 - 2 z + q = 0 nearest to the apex, in the form that
    // stays accurate as c -> 0.
    const S disc = S(1) - c * q;
    if (disc < S(0)) return std::numeric_limits<S>::quiet_NaN();
    return q / (S(1) + std::sqrt(disc));
  }
  /// The surface point above (x, y) (NaN z where there is none).
  Vec3<S> point_at(S x, S y) const { return {x, y, height(x, y)}; }
  /// Unit normal at the surface point above (x, y).
  Vec3<S> normal_at(S x, S y) const { return unit_normal(point_at(x, y)); }

  /// The same surface seen from a frame turned half a turn about local x
  /// (y -> -y, z -> -z): every curvature changes sign.
  Surface flipped() const { return Surface(type_, -kx_, -ky_); }

  template <typename T>
  Surface<T> cast() const {
    return Surface<T>::make(type_, static_cast<T>(kx_), static_cast<T>(ky_));
  }

  friend bool operator==(const Surface& a, const Surface& b) {
    return a.type_ == b.type_ && a.kx_ == b.kx_ && a.ky_ == b.ky_;
  }

 private:
  Surface(SurfaceType type, S kx, S ky) : type_(type), kx_(kx), ky_(ky) {}

  static bool nonzero(S k) { return std::isfinite(k) && k != S(0); }
  static void require(bool ok, const char* what, S a, S b) {
    if (!ok) {
      char text[64];  // %g: a curvature of 1e-42 must not print as 0.000000
      std::snprintf(text, sizeof text, "%.9g, ky=%.9g", double(a), double(b));
      throw std::invalid_argument(std::string(what) + text);
    }
  }
  /// Signs compared directly: kx * ky underflows to 0 for tiny curvatures
  /// (1e-23 * 1e-23 in float), which made a valid elliptic paraboloid invalid.
  static bool same_sign(S a, S b) { return (a > S(0) && b > S(0)) || (a < S(0) && b < S(0)); }

  SurfaceType type_ = SurfaceType::kPlane;
  S kx_ = S(0);
  S ky_ = S(0);
};

}  // namespace cpatch
