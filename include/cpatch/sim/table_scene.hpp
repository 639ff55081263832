#pragma once
/// \file
/// A table with things on it, for the generic-object task and the
/// plane + clusters detector: mugs (open, with a wall thickness, an inside
/// and a handle), cans, boxes and bowls (spherical shells), placed without
/// overlap at random yaw on the table top, in front of a wall.
///
/// World frame: z up, floor z = 0; the wall is y = 0 facing +y; the table
/// top is the rectangle |x| <= table_width_m / 2, |y - table_y| <=
/// table_depth_m / 2 at height table_height_m, with table_y = 0.3 +
/// table_depth_m / 2. Each object's frame: origin at the centre of its
/// footprint on the table top, z up. Labels: table top kLabelTableTop, legs
/// kLabelTableLegs, objects from 20 (mug parts: body 0, handle 1; bowl:
/// shell 0). Deterministic from `seed`.

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "cpatch/sim/poses.hpp"
#include "cpatch/sim/random.hpp"
#include "cpatch/sim/scene.hpp"
#include "cpatch/sim/valve_scene.hpp"

namespace cpatch::sim {

struct TableSceneOptions {
  std::uint64_t seed = 1;
  int mug_count = 2;              ///< [0, 8] each
  int can_count = 1;
  int box_count = 2;
  int bowl_count = 1;
  double table_width_m = 1.2;     ///< along x, [0.5, 3]
  double table_depth_m = 0.8;     ///< along y, [0.4, 2]
  double table_height_m = 0.75;   ///< [0.3, 1.2]
  double sensor_distance_m = 1.1; ///< default viewpoint: from the table centre [m]
  double sensor_elevation_deg = 40.0;  ///< default viewpoint: angle above the table plane, [5, 85]
  double sensor_yaw_deg = 10.0;   ///< default viewpoint: around the vertical, 0 = facing the wall

