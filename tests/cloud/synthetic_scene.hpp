#pragma once
// Test fixture: a tiny ray caster that renders analytic scenes (planes,
// rectangles, spheres, boxes, capped cylinders, tori) into an organized
// 640x480 cloud with per-pixel ground-truth labels and Kinect-like noise.
// Shared by tests/cloud, tests/detect, tests/pcl and the benchmarks; not part
// of the library. Deterministic for a given seed.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "cpatch/cloud/organized_cloud.hpp"
#include "cpatch/sensor/pinhole_intrinsics.hpp"

namespace cpatch::testing {

constexpr double kNoHit = std::numeric_limits<double>::infinity();

/// An orthonormal frame whose z axis is `axis` (any x, y).
inline Mat3d frame_with_z(const Vec3d& axis) {
  const Vec3d z = axis.normalized();
  const Vec3d helper = std::abs(z.x()) < 0.9 ? Vec3d::UnitX() : Vec3d::UnitY();
  const Vec3d x = helper.cross(z).normalized();
  Mat3d r;
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  return r;
}

class Shape {
 public:
  explicit Shape(std::uint32_t label) : label_(label) {}
  virtual ~Shape() = default;
  /// Smallest t > 0 with o + t d on the surface (d unit), or kNoHit.
  virtual double intersect(const Vec3d& o, const Vec3d& d) const = 0;
  std::uint32_t label() const { return label_; }

 private:
  std::uint32_t label_;
};

/// Infinite plane n.p = n.point.
class PlaneShape : public Shape {
 public:
  PlaneShape(const Vec3d& point, const Vec3d& normal, std::uint32_t label)
      : Shape(label), p_(point), n_(normal.normalized()) {}
  double intersect(const Vec3d& o, const Vec3d& d) const override {
    const double den = n_.dot(d);
    if (std::abs(den) < 1e-12) return kNoHit;
    const double t = n_.dot(p_ - o) / den;
    return t > 1e-9 ? t : kNoHit;
  }

 private:
  Vec3d p_, n_;
};

/// Rectangle centred at c with normal n, half sizes hu along `u_axis` and hv
/// along n x u_axis.
class RectangleShape : public Shape {
 public:
  RectangleShape(const Vec3d& c, const Vec3d& n, const Vec3d& u_axis, double hu, double hv, std::uint32_t label)
      : Shape(label), c_(c), n_(n.normalized()), hu_(hu), hv_(hv) {
    u_ = (u_axis - u_axis.dot(n_) * n_).normalized();
    v_ = n_.cross(u_);
  }
  double intersect(const Vec3d& o, const Vec3d& d) const override {
    const double den = n_.dot(d);
    if (std::abs(den) < 1e-12) return kNoHit;
    const double t = n_.dot(c_ - o) / den;
    if (t <= 1e-9) return kNoHit;
    const Vec3d q = o + t * d - c_;
    return std::abs(q.dot(u_)) <= hu_ && std::abs(q.dot(v_)) <= hv_ ? t : kNoHit;
  }

 private:
  Vec3d c_, n_, u_, v_;
  double hu_, hv_;
};

class SphereShape : public Shape {
 public:
  SphereShape(const Vec3d& c, double r, std::uint32_t label) : Shape(label), c_(c), r_(r) {}
  double intersect(const Vec3d& o, const Vec3d& d) const override {
    const Vec3d oc = o - c_;
    const double b = oc.dot(d), c = oc.squaredNorm() - r_ * r_;
    const double disc = b * b - c;
    if (disc < 0) return kNoHit;
    const double s = std::sqrt(disc);
    const double t0 = -b - s, t1 = -b + s;
    if (t0 > 1e-9) return t0;
    return t1 > 1e-9 ? t1 : kNoHit;
  }

 private:
  Vec3d c_;
  double r_;
};

/// Oriented box: centre, rotation (columns = box axes), half extents.
class BoxShape : public Shape {
 public:
  BoxShape(const Vec3d& c, const Mat3d& rotation, const Vec3d& half, std::uint32_t label)
      : Shape(label), c_(c), r_(rotation), h_(half) {}
  double intersect(const Vec3d& o, const Vec3d& d) const override {
    const Vec3d lo = r_.transpose() * (o - c_), ld = r_.transpose() * d;
    double t_near = -kNoHit, t_far = kNoHit;
    for (int i = 0; i < 3; ++i) {
      if (std::abs(ld[i]) < 1e-12) {
        if (std::abs(lo[i]) > h_[i]) return kNoHit;
        continue;
      }
      double a = (-h_[i] - lo[i]) / ld[i], b = (h_[i] - lo[i]) / ld[i];
      if (a > b) std::swap(a, b);
      t_near = std::max(t_near, a);
      t_far = std::min(t_far, b);
    }
    if (t_near > t_far) return kNoHit;
    if (t_near > 1e-9) return t_near;
    return t_far > 1e-9 ? t_far : kNoHit;
  }

