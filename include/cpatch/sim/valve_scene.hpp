#pragma once
/// \file
/// The clean case: one valve wheel on a wall, with a floor.
///
/// World frame: z up, the wall is the plane y = 0 facing +y (the room),
/// x runs along the wall; the floor is z = 0. The valve's stem meets the
/// wall at (wall_x_m, 0, centre_height_m); the valve axis is the wall normal
/// +y, tilted by tilt_deg toward the direction tilt_azimuth_deg (0: toward
/// +x, 90: toward +z) — the stem follows the axis, so the valve centre moves
/// with the tilt. Labels: wall kLabelWall, floor kLabelFloor, the valve is
/// foreground object 0 (labels 20-29, ring 20).

#include <cmath>
#include <string>

#include "cpatch/sim/poses.hpp"
#include "cpatch/sim/scene.hpp"
#include "cpatch/sim/valve_model.hpp"

namespace cpatch::sim {

struct ValveSceneOptions {
  ValveOptions valve;                ///< wheel geometry
  double wall_x_m = 0.0;             ///< where the stem meets the wall, along the wall [m]
  double centre_height_m = 1.2;      ///< height of that point above the floor [m]
  double tilt_deg = 0.0;             ///< angle between the valve axis and the wall normal, [0, 60]
  double tilt_azimuth_deg = 0.0;     ///< direction of the tilt in the wall plane (0: +x, 90: up)
  double wall_width_m = 4.0;
  double wall_height_m = 3.0;
  bool floor = true;
  double sensor_distance_m = 1.2;    ///< default viewpoint: distance from the valve centre [m]
  double sensor_yaw_deg = 0.0;       ///< default viewpoint: around the vertical through the centre
  double sensor_pitch_deg = 0.0;     ///< default viewpoint: positive looks down at the valve
  Rgb wall_color{{205, 200, 190}};
  Rgb floor_color{{120, 115, 110}};

  /// The unit valve axis in the world frame.
  Vec3d axis_world() const {
    const double t = tilt_deg * kPi<double> / 180.0, a = tilt_azimuth_deg * kPi<double> / 180.0;
    return Vec3d(std::sin(t) * std::cos(a), std::cos(t), std::sin(t) * std::sin(a));
  }

