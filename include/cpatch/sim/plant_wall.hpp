#pragma once
/// \file
/// The hard case: a plant wall. Valves on pipes (with a valve body, flanges
/// and brackets) or on the wall, axes tilted, rings partly hidden behind a
/// bar or pipe running in front, spinner knobs on rings, and distractors:
/// spheres, junction boxes, round gauges (solid disks of a valve's size),
/// pipe elbows (quarter tori: partial circles) and extra pipe runs. Render
/// it with DepthNoiseOptions::harsh() for the noise to match.
///
/// World frame as in valve_scene.hpp: wall y = 0 facing +y, floor z = 0,
/// z up. Valves are the first foreground objects (valve k: labels
/// 10 (k + 2) + part, ring 10 (k + 2)); everything is deterministic from
/// `seed` (sim::Rng).

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "cpatch/sim/poses.hpp"
#include "cpatch/sim/random.hpp"
#include "cpatch/sim/scene.hpp"
#include "cpatch/sim/valve_model.hpp"
#include "cpatch/sim/valve_scene.hpp"

namespace cpatch::sim {

struct PlantWallOptions {
  std::uint64_t seed = 1;
  int valve_count = 2;                   ///< [1, 4]
  double min_outer_radius_m = 0.07;      ///< valve radius range (centre to outside of the ring)
  double max_outer_radius_m = 0.20;
  double min_ring_thickness_m = 0.03;    ///< ring thickness 2 r range
  double max_ring_thickness_m = 0.05;
  double max_tilt_deg = 30.0;            ///< valve axes tilt up to this from the wall normal, [0, 45]
  double pipe_mount_probability = 0.6;   ///< a valve sits on a pipe (else its stem enters the wall)
  double occluder_probability = 0.6;     ///< a bar or pipe runs in front of a valve's ring
  double knob_probability = 0.4;         ///< a spinner knob stands on a valve's ring
  int distractor_count = 8;              ///< spheres, boxes, gauges, elbows, [0, 30]
  int extra_pipe_runs = 2;               ///< horizontal pipe runs without valves, [0, 6]
  double wall_width_m = 4.0;
  double wall_height_m = 3.0;
  double sensor_distance_m = 1.8;        ///< default viewpoint, from the wall centre line

