#pragma once
// Test fixture: table-top scenes in the mOSD style (camera above and in front
// of a table; ground-truth labels 1 = table, 20, 30, ... = objects).

#include "cloud/synthetic_scene.hpp"

namespace cpatch::testing {

/// A table plane seen like the mOSD frames (normal (0, -0.8, -0.6), ~0.6 m
/// below-ahead of the camera) and helpers to put objects on it.
struct Table {
  Vec3d origin{0.0, 0.12, 1.0};
  Vec3d normal = Vec3d(0, -0.8, -0.6).normalized();  ///< up, toward the camera
  Vec3d e1 = Vec3d::UnitX();
  Vec3d e2 = normal.cross(Vec3d::UnitX()).normalized();

  /// The point at table coordinates (a, b) and height h.
  Vec3d at(double a, double b, double h = 0) const { return origin + a * e1 + b * e2 + h * normal; }
  Mat3d frame(double yaw = 0) const {
    const Vec3d x = std::cos(yaw) * e1 + std::sin(yaw) * e2;
    Mat3d r;
    r.col(0) = x;
    r.col(1) = normal.cross(x);
    r.col(2) = normal;
    return r;
  }
  void add_to(Scene& s, std::uint32_t label = 1) const { s.rectangle(origin, normal, e1, 0.6, 0.5, label); }
  void box(Scene& s, double a, double b, Vec3d half, double yaw, std::uint32_t label, double base = 0) const {
    s.box(at(a, b, base + half.z()), frame(yaw), half, label);
  }
  void sphere(Scene& s, double a, double b, double r, std::uint32_t label) const { s.sphere(at(a, b, r), r, label); }
  void cylinder(Scene& s, double a, double b, double r, double height, std::uint32_t label) const {
    s.cylinder(at(a, b, height / 2), normal, r, height / 2, label);
  }
};

/// Three separate objects on a table, mOSD-like noise.
inline OrganizedCloud three_objects_scene(std::uint64_t seed = 1, double noise = 0.0015) {
  Scene s;
  Table t;
  t.add_to(s);
  t.box(s, -0.2, 0.0, {0.06, 0.04, 0.05}, 0.3, 20);
  t.sphere(s, 0.0, 0.1, 0.06, 30);
  t.cylinder(s, 0.2, -0.05, 0.04, 0.12, 40);
  return s.render(NoiseModel{noise, 0.01, 0.0, 6.0, seed});
}

/// A small box standing on a larger box: touching objects (mOSD learn17).
inline OrganizedCloud stacked_boxes_scene(std::uint64_t seed = 1, double noise = 0.0015) {
  Scene s;
  Table t;
  t.add_to(s);
  t.box(s, 0.0, 0.0, {0.12, 0.10, 0.03}, 0.2, 20);
  t.box(s, 0.01, 0.03, {0.05, 0.04, 0.04}, 0.5, 30, 0.06);
  return s.render(NoiseModel{noise, 0.01, 0.0, 6.0, seed});
}

}  // namespace cpatch::testing
