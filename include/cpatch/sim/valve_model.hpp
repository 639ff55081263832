#pragma once
/// \file
/// A valve wheel built from primitives: a torus ring, a cylindrical hub,
/// 0-12 cylindrical spokes, a stem running back from the hub, and optional
/// knobs (spinner handles) standing on the ring.
///
/// Valve frame (ObjectInfo::T_world_object of the valve): origin at the
/// valve centre = the centre of the ring tube's centre circle; z = the valve
/// axis, pointing from the stem toward the wheel's front (away from the wall);
/// x = the direction of the first spoke's plane projection at phase 0.
///
/// Radii, precisely:
/// - ring_radius_m (R): radius of the tube's centre circle, what a 3D circle
///   fit to the ring's surface points converges to;
/// - tube_radius_m (r): the tube's radius; the ring is 2 r thick;
/// - outer radius R + r: "from the valve centre to the outer part of the
///   ring", the radius the paper measured (7-20 cm there, ring 3-5 cm thick);
/// - inner radius R - r: the edge of the hole a hand reaches into.
///
/// Part numbers (label = the valve object's label_min + part): ring 0, hub 1,
/// spokes 2, stem 3, knobs 4.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "cpatch/sim/poses.hpp"
#include "cpatch/sim/scene.hpp"

namespace cpatch::sim {

enum ValvePart : int { kValveRing = 0, kValveHub = 1, kValveSpokes = 2, kValveStem = 3, kValveKnobs = 4 };

/// The label of valve v's ring in `scene`: its object's label_min + kValveRing.
inline std::uint32_t valve_ring_label(const Scene& scene, const ValveInstance& v) {
  return scene.objects[v.object].label_min + static_cast<std::uint32_t>(kValveRing);
}

struct ValveOptions {
  double ring_radius_m = 0.12;   ///< R, the ring tube's centre-circle radius [m]
  double tube_radius_m = 0.02;   ///< r, half the ring thickness [m]
  int spoke_count = 4;           ///< [0, 12]
  double spoke_radius_m = 0.007; ///< < tube_radius_m, so spokes end inside the ring [m]
  double spoke_phase_rad = 0.0;  ///< angle of the first spoke from the valve frame's x axis
  double dish_m = 0.0;           ///< hub offset along the axis from the ring plane (< 0: behind) [m]
  double hub_radius_m = 0.025;   ///< [m]
  double hub_length_m = 0.04;    ///< [m]
  double stem_radius_m = 0.012;  ///< [m]
  double stem_length_m = 0.08;   ///< from the back of the hub to the stem's end [m]
  int knob_count = 0;            ///< spinner knobs standing on the ring, [0, 4]
  double knob_radius_m = 0.012;  ///< [m]
  double knob_length_m = 0.06;   ///< how far a knob stands out in front of the ring plane [m]
  double knob_phase_rad = 0.4;   ///< angle of the first knob from the valve frame's x axis
  Rgb ring_color{{200, 30, 30}};
  Rgb hub_color{{70, 70, 75}};
  Rgb stem_color{{150, 150, 155}};

  /// A valve of the paper's kind from its measured size: outer radius
  /// (centre to the outside of the ring) and ring thickness 2 r.
  static ValveOptions from_outer_radius(double outer_radius_m, double ring_thickness_m) {
    ValveOptions o;
    o.tube_radius_m = 0.5 * ring_thickness_m;
    o.ring_radius_m = outer_radius_m - o.tube_radius_m;
    o.hub_radius_m = std::min(0.04, std::max(0.015, 0.2 * o.ring_radius_m));
    o.spoke_radius_m = std::min(0.6 * o.tube_radius_m, std::max(0.005, 0.06 * o.ring_radius_m));
    o.stem_radius_m = std::min(0.012, 0.8 * o.hub_radius_m);
    return o;
  }

  /// Distance along the axis from the ring plane back to the stem's end [m].
  double depth_behind_ring_m() const { return -dish_m + 0.5 * hub_length_m + stem_length_m; }