  bool validate(std::string* why = nullptr) const {
    const char* t = "PlantWallOptions";
    if (valve_count < 1 || valve_count > 4) return detail::field_error(why, t, "valve_count", valve_count, "in [1, 4]");
    if (!(min_outer_radius_m >= 0.04 && min_outer_radius_m <= max_outer_radius_m))
      return detail::field_error(why, t, "min_outer_radius_m", min_outer_radius_m, ">= 0.04 and <= max_outer_radius_m");
    if (!(max_outer_radius_m <= 0.35)) return detail::field_error(why, t, "max_outer_radius_m", max_outer_radius_m, "<= 0.35");
    if (!(min_ring_thickness_m >= 0.01 && min_ring_thickness_m <= max_ring_thickness_m))
      return detail::field_error(why, t, "min_ring_thickness_m", min_ring_thickness_m,
                                 ">= 0.01 and <= max_ring_thickness_m");
    if (!(max_ring_thickness_m <= 0.8 * min_outer_radius_m))
      return detail::field_error(why, t, "max_ring_thickness_m", max_ring_thickness_m,
                                 "<= 0.8 min_outer_radius_m = " + detail::number(0.8 * min_outer_radius_m));
    if (!(max_tilt_deg >= 0.0 && max_tilt_deg <= 45.0))
      return detail::field_error(why, t, "max_tilt_deg", max_tilt_deg, "in [0, 45]");
    auto prob = [](double p) { return p >= 0.0 && p <= 1.0; };
    if (!prob(pipe_mount_probability))
      return detail::field_error(why, t, "pipe_mount_probability", pipe_mount_probability, "in [0, 1]");
    if (!prob(occluder_probability))
      return detail::field_error(why, t, "occluder_probability", occluder_probability, "in [0, 1]");
    if (!prob(knob_probability)) return detail::field_error(why, t, "knob_probability", knob_probability, "in [0, 1]");
    if (distractor_count < 0 || distractor_count > 30)
      return detail::field_error(why, t, "distractor_count", distractor_count, "in [0, 30]");
    if (extra_pipe_runs < 0 || extra_pipe_runs > 6)
      return detail::field_error(why, t, "extra_pipe_runs", extra_pipe_runs, "in [0, 6]");
    if (!(wall_width_m >= 2.0 && wall_width_m <= 50.0))
      return detail::field_error(why, t, "wall_width_m", wall_width_m, "in [2, 50]");
    if (!(wall_height_m >= 2.0 && wall_height_m <= 20.0))
      return detail::field_error(why, t, "wall_height_m", wall_height_m, "in [2, 20]");
    if (!(sensor_distance_m >= 0.5 && sensor_distance_m <= 6.0))
      return detail::field_error(why, t, "sensor_distance_m", sensor_distance_m, "in [0.5, 6]");
    return true;
  }
};

namespace detail {

/// What is already on the wall, seen along y: discs (x, z, radius) and
/// horizontal bands (z, half height) that new things must not overlap.
struct Footprints {
  std::vector<Vec3d> discs;
  std::vector<Vec2<double>> bands;
  bool free(double x, double z, double r) const {
    for (const Vec3d& d : discs) {
      if (std::hypot(x - d.x(), z - d.y()) < r + d.z()) return false;
    }
    for (const Vec2<double>& b : bands) {
      if (std::abs(z - b.x()) < r + b.y()) return false;
    }
    return true;
  }
  /// True when a band across the whole wall at height z fits.
  bool band_free(double z, double half) const {
    for (const Vec3d& d : discs) {
      if (std::abs(z - d.y()) < half + d.z()) return false;
    }
    for (const Vec2<double>& b : bands) {
      if (std::abs(z - b.x()) < half + b.y()) return false;
    }
    return true;
  }
  void add(double x, double z, double r) { discs.emplace_back(x, z, r); }
  void add_band(double z, double half) { bands.emplace_back(z, half); }
};

constexpr Rgb kSteel{{160, 162, 165}}, kPaintedPipe{{60, 110, 160}}, kBracketGrey{{90, 90, 90}};
constexpr Rgb kValveColors[] = {{{200, 30, 30}}, {{30, 30, 30}}, {{220, 180, 20}}, {{30, 130, 60}}};

/// A horizontal pipe along x from x0 to x1 at height z, its surface
/// `standoff` off the wall, with brackets to the wall every ~0.9 m and, when
/// `elbows`, quarter-torus elbows at both ends turning into the wall.
inline std::size_t add_pipe(Scene* scene, const std::string& name, double x0, double x1, double z, double radius,
                            double standoff, bool elbows, Rgb color) {
  const double y = standoff + radius, len = x1 - x0;
  const RigidTransformd T_world_pipe = pose_z_along(Vec3d(0.5 * (x0 + x1), y, z), Vec3d::UnitX(), Vec3d::UnitZ());
  const std::size_t obj = scene->add_object(name, ObjectKind::kPipe, T_world_pipe);
  scene->add_part(obj, 0, Cylinder{radius, 0.5 * len, false, false}, T_world_pipe, color);
  const int brackets = std::max(1, static_cast<int>(len / 0.9));
  for (int i = 0; i < brackets; ++i) {
    const double x = x0 + len * (i + 0.5) / brackets;
    scene->add_part(obj, 2, Box{Vec3d(0.02, 0.5 * standoff + 0.005, 0.8 * radius)},
                    translation(Vec3d(x, 0.5 * standoff, z)), kBracketGrey);
  }
  if (elbows) {
    // Bend radius y, centred on the wall: the arc runs from the pipe's end
    // (heading along x) to the wall (heading into it).
    Mat3d right, left;
    right << 1, 0, 0, 0, 1, 0, 0, 0, 1;
    left << -1, 0, 0, 0, 1, 0, 0, 0, -1;
    const Torus elbow{y, radius, 0.5 * kPi<double>};
    scene->add_part(obj, 5, elbow, {right, Vec3d(x1, 0.0, z)}, color);
    scene->add_part(obj, 5, elbow, {left, Vec3d(x0, 0.0, z)}, color);
  }
  scene->objects[obj].sizes = {{"radius_m", radius}, {"length_m", len}, {"standoff_m", standoff}};
  return obj;
}

/// A random valve wheel of the configured size range.
inline ValveOptions random_valve(const PlantWallOptions& o, Rng& rng) {
  ValveOptions v = ValveOptions::from_outer_radius(rng.uniform(o.min_outer_radius_m, o.max_outer_radius_m),
                                                   rng.uniform(o.min_ring_thickness_m, o.max_ring_thickness_m));
  v.spoke_count = rng.uniform_int(3, 5);
  v.spoke_phase_rad = rng.uniform(0.0, 2.0 * kPi<double>);
  v.dish_m = rng.uniform(-1.0, 0.4) * v.tube_radius_m;
  v.ring_color = kValveColors[rng.uniform_int(0, 3)];
  if (rng.bernoulli(o.knob_probability)) {
    v.knob_count = 1;
    v.knob_radius_m = std::min(0.015, 0.8 * v.tube_radius_m);
    v.knob_length_m = rng.uniform(0.05, 0.09);
    v.knob_phase_rad = rng.uniform(0.0, 2.0 * kPi<double>);
  }
  return v;
}

/// The wall normal +y tilted by up to max_tilt_deg in a random direction.
inline Vec3d random_axis(double max_tilt_deg, Rng& rng) {
  const double tilt = rng.uniform(0.0, max_tilt_deg) * kPi<double> / 180.0;
  const double az = rng.uniform(0.0, 2.0 * kPi<double>);
  return Vec3d(std::sin(tilt) * std::cos(az), std::cos(tilt), std::sin(tilt) * std::sin(az));
}

/// Where and how one valve is mounted (decided before anything is added,
/// so the valves are the first foreground objects).
struct ValvePlan {
  ValveOptions valve;
  Vec3d axis = Vec3d::UnitY();
  double x = 0.0, z = 0.0;           // where the mount meets the wall / pipe
  double slot_x0 = 0.0, slot_x1 = 0.0;
  bool on_pipe = false;
  double pipe_radius = 0.0, pipe_standoff = 0.0, bonnet = 0.0;
  Vec3d centre = Vec3d::Zero();      // wheel centre
};

inline ValvePlan plan_valve(const PlantWallOptions& o, int k, Rng& rng) {
  ValvePlan p;
  p.valve = random_valve(o, rng);
  p.axis = random_axis(o.max_tilt_deg, rng);
  const double span = std::min(o.wall_width_m - 0.8, 0.9 * o.valve_count), slot = span / o.valve_count;
  p.slot_x0 = -0.5 * span + k * slot;
  p.slot_x1 = p.slot_x0 + slot;
  p.x = 0.5 * (p.slot_x0 + p.slot_x1) + rng.uniform(-0.15, 0.15) * slot;
  p.z = rng.uniform(0.85, 1.55);
  p.on_pipe = rng.bernoulli(o.pipe_mount_probability);
  const double outer = p.valve.ring_radius_m + p.valve.tube_radius_m;
  // Keep the tilted ring clear of the wall or the pipe behind it.
  const double clearance = outer * std::sqrt(std::max(0.0, 1.0 - p.axis.y() * p.axis.y())) + 0.03;
  if (p.on_pipe) {
    p.pipe_radius = rng.uniform(0.03, 0.06);
    p.pipe_standoff = rng.uniform(0.06, 0.15);
    p.bonnet = 1.5 * p.pipe_radius + rng.uniform(0.04, 0.1) + clearance;
    const Vec3d body(p.x, p.pipe_standoff + p.pipe_radius, p.z);
    p.centre = body + (p.bonnet + p.valve.depth_behind_ring_m()) * p.axis;
  } else {
    p.valve.stem_length_m += clearance;
    p.centre = Vec3d(p.x, 0.0, p.z) + p.valve.depth_behind_ring_m() * p.axis;
  }
  // Run the stem on into the bonnet or the wall (behind the centre, which
  // stays put) so a tilted stem shows no gap.
  p.valve.stem_length_m += p.valve.stem_radius_m * std::tan(std::acos(std::min(1.0, p.axis.y()))) + 0.01;
  return p;
}

/// The valve body, flanges and bonnet on the pipe, or the packing gland on the wall.
inline void add_valve_mount(Scene* scene, int k, const ValvePlan& p, std::size_t valve_object) {
  if (!p.on_pipe) {
    const Vec3d wall_point(p.x, 0.0, p.z);
    scene->add_part(valve_object, kValveStem, Cylinder{2.2 * p.valve.stem_radius_m, 0.02, true, true},
                    pose_z_along(wall_point + 0.01 * Vec3d::UnitY(), Vec3d::UnitY()), kSteel);
    return;
  }
  const double rp = p.pipe_radius;
  // Elbows (bend radius = the pipe's axis distance from the wall) stay inside the slot.
  const double bend = p.pipe_standoff + rp;
  const double x0 = std::min(p.slot_x0 + 0.03 + bend, p.x - 2.5 * rp);
  const double x1 = std::max(p.slot_x1 - 0.03 - bend, p.x + 2.5 * rp);
  const std::size_t pipe = add_pipe(scene, "valve_pipe_" + std::to_string(k), x0, x1, p.z, rp, p.pipe_standoff, true,
                                    kPaintedPipe);
  const Vec3d body(p.x, p.pipe_standoff + rp, p.z);
  scene->add_part(pipe, 3, Sphere{1.5 * rp}, translation(body), kSteel);
  for (const double side : {-1.0, 1.0}) {
    scene->add_part(pipe, 1, Cylinder{1.8 * rp, 0.012, true, true},
                    pose_z_along(body + Vec3d(side * 1.9 * rp, 0.0, 0.0), Vec3d::UnitX()), kSteel);
  }
  add_rod(scene, pipe, 4, body, body + p.bonnet * p.axis, std::max(1.6 * p.valve.stem_radius_m, 0.5 * rp), kSteel);
}

/// A bar or pipe running the whole wall in front of a valve, offset so it
/// crosses part of the ring's image.
inline void add_occluder(Scene* scene, const PlantWallOptions& o, const ValvePlan& p, int k, Rng& rng) {
  const double outer = p.valve.ring_radius_m + p.valve.tube_radius_m;
  const bool vertical = rng.bernoulli(0.5), round = rng.bernoulli(0.5);
  const double half = rng.uniform(0.01, 0.03);
  const double front = p.centre.y() + outer + (p.valve.knob_count > 0 ? p.valve.knob_length_m : 0.0);
  const double y = front + rng.uniform(0.05, 0.2) + half;
  const double offset = rng.uniform(-0.6, 0.6) * outer;
  const double length = vertical ? o.wall_height_m : o.wall_width_m;
  const Vec3d centre = vertical ? Vec3d(p.centre.x() + offset, y, 0.5 * o.wall_height_m)
                                : Vec3d(0.0, y, p.centre.z() + offset);
  const Vec3d dir = vertical ? Vec3d::UnitZ() : Vec3d::UnitX();
  const RigidTransformd T = pose_z_along(centre, dir, Vec3d::UnitY());
  const std::size_t obj = scene->add_object("occluder_" + std::to_string(k), ObjectKind::kOccluder, T);
  if (round) {
    scene->add_part(obj, 0, Cylinder{half, 0.5 * length, false, false}, T, kPaintedPipe);
  } else {
    scene->add_part(obj, 0, Box{Vec3d(half, half, 0.5 * length)}, T, kBracketGrey);
  }
  for (const double end : {-0.4, 0.4}) {  // brackets back to the wall
    const Vec3d at = centre + end * length * dir;
    scene->add_part(obj, 1, Box{Vec3d(0.02, 0.5 * y, 0.02)}, translation(Vec3d(at.x(), 0.5 * y, at.z())),
                    kBracketGrey);
  }
  scene->objects[obj].sizes = {{"half_width_m", half}, {"length_m", length}, {"round", round ? 1.0 : 0.0}};
}

/// A sphere resting against the wall at (x, z).
inline void add_sphere_distractor(Scene* scene, const std::string& id, double x, double z, Rng& rng) {
  const double r = rng.uniform(0.04, 0.15);
  const std::size_t obj = scene->add_object("sphere_" + id, ObjectKind::kSphere, translation(Vec3d(x, r, z)));
  scene->add_part(obj, 0, Sphere{r}, translation(Vec3d(x, r, z)), {{190, 190, 60}});
  scene->objects[obj].sizes = {{"radius_m", r}};
}

/// A junction box on the wall, turned a little in the wall plane.
inline void add_box_distractor(Scene* scene, const std::string& id, double x, double z, Rng& rng) {
  const Vec3d h(rng.uniform(0.05, 0.2), rng.uniform(0.03, 0.12), rng.uniform(0.05, 0.2));
  const RigidTransformd T{rotation_about(Vec3d::UnitY(), rng.uniform(-0.3, 0.3)), Vec3d(x, h.y(), z)};
  const std::size_t obj = scene->add_object("box_" + id, ObjectKind::kBox, T);
  scene->add_part(obj, 0, Box{h}, T, {{140, 140, 150}});
  scene->objects[obj].sizes = {{"size_x_m", 2 * h.x()}, {"size_y_m", 2 * h.y()}, {"size_z_m", 2 * h.z()}};
}

/// A round gauge on a stem: a solid disk of a valve's size, a circle that
/// is not a ring. Object frame: the face centre, z = the face normal.
inline void add_gauge_distractor(Scene* scene, const std::string& id, double x, double z, Rng& rng) {
  const double r = rng.uniform(0.04, 0.1), depth = rng.uniform(0.03, 0.06), stem = rng.uniform(0.05, 0.2);
  const Vec3d n = random_axis(20.0, rng);
  const Vec3d back = Vec3d(x, 0.0, z) + stem * Vec3d::UnitY();
  const RigidTransformd T = pose_z_along(back + depth * n, n, Vec3d::UnitZ());
  const std::size_t obj = scene->add_object("gauge_" + id, ObjectKind::kGauge, T);
  add_rod(scene, obj, 2, Vec3d(x, -0.01, z), back, 0.01, kSteel);
  add_rod(scene, obj, 0, back, back + depth * n, r, kSteel);
  scene->add_part(obj, 1, Disk{0.92 * r, 0.0}, pose_z_along(back + (depth + 0.002) * n, n), {{240, 240, 235}});
  scene->objects[obj].sizes = {{"radius_m", r}, {"depth_m", depth}};
}

/// A pipe elbow in the wall plane (a quarter or half torus: a partial
/// circle) with straight stubs leaving both ends along the tangent.
inline void add_elbow_distractor(Scene* scene, const std::string& id, double x, double z, Rng& rng) {
  const double R = rng.uniform(0.08, 0.2), r = rng.uniform(0.02, 0.04), y = r + rng.uniform(0.02, 0.1);
  const double sweep = rng.bernoulli(0.5) ? 0.5 * kPi<double> : kPi<double>;
  const Mat3d Rw = rotation_about(Vec3d::UnitY(), rng.uniform(0.0, 2.0 * kPi<double>)) *
                   frame_with_z(Vec3d::UnitY(), Vec3d::UnitX());
  const RigidTransformd T{Rw, Vec3d(x, y, z)};
  const std::size_t obj = scene->add_object("elbow_" + id, ObjectKind::kElbow, T);
  scene->add_part(obj, 0, Torus{R, r, sweep}, T, kPaintedPipe);
  const double stub = rng.uniform(0.1, 0.3);
  for (const double a : {0.0, sweep}) {
    const Vec3d end = T * Vec3d(R * std::cos(a), R * std::sin(a), 0.0);
    const Vec3d tangent = Rw * Vec3d(-std::sin(a), std::cos(a), 0.0) * (a == 0.0 ? -1.0 : 1.0);
    add_rod(scene, obj, 1, end, end + stub * tangent, r, kPaintedPipe);
  }
  scene->objects[obj].sizes = {{"ring_radius_m", R}, {"tube_radius_m", r}, {"sweep_rad", sweep}};
}

/// A distractor of kind 0 sphere, 1 box, 2 gauge, 3 elbow on the wall at (x, z).
inline void add_distractor(Scene* scene, int k, double x, double z, int kind, Rng& rng) {
  const std::string id = std::to_string(k);
  switch (kind) {
    case 0: add_sphere_distractor(scene, id, x, z, rng); break;
    case 1: add_box_distractor(scene, id, x, z, rng); break;
    case 2: add_gauge_distractor(scene, id, x, z, rng); break;
    default: add_elbow_distractor(scene, id, x, z, rng); break;
  }
}

/// Footprint radius on the wall of each distractor kind (an upper bound).
constexpr double kDistractorFootprint[] = {0.16, 0.29, 0.12, 0.55};

/// Full-width horizontal pipe runs on free bands of the wall.
inline void add_pipe_runs(Scene* scene, const PlantWallOptions& o, Footprints* used, Rng& rng) {
  for (int i = 0; i < o.extra_pipe_runs; ++i) {
    for (int attempt = 0; attempt < 20; ++attempt) {
      const double rp = rng.uniform(0.02, 0.07), standoff = rng.uniform(0.05, 0.25);
      const double z = rng.uniform(0.25, o.wall_height_m - 0.25);
      if (!used->band_free(z, rp + 0.05)) continue;
      add_pipe(scene, "pipe_" + std::to_string(i), -0.5 * o.wall_width_m, 0.5 * o.wall_width_m, z, rp, standoff, false,
               rng.bernoulli(0.5) ? kPaintedPipe : kSteel);
      used->add_band(z, rp + 0.02);
      break;
    }
  }
}

/// Distractors on free spots of the wall (skipped when none is found).
inline void add_distractors(Scene* scene, const PlantWallOptions& o, Footprints* used, Rng& rng) {
  // Mostly inside the default view (about +-1.1 m by 0.5-1.9 m at 1.8 m).
  const double half_x = std::min(1.3, 0.5 * o.wall_width_m - 0.3);
  for (int k = 0; k < o.distractor_count; ++k) {
    const int kind = rng.uniform_int(0, 3);
    for (int attempt = 0; attempt < 30; ++attempt) {
      const double x = rng.uniform(-half_x, half_x), z = rng.uniform(0.3, std::min(2.3, o.wall_height_m - 0.3));
      if (!used->free(x, z, kDistractorFootprint[kind])) continue;
      add_distractor(scene, k, x, z, kind, rng);
      used->add(x, z, kDistractorFootprint[kind]);
      break;
    }
  }
}

}  // namespace detail

/// Builds a plant wall; kInvalidOptions names the bad field.
inline SceneResult make_plant_wall_scene(const PlantWallOptions& o) {
  std::string why;
  if (!o.validate(&why)) return scene_error(why);
  SceneResult result;
  Scene& scene = result.scene;
  scene.name = "plant_wall";
  Rng rng(o.seed);
  detail::add_wall_and_floor(&scene, o.wall_width_m, o.wall_height_m, true, {{185, 180, 170}}, {{110, 105, 100}});
  std::vector<detail::ValvePlan> plans;
  detail::Footprints used;
  for (int k = 0; k < o.valve_count; ++k) {
    plans.push_back(detail::plan_valve(o, k, rng));
    const detail::ValvePlan& p = plans.back();
    add_valve(&scene, "valve_" + std::to_string(k), p.valve, p.centre, p.axis, Vec3d::UnitZ());
    used.add(p.x, p.z, p.valve.ring_radius_m + p.valve.tube_radius_m + 0.12);
  }
  for (int k = 0; k < o.valve_count; ++k) {
    detail::add_valve_mount(&scene, k, plans[k], scene.valves[k].object);
    if (plans[k].on_pipe) used.add_band(plans[k].z, plans[k].pipe_radius + 0.02);
    if (rng.bernoulli(o.occluder_probability)) detail::add_occluder(&scene, o, plans[k], k, rng);
  }
  detail::add_pipe_runs(&scene, o, &used, rng);
  detail::add_distractors(&scene, o, &used, rng);
  scene.T_world_sensor_default = orbit_view(Vec3d(0.0, 0.0, 1.2), Vec3d::UnitY(), o.sensor_distance_m, 0.0, 5.0);
  return result;
}

}  // namespace cpatch::sim