  bool validate(std::string* why = nullptr) const {
    const char* t = "ValveSceneOptions";
    if (!valve.validate(why)) return false;
    if (!(std::isfinite(tilt_deg) && tilt_deg >= 0.0 && tilt_deg <= 60.0))
      return detail::field_error(why, t, "tilt_deg", tilt_deg, "in [0, 60]");
    if (!std::isfinite(tilt_azimuth_deg)) return detail::field_error(why, t, "tilt_azimuth_deg", tilt_azimuth_deg, "finite");
    if (!(std::isfinite(wall_width_m) && wall_width_m > 0.0))
      return detail::field_error(why, t, "wall_width_m", wall_width_m, "> 0");
    if (!(std::isfinite(wall_height_m) && wall_height_m > 0.0))
      return detail::field_error(why, t, "wall_height_m", wall_height_m, "> 0");
    if (!(std::isfinite(wall_x_m) && std::abs(wall_x_m) < 0.5 * wall_width_m))
      return detail::field_error(why, t, "wall_x_m", wall_x_m, "inside the wall, |x| < wall_width_m / 2");
    const double outer = valve.ring_radius_m + valve.tube_radius_m;
    if (!(std::isfinite(centre_height_m) && centre_height_m > outer && centre_height_m < wall_height_m - outer))
      return detail::field_error(why, t, "centre_height_m", centre_height_m,
                                 "in (outer radius, wall_height_m - outer radius)");
    // The tilted ring must stay in front of the wall.
    const double c = std::cos(tilt_deg * kPi<double> / 180.0), s = std::sin(tilt_deg * kPi<double> / 180.0);
    if (valve.depth_behind_ring_m() * c - outer * s - valve.tube_radius_m * c <= 0.0)
      return detail::field_error(why, t, "tilt_deg", tilt_deg,
                                 "small enough that the ring clears the wall (lengthen valve.stem_length_m)");
    if (!(std::isfinite(sensor_distance_m) && sensor_distance_m > 0.2))
      return detail::field_error(why, t, "sensor_distance_m", sensor_distance_m, "> 0.2");
    if (!(std::isfinite(sensor_yaw_deg) && std::abs(sensor_yaw_deg) < 85.0))
      return detail::field_error(why, t, "sensor_yaw_deg", sensor_yaw_deg, "in (-85, 85)");
    if (!(std::isfinite(sensor_pitch_deg) && std::abs(sensor_pitch_deg) < 80.0))
      return detail::field_error(why, t, "sensor_pitch_deg", sensor_pitch_deg, "in (-80, 80)");
    return true;
  }
};

/// A sensor pose looking at `target` from `distance_m` along `direction`
/// (unit, pointing from the target toward the sensor) turned by yaw about
/// the vertical and then pitched up by pitch (so the sensor looks down).
/// The vertical is world z made orthogonal to `direction` (world z itself
/// for a horizontal direction), so the view is acos(cos yaw cos pitch) off
/// `direction` for a tilted one too (a tilted valve's axis).
inline RigidTransformd orbit_view(const Vec3d& target, const Vec3d& direction, double distance_m, double yaw_deg,
                                  double pitch_deg) {
  Vec3d up = Vec3d::UnitZ() - direction.z() * direction;
  up = up.squaredNorm() > 1e-12 ? Vec3d(up.normalized()) : Vec3d::UnitX();  // looking straight down or up
  const Vec3d yawed = rotation_about(up, yaw_deg * kPi<double> / 180.0) * direction;
  const Vec3d side = yawed.cross(up);
  const Vec3d dir = side.squaredNorm() > 1e-12 ? rotation_about(side, pitch_deg * kPi<double> / 180.0) * yawed : yawed;
  return look_at(target + distance_m * dir.normalized(), target, Vec3d::UnitZ());
}

namespace detail {
/// The wall y = 0 (facing +y) and optionally the floor z = 0, as background objects.
inline void add_wall_and_floor(Scene* scene, double width, double height, bool floor, Rgb wall_color, Rgb floor_color) {
  const RigidTransformd T_world_wall = pose_z_along(Vec3d(0.0, 0.0, 0.5 * height), Vec3d::UnitY(), Vec3d::UnitX());
  const std::size_t wall = scene->add_background("wall", ObjectKind::kWall, kLabelWall, T_world_wall);
  scene->add_part(wall, 0, Rectangle{0.5 * width, 0.5 * height}, T_world_wall, wall_color);
  scene->objects[wall].sizes = {{"width_m", width}, {"height_m", height}};
  if (!floor) return;
  const RigidTransformd T_world_floor = translation(Vec3d(0.0, 0.5 * width, 0.0));
  const std::size_t fl = scene->add_background("floor", ObjectKind::kFloor, kLabelFloor, T_world_floor);
  scene->add_part(fl, 0, Rectangle{0.5 * width, 0.5 * width}, T_world_floor, floor_color);
  scene->objects[fl].sizes = {{"width_m", width}, {"depth_m", width}};
}
}  // namespace detail

/// Builds the wall-and-valve scene; kInvalidOptions names the bad field.
inline SceneResult make_valve_scene(const ValveSceneOptions& o) {
  std::string why;
  if (!o.validate(&why)) return scene_error(why);
  SceneResult result;
  Scene& scene = result.scene;
  scene.name = "valve";
  detail::add_wall_and_floor(&scene, o.wall_width_m, o.wall_height_m, o.floor, o.wall_color, o.floor_color);
  const Vec3d axis = o.axis_world();
  const Vec3d wall_point(o.wall_x_m, 0.0, o.centre_height_m);
  // Run the stem a little into the wall so a tilted stem shows no gap.
  ValveOptions v = o.valve;
  const double tilt = o.tilt_deg * kPi<double> / 180.0;
  const double extra = v.stem_radius_m * std::tan(tilt) + 0.01;
  const Vec3d centre = wall_point + v.depth_behind_ring_m() * axis;
  v.stem_length_m += extra;
  add_valve(&scene, "valve", v, centre, axis, Vec3d::UnitZ());
  scene.T_world_sensor_default =
      orbit_view(centre, Vec3d::UnitY(), o.sensor_distance_m, o.sensor_yaw_deg, o.sensor_pitch_deg);
  return result;
}

}  // namespace cpatch::sim
