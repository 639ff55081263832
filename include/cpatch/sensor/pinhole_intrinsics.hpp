#pragma once
/// \file
/// Pinhole camera intrinsics of a range sensor's organized grid.
///
/// Sensor frame: x right, y down, z forward (optical axis), metres. Pixel
/// (u, v) has column u and row v; the point at depth z projects to
/// u = fx x / z + cx, v = fy y / z + cy.

#include <cmath>
#include <string>

#include "cpatch/core/types.hpp"

namespace cpatch {

struct PinholeIntrinsics {
  double fx = 525.0;  ///< focal length along u [px]
  double fy = 525.0;  ///< focal length along v [px]
  double cx = 319.5;  ///< principal point column [px]
  double cy = 239.5;  ///< principal point row [px]
  int width = 640;    ///< grid columns
  int height = 480;   ///< grid rows

  /// A Kinect-class 640x480 depth camera (the OpenNI defaults PCL uses).
  static PinholeIntrinsics kinect_vga() { return {}; }

  /// False (with the reason in `why`) when a field is out of range.
  bool validate(std::string* why = nullptr) const {
    auto fail = [&](const std::string& m) {
      if (why) *why = m;
      return false;
    };
    if (!(std::isfinite(fx) && fx > 0)) return fail("intrinsics fx must be finite and > 0, got " + std::to_string(fx));
    if (!(std::isfinite(fy) && fy > 0)) return fail("intrinsics fy must be finite and > 0, got " + std::to_string(fy));
    if (!std::isfinite(cx) || !std::isfinite(cy)) {
      return fail("intrinsics principal point must be finite, got (" + std::to_string(cx) + ", " + std::to_string(cy) + ")");
    }
    if (width <= 0 || height <= 0) {
      return fail("intrinsics size must be positive, got " + std::to_string(width) + "x" + std::to_string(height));
    }
    return true;
  }

  /// Pixel coordinates of a sensor-frame point (z > 0 required).
  template <typename S>
  Vec2<S> project(const Vec3<S>& p) const {
    return {S(fx) * p.x() / p.z() + S(cx), S(fy) * p.y() / p.z() + S(cy)};
  }
  /// The sensor-frame point at pixel (u, v) and depth z (along the optical axis).
  template <typename S>
  Vec3<S> back_project(S u, S v, S z) const {
    return {(u - S(cx)) * z / S(fx), (v - S(cy)) * z / S(fy), z};
  }
  /// Unit viewing ray through pixel (u, v).
  template <typename S>
  Vec3<S> ray(S u, S v) const {
    return Vec3<S>((u - S(cx)) / S(fx), (v - S(cy)) / S(fy), S(1)).normalized();
  }
};

}  // namespace cpatch