 private:
  Vec3d c_;
  Mat3d r_;
  Vec3d h_;
};

/// Capped cylinder: centre of the axis segment, axis direction, radius, half length.
class CylinderShape : public Shape {
 public:
  CylinderShape(const Vec3d& c, const Vec3d& axis, double radius, double half_length, std::uint32_t label)
      : Shape(label), c_(c), r_(frame_with_z(axis)), radius_(radius), hl_(half_length) {}
  double intersect(const Vec3d& o, const Vec3d& d) const override {
    const Vec3d lo = r_.transpose() * (o - c_), ld = r_.transpose() * d;
    double best = kNoHit;
    // Side: (x, y) on the circle, |z| <= hl.
    const double a = ld.x() * ld.x() + ld.y() * ld.y();
    if (a > 1e-14) {
      const double b = lo.x() * ld.x() + lo.y() * ld.y();
      const double c = lo.x() * lo.x() + lo.y() * lo.y() - radius_ * radius_;
      const double disc = b * b - a * c;
      if (disc >= 0) {
        const double s = std::sqrt(disc);
        for (double t : {(-b - s) / a, (-b + s) / a}) {
          if (t > 1e-9 && t < best && std::abs(lo.z() + t * ld.z()) <= hl_) best = t;
        }
      }
    }
    // Caps.
    if (std::abs(ld.z()) > 1e-12) {
      for (double zc : {-hl_, hl_}) {
        const double t = (zc - lo.z()) / ld.z();
        const Vec3d q = lo + t * ld;
        if (t > 1e-9 && t < best && q.x() * q.x() + q.y() * q.y() <= radius_ * radius_) best = t;
      }
    }
    return best;
  }

 private:
  Vec3d c_;
  Mat3d r_;
  double radius_, hl_;
};

/// Torus: centre, axis (normal of the ring's plane), ring radius R, tube radius a.
/// Sphere tracing on the exact signed distance, started at the bounding sphere.
class TorusShape : public Shape {
 public:
  TorusShape(const Vec3d& c, const Vec3d& axis, double ring_radius, double tube_radius, std::uint32_t label)
      : Shape(label), c_(c), r_(frame_with_z(axis)), big_(ring_radius), small_(tube_radius) {}
  double intersect(const Vec3d& o, const Vec3d& d) const override {
    const Vec3d lo = r_.transpose() * (o - c_), ld = r_.transpose() * d;
    const double bound = big_ + small_;
    const double b = lo.dot(ld), c = lo.squaredNorm() - bound * bound;
    const double disc = b * b - c;
    if (disc < 0) return kNoHit;
    double t = std::max(0.0, -b - std::sqrt(disc));
    const double t_end = -b + std::sqrt(disc);
    for (int i = 0; i < 400 && t <= t_end; ++i) {
      const double s = sdf(lo + t * ld);
      if (s < 1e-7) return t;
      t += s;
    }
    return kNoHit;
  }

 private:
  double sdf(const Vec3d& p) const {
    const double q = std::sqrt(p.x() * p.x() + p.y() * p.y()) - big_;
    return std::sqrt(q * q + p.z() * p.z()) - small_;
  }
  Vec3d c_;
  Mat3d r_;
  double big_, small_;
};

struct NoiseModel {
  double sigma_at_1m = 0.0;       ///< depth noise along the ray: sigma = sigma_at_1m * z^2 [m]
  double dropout = 0.0;           ///< fraction of returns replaced by NaN
  double outlier_fraction = 0.0;  ///< fraction of returns moved to a random depth in front of the surface
  double max_range = 6.0;         ///< no return beyond this depth [m]
  std::uint64_t seed = 1;
};

/// A scene of shapes rendered by a pinhole camera at the origin looking down +z.
class Scene {
 public:
  explicit Scene(PinholeIntrinsics k = PinholeIntrinsics::kinect_vga()) : k_(k) {}