  bool validate(std::string* why = nullptr) const {
    const char* t = "ValveOptions";
    auto pos = [](double v) { return std::isfinite(v) && v > 0.0; };
    if (!pos(ring_radius_m)) return detail::field_error(why, t, "ring_radius_m", ring_radius_m, "> 0");
    if (!(pos(tube_radius_m) && tube_radius_m < ring_radius_m))
      return detail::field_error(why, t, "tube_radius_m", tube_radius_m,
                                 "in (0, ring_radius_m = " + detail::number(ring_radius_m) + ")");
    if (spoke_count < 0 || spoke_count > 12) return detail::field_error(why, t, "spoke_count", spoke_count, "in [0, 12]");
    if (!(pos(spoke_radius_m) && spoke_radius_m < tube_radius_m))
      return detail::field_error(why, t, "spoke_radius_m", spoke_radius_m,
                                 "in (0, tube_radius_m = " + detail::number(tube_radius_m) + ")");
    if (!std::isfinite(spoke_phase_rad)) return detail::field_error(why, t, "spoke_phase_rad", spoke_phase_rad, "finite");
    if (!(std::isfinite(dish_m) && std::abs(dish_m) < ring_radius_m))
      return detail::field_error(why, t, "dish_m", dish_m, "|dish_m| < ring_radius_m");
    const double hole = ring_radius_m - tube_radius_m;
    if (!(pos(hub_radius_m) && hub_radius_m < hole))
      return detail::field_error(why, t, "hub_radius_m", hub_radius_m,
                                 "in (0, ring_radius_m - tube_radius_m = " + detail::number(hole) + ")");
    if (!pos(hub_length_m)) return detail::field_error(why, t, "hub_length_m", hub_length_m, "> 0");
    if (!(pos(stem_radius_m) && stem_radius_m <= hub_radius_m))
      return detail::field_error(why, t, "stem_radius_m", stem_radius_m,
                                 "in (0, hub_radius_m = " + detail::number(hub_radius_m) + "]");
    if (!pos(stem_length_m)) return detail::field_error(why, t, "stem_length_m", stem_length_m, "> 0");
    if (knob_count < 0 || knob_count > 4) return detail::field_error(why, t, "knob_count", knob_count, "in [0, 4]");
    if (knob_count > 0) {
      if (!(pos(knob_radius_m) && knob_radius_m < 2.0 * tube_radius_m))
        return detail::field_error(why, t, "knob_radius_m", knob_radius_m, "in (0, 2 tube_radius_m)");
      if (!(pos(knob_length_m) && knob_length_m > tube_radius_m))
        return detail::field_error(why, t, "knob_length_m", knob_length_m,
                                   "> tube_radius_m = " + detail::number(tube_radius_m));
      if (!std::isfinite(knob_phase_rad)) return detail::field_error(why, t, "knob_phase_rad", knob_phase_rad, "finite");
    }
    return true;
  }
};

namespace detail {
/// A capped cylinder between two points (world frame).
inline void add_rod(Scene* scene, std::size_t object, int part, const Vec3d& a, const Vec3d& b, double radius,
                    Rgb color) {
  const Vec3d axis = b - a;
  scene->add_part(object, part, Cylinder{radius, 0.5 * axis.norm(), true, true}, pose_z_along(0.5 * (a + b), axis),
                  color);
}
}  // namespace detail

/// Adds a valve (one foreground object) to `scene`, centred at `centre_world`
/// with axis `axis_world` (normalised here); `x_hint_world` orients the
/// spokes (the valve frame's x is its projection). Returns the index into
/// scene->valves. Preconditions: options.validate(), axis_world != 0.
inline std::size_t add_valve(Scene* scene, const std::string& name, const ValveOptions& v, const Vec3d& centre_world,
                             const Vec3d& axis_world, const Vec3d& x_hint_world = Vec3d::UnitZ()) {
  const RigidTransformd T_world_valve = pose_z_along(centre_world, axis_world, x_hint_world);
  const std::size_t obj = scene->add_object(name, ObjectKind::kValve, T_world_valve);
  auto world = [&](double x, double y, double z) { return T_world_valve * Vec3d(x, y, z); };
  const Mat3d& R = T_world_valve.rotation;

  scene->add_part(obj, kValveRing, Torus{v.ring_radius_m, v.tube_radius_m, 2.0 * kPi<double>}, T_world_valve,
                  v.ring_color);
  scene->add_part(obj, kValveHub, Cylinder{v.hub_radius_m, 0.5 * v.hub_length_m, true, true},
                  {R, world(0, 0, v.dish_m)}, v.hub_color);
  for (int i = 0; i < v.spoke_count; ++i) {
    const double a = v.spoke_phase_rad + 2.0 * kPi<double> * i / v.spoke_count;
    const double c = std::cos(a), s = std::sin(a), inner = 0.8 * v.hub_radius_m;
    detail::add_rod(scene, obj, kValveSpokes, world(inner * c, inner * s, v.dish_m),
                    world(v.ring_radius_m * c, v.ring_radius_m * s, 0.0), v.spoke_radius_m, v.ring_color);
  }
  const double stem_front = v.dish_m - 0.5 * v.hub_length_m;
  detail::add_rod(scene, obj, kValveStem, world(0, 0, stem_front), world(0, 0, stem_front - v.stem_length_m),
                  v.stem_radius_m, v.stem_color);
  for (int i = 0; i < v.knob_count; ++i) {
    const double a = v.knob_phase_rad + 2.0 * kPi<double> * i / v.knob_count;
    const double x = v.ring_radius_m * std::cos(a), y = v.ring_radius_m * std::sin(a);
    detail::add_rod(scene, obj, kValveKnobs, world(x, y, 0.0), world(x, y, v.knob_length_m), v.knob_radius_m,
                    v.hub_color);
  }

  ObjectInfo& info = scene->objects[obj];
  info.sizes = {{"ring_radius_m", v.ring_radius_m},   {"tube_radius_m", v.tube_radius_m},
                {"outer_radius_m", v.ring_radius_m + v.tube_radius_m},
                {"inner_radius_m", v.ring_radius_m - v.tube_radius_m},
                {"spoke_count", v.spoke_count},     {"knob_count", v.knob_count},
                {"hub_radius_m", v.hub_radius_m},   {"stem_length_m", v.stem_length_m}};
  ValveInstance inst;
  inst.object = obj;
  inst.centre_world = centre_world;
  inst.axis_world = T_world_valve.rotation.col(2);
  inst.ring_radius_m = v.ring_radius_m;
  inst.tube_radius_m = v.tube_radius_m;
  inst.spoke_count = v.spoke_count;
  inst.knob_count = v.knob_count;
  scene->valves.push_back(inst);
  return scene->valves.size() - 1;
}

}  // namespace cpatch::sim