  bool validate(std::string* why = nullptr) const {
    const char* t = "TableSceneOptions";
    const std::pair<const char*, int> counts[] = {
        {"mug_count", mug_count}, {"can_count", can_count}, {"box_count", box_count}, {"bowl_count", bowl_count}};
    for (const auto& [name, n] : counts) {
      if (n < 0 || n > 8) return detail::field_error(why, t, name, n, "in [0, 8]");
    }
    if (!(table_width_m >= 0.5 && table_width_m <= 3.0))
      return detail::field_error(why, t, "table_width_m", table_width_m, "in [0.5, 3]");
    if (!(table_depth_m >= 0.4 && table_depth_m <= 2.0))
      return detail::field_error(why, t, "table_depth_m", table_depth_m, "in [0.4, 2]");
    if (!(table_height_m >= 0.3 && table_height_m <= 1.2))
      return detail::field_error(why, t, "table_height_m", table_height_m, "in [0.3, 1.2]");
    if (!(sensor_distance_m >= 0.5 && sensor_distance_m <= 5.0))
      return detail::field_error(why, t, "sensor_distance_m", sensor_distance_m, "in [0.5, 5]");
    if (!(sensor_elevation_deg >= 5.0 && sensor_elevation_deg <= 85.0))
      return detail::field_error(why, t, "sensor_elevation_deg", sensor_elevation_deg, "in [5, 85]");
    if (!(std::isfinite(sensor_yaw_deg) && std::abs(sensor_yaw_deg) <= 80.0))
      return detail::field_error(why, t, "sensor_yaw_deg", sensor_yaw_deg, "in [-80, 80]");
    return true;
  }
  double table_y() const { return 0.3 + 0.5 * table_depth_m; }
};

namespace detail {

constexpr Rgb kObjectColors[] = {{{230, 230, 225}}, {{40, 90, 170}}, {{190, 40, 40}},  {{60, 150, 70}},
                                 {{230, 170, 40}},  {{120, 70, 150}}, {{90, 90, 90}}, {{200, 120, 90}}};

/// A mug standing at T (origin at the bottom centre, z up): outer and inner
/// walls, rim, inner bottom, and a half-torus handle on local +x.
inline void add_mug(Scene* scene, std::size_t obj, const RigidTransformd& T, double radius, double height, Rgb c) {
  const double wall = 0.004, bottom = 0.006;
  const auto at = [&](double z) { return RigidTransformd{T.rotation, T * Vec3d(0.0, 0.0, z)}; };
  scene->add_part(obj, 0, Cylinder{radius, 0.5 * height, true, false}, at(0.5 * height), c);
  scene->add_part(obj, 0, Cylinder{radius - wall, 0.5 * (height - bottom), false, false},
                  at(bottom + 0.5 * (height - bottom)), c);
  scene->add_part(obj, 0, Disk{radius, radius - wall}, at(height), c);
  scene->add_part(obj, 0, Disk{radius - wall, 0.0}, at(bottom), c);
  // Handle: torus frame x = mug z (up), y = mug x (outward), z = mug y; the
  // half sweep from +x through +y to -x bulges outward.
  const double hr = 0.32 * height, tube = 0.006;
  Mat3d Rh;
  Rh.col(0) = T.rotation.col(2);
  Rh.col(1) = T.rotation.col(0);
  Rh.col(2) = T.rotation.col(1);
  scene->add_part(obj, 1, Torus{hr, tube, kPi<double>}, {Rh, T * Vec3d(radius - 0.5 * tube, 0.0, 0.5 * height)}, c);
  scene->objects[obj].sizes = {{"radius_m", radius}, {"height_m", height}, {"wall_m", wall}};
}

/// A bowl resting at T: a spherical shell of outer radius rho cut at depth,
/// with its rim.
inline void add_bowl(Scene* scene, std::size_t obj, const RigidTransformd& T, double rho, double depth, Rgb c) {
  const double wall = 0.005, cut = depth - rho;  // cut height relative to the sphere centre
  const RigidTransformd Tc{T.rotation, T * Vec3d(0.0, 0.0, rho)};
  scene->add_part(obj, 0, SphericalCap{rho, cut}, Tc, c);
  scene->add_part(obj, 0, SphericalCap{rho - wall, cut}, Tc, c);
  const double outer = std::sqrt(rho * rho - cut * cut), inner = std::sqrt((rho - wall) * (rho - wall) - cut * cut);
  scene->add_part(obj, 0, Disk{outer, inner}, {T.rotation, T * Vec3d(0.0, 0.0, depth)}, c);
  scene->objects[obj].sizes = {{"radius_m", rho}, {"depth_m", depth}, {"rim_radius_m", outer}};
}

/// The table top and four legs as background.
inline void add_table(Scene* scene, const TableSceneOptions& o) {
  const double w = o.table_width_m, d = o.table_depth_m, h = o.table_height_m, y = o.table_y(), top = 0.03;
  const RigidTransformd T_top = translation(Vec3d(0.0, y, h - 0.5 * top));
  const std::size_t t = scene->add_background("table_top", ObjectKind::kTable, kLabelTableTop,
                                              translation(Vec3d(0.0, y, h)));
  scene->add_part(t, 0, Box{Vec3d(0.5 * w, 0.5 * d, 0.5 * top)}, T_top, {{150, 110, 70}});
  scene->objects[t].sizes = {{"width_m", w}, {"depth_m", d}, {"height_m", h}};
  const std::size_t legs = scene->add_background("table_legs", ObjectKind::kTable, kLabelTableLegs,
                                                 translation(Vec3d(0.0, y, 0.0)));
  for (const double sx : {-1.0, 1.0}) {
    for (const double sy : {-1.0, 1.0}) {
      const Vec3d c(sx * (0.5 * w - 0.05), y + sy * (0.5 * d - 0.05), 0.5 * (h - top));
      scene->add_part(legs, 0, Box{Vec3d(0.02, 0.02, 0.5 * (h - top))}, translation(c), {{110, 80, 50}});
    }
  }
}

/// A free spot for a footprint of radius r on the table top, or false.
inline bool place_on_table(const TableSceneOptions& o, double r, std::vector<Vec3d>* used, Rng& rng, Vec3d* at) {
  const double hx = 0.5 * o.table_width_m - r - 0.02, hy = 0.5 * o.table_depth_m - r - 0.02;
  if (hx <= 0.0 || hy <= 0.0) return false;
  for (int attempt = 0; attempt < 40; ++attempt) {
    const Vec3d p(rng.uniform(-hx, hx), o.table_y() + rng.uniform(-hy, hy), r);
    bool free = true;
    for (const Vec3d& u : *used) free = free && std::hypot(p.x() - u.x(), p.y() - u.y()) > r + u.z() + 0.01;
    if (!free) continue;
    used->push_back(p);
    *at = Vec3d(p.x(), p.y(), o.table_height_m);
    return true;
  }
  return false;
}

/// One object of `kind` (0 mug, 1 can, 2 box, 3 bowl) with random size and yaw.
inline void add_table_object(Scene* scene, const TableSceneOptions& o, int kind, int k, std::vector<Vec3d>* used,
                             Rng& rng) {
  static const char* kNames[] = {"mug_", "can_", "box_", "bowl_"};
  static const ObjectKind kKinds[] = {ObjectKind::kMug, ObjectKind::kCan, ObjectKind::kBox, ObjectKind::kBowl};
  const double radius = kind == 0 ? rng.uniform(0.035, 0.05) : kind == 1 ? rng.uniform(0.028, 0.04)
                                                            : kind == 2 ? rng.uniform(0.03, 0.1) : rng.uniform(0.07, 0.12);
  const double a = rng.uniform(0.03, 0.1), height = rng.uniform(0.05, 0.2), yaw = rng.uniform(0.0, 2.0 * kPi<double>);
  const Rgb color = kObjectColors[rng.uniform_int(0, 7)];
  const double footprint = kind == 0 ? radius + 0.04 : kind == 2 ? std::hypot(radius, a) : radius;
  Vec3d at;
  if (!place_on_table(o, footprint, used, rng, &at)) return;
  const RigidTransformd T{rotation_about(Vec3d::UnitZ(), yaw), at};
  const std::size_t obj = scene->add_object(kNames[kind] + std::to_string(k), kKinds[kind], T);
  if (kind == 0) {
    add_mug(scene, obj, T, radius, 2.2 * radius + 0.02, color);
  } else if (kind == 1) {
    const double h = 3.6 * radius;
    scene->add_part(obj, 0, Cylinder{radius, 0.5 * h, true, true}, {T.rotation, T * Vec3d(0, 0, 0.5 * h)}, color);
    scene->objects[obj].sizes = {{"radius_m", radius}, {"height_m", h}};
  } else if (kind == 2) {
    const Vec3d half(radius, a, 0.5 * height);
    scene->add_part(obj, 0, Box{half}, {T.rotation, T * Vec3d(0, 0, half.z())}, color);
    scene->objects[obj].sizes = {{"size_x_m", 2 * half.x()}, {"size_y_m", 2 * half.y()}, {"size_z_m", 2 * half.z()}};
  } else {
    add_bowl(scene, obj, T, radius, rng.uniform(0.45, 0.6) * radius, color);
  }
}

}  // namespace detail

/// Builds the table scene; kInvalidOptions names the bad field.
inline SceneResult make_table_scene(const TableSceneOptions& o) {
  std::string why;
  if (!o.validate(&why)) return scene_error(why);
  SceneResult result;
  Scene& scene = result.scene;
  scene.name = "table";
  Rng rng(o.seed);
  detail::add_wall_and_floor(&scene, 6.0, 3.0, true, {{200, 200, 195}}, {{120, 115, 110}});
  detail::add_table(&scene, o);
  std::vector<Vec3d> used;
  const int counts[] = {o.mug_count, o.can_count, o.box_count, o.bowl_count};
  int k = 0;
  for (int kind = 0; kind < 4; ++kind) {
    for (int i = 0; i < counts[kind]; ++i) detail::add_table_object(&scene, o, kind, k++, &used, rng);
  }
  const Vec3d centre(0.0, o.table_y(), o.table_height_m);
  scene.T_world_sensor_default =
      orbit_view(centre, Vec3d::UnitY(), o.sensor_distance_m, o.sensor_yaw_deg, o.sensor_elevation_deg);
  return result;
}

}  // namespace cpatch::sim