  Scene& plane(const Vec3d& p, const Vec3d& n, std::uint32_t label) { return add<PlaneShape>(p, n, label); }
  Scene& rectangle(const Vec3d& c, const Vec3d& n, const Vec3d& u, double hu, double hv, std::uint32_t label) {
    return add<RectangleShape>(c, n, u, hu, hv, label);
  }
  Scene& sphere(const Vec3d& c, double r, std::uint32_t label) { return add<SphereShape>(c, r, label); }
  Scene& box(const Vec3d& c, const Mat3d& rot, const Vec3d& half, std::uint32_t label) {
    return add<BoxShape>(c, rot, half, label);
  }
  Scene& cylinder(const Vec3d& c, const Vec3d& axis, double r, double half_length, std::uint32_t label) {
    return add<CylinderShape>(c, axis, r, half_length, label);
  }
  Scene& torus(const Vec3d& c, const Vec3d& axis, double ring, double tube, std::uint32_t label) {
    return add<TorusShape>(c, axis, ring, tube, label);
  }

  const PinholeIntrinsics& intrinsics() const { return k_; }

  /// Renders the scene: labels hold the label of the shape each pixel sees
  /// (0 for no return); the cloud carries the intrinsics.
  OrganizedCloud render(const NoiseModel& noise = {}) const {
    OrganizedCloud cloud(k_.width, k_.height);
    cloud.labels.assign(cloud.size(), 0u);
    cloud.intrinsics = k_;
    std::mt19937_64 rng(noise.seed);
    std::normal_distribution<double> gauss(0.0, 1.0);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    for (int v = 0; v < k_.height; ++v) {
      for (int u = 0; u < k_.width; ++u) {
        const Vec3d ray = k_.ray<double>(u, v);
        double best = kNoHit;
        std::uint32_t label = 0;
        for (const auto& s : shapes_) {
          const double t = s->intersect(Vec3d::Zero(), ray);
          if (t < best) {
            best = t;
            label = s->label();
          }
        }
        if (best == kNoHit) continue;
        Vec3d p = best * ray;
        if (p.z() > noise.max_range) continue;
        if (noise.dropout > 0 && uni(rng) < noise.dropout) continue;
        const double z = p.z();
        double range = best + noise.sigma_at_1m * z * z * gauss(rng);
        if (noise.outlier_fraction > 0 && uni(rng) < noise.outlier_fraction) {
          range = best * (0.3 + 0.65 * uni(rng));
          label = 0;
        }
        p = range * ray;
        cloud.at(u, v) = p.cast<float>();
        cloud.labels[cloud.index(u, v)] = label;
      }
    }
    return cloud;
  }

 private:
  template <typename T, typename... Args>
  Scene& add(Args&&... args) {
    shapes_.push_back(std::make_unique<T>(std::forward<Args>(args)...));
    return *this;
  }
  PinholeIntrinsics k_;
  std::vector<std::unique_ptr<Shape>> shapes_;
};

/// A valve: a torus ring on the wall plane (axis = the wall normal pointing to
/// the sensor), with three spokes, a hub and a stem back to the wall.
inline void add_valve(Scene& scene, const Vec3d& centre, const Vec3d& normal_to_sensor, double ring_radius,
                      double tube_radius, double stem_length, std::uint32_t label) {
  const Vec3d n = normal_to_sensor.normalized();
  scene.torus(centre, n, ring_radius, tube_radius, label);
  const Mat3d f = frame_with_z(n);
  const double spoke_r = 0.6 * tube_radius;
  for (int i = 0; i < 3; ++i) {
    const double a = 2.0 * kPi<double> * i / 3.0 + 0.3;
    const Vec3d dir = std::cos(a) * f.col(0) + std::sin(a) * f.col(1);
    scene.cylinder(centre + 0.5 * ring_radius * dir, dir, spoke_r, 0.5 * ring_radius, label);
  }
  const double hub = std::clamp(0.2 * ring_radius, 0.012, 0.04);  // as real hand wheels (and cpatch::sim)
  scene.cylinder(centre, n, hub, 1.2 * tube_radius, label);                                       // hub
  scene.cylinder(centre - 0.5 * stem_length * n, n, 0.8 * tube_radius, 0.5 * stem_length, label);  // stem
}

}  // namespace cpatch::testing
