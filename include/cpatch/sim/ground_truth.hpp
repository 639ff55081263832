#pragma once
/// \file
/// Ground truth of a rendered frame: every object's pose in the world and in
/// the sensor frame with its sizes and labels, and for each valve the values
/// a valve detector estimates, in the sensor frame.
///
/// Valve definitions (valve_model.hpp has the geometry):
/// - centre: the centre of the ring tube's centre circle;
/// - normal: the unit valve axis, signed to point toward the sensor
///   (n . (sensor origin - centre) > 0), the convention of the paper's Step 3;
/// - ring_radius_m R: the centre-circle radius (what a circle fit to ring
///   surface points estimates); outer_radius_m = R + r: "from the valve
///   centre to the outer part of the ring", the paper's measured radius;
///   tube_radius_m r: half the ring thickness;
/// - T_sensor_valve: origin at the centre, z = the normal toward the sensor,
///   x = the valve frame's x (first spoke direction at phase 0) made
///   perpendicular.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "cpatch/core/rigid_transform.hpp"
#include "cpatch/sensor/pinhole_intrinsics.hpp"
#include "cpatch/sim/poses.hpp"
#include "cpatch/sim/renderer.hpp"
#include "cpatch/sim/scene.hpp"
#include "cpatch/sim/valve_model.hpp"

namespace cpatch::sim {

struct ObjectTruth {
  std::string name;
  ObjectKind kind = ObjectKind::kBox;
  bool background = false;
  std::uint32_t label_min = 0, label_max = 0;
  RigidTransformd T_world_object;
  RigidTransformd T_sensor_object;
  std::map<std::string, double> sizes;
  std::size_t hit_pixels = 0;      ///< pixels whose ray hits the object (RenderResult::true_labels)
  std::size_t returned_points = 0; ///< of those, pixels with a point labelled as the object
};

struct ValveTruth {
  std::size_t object = 0;          ///< index into SceneTruth::objects
  std::uint32_t ring_label = 0;    ///< label of the ring's pixels
  Vec3d centre_world = Vec3d::Zero();
  Vec3d axis_world = Vec3d::UnitY();    ///< from the stem toward the wheel's front
  Vec3d centre_sensor = Vec3d::Zero();
  Vec3d normal_sensor = -Vec3d::UnitZ();  ///< unit, toward the sensor
  RigidTransformd T_sensor_valve;
  double ring_radius_m = 0.0;      ///< R, centre-circle radius
  double tube_radius_m = 0.0;      ///< r
  double outer_radius_m = 0.0;     ///< R + r (the paper's radius)
  double inner_radius_m = 0.0;     ///< R - r
  int spoke_count = 0;
  int knob_count = 0;
  double distance_m = 0.0;         ///< sensor origin to centre
  double view_angle_deg = 0.0;     ///< between the normal and the direction to the sensor
  std::size_t ring_hit_pixels = 0;
  std::size_t ring_returned_points = 0;
};

struct SceneTruth {
  std::string scene_name;
  RigidTransformd T_world_sensor;
  PinholeIntrinsics intrinsics;
  std::vector<ObjectTruth> objects;
  std::vector<ValveTruth> valves;
};

namespace detail {
/// Pixels per label, for labels below `limit` (larger ones are ignored).
inline std::vector<std::size_t> label_histogram(const std::vector<std::uint32_t>& labels, std::uint32_t limit) {
  std::vector<std::size_t> h(limit, 0);
  for (const std::uint32_t l : labels) {
    if (l < limit) ++h[l];
  }
  return h;
}
inline std::size_t count_range(const std::vector<std::size_t>& h, std::uint32_t lo, std::uint32_t hi) {
  std::size_t n = 0;
  for (std::uint32_t l = lo; l <= hi && l < h.size(); ++l) n += h[l];
  return n;
}
}  // namespace detail

/// The truth of one valve seen from T_world_sensor (counts from the
/// histograms, which may be empty).
inline ValveTruth valve_truth(const Scene& scene, const ValveInstance& v, const RigidTransformd& T_sensor_world,
                              const std::vector<std::size_t>& hits, const std::vector<std::size_t>& returned) {
  ValveTruth t;
  t.object = v.object;
  t.ring_label = valve_ring_label(scene, v);
  t.centre_world = v.centre_world;
  t.axis_world = v.axis_world;
  t.centre_sensor = T_sensor_world * v.centre_world;
  const Vec3d axis_sensor = T_sensor_world.rotation * v.axis_world;
  const Vec3d to_sensor = -t.centre_sensor;
  t.normal_sensor = axis_sensor.dot(to_sensor) >= 0.0 ? axis_sensor : Vec3d(-axis_sensor);
  const Vec3d x_sensor = T_sensor_world.rotation * scene.objects[v.object].T_world_object.rotation.col(0);
  t.T_sensor_valve = pose_z_along(t.centre_sensor, t.normal_sensor, x_sensor);
  t.ring_radius_m = v.ring_radius_m;
  t.tube_radius_m = v.tube_radius_m;
  t.outer_radius_m = v.outer_radius_m();
  t.inner_radius_m = v.inner_radius_m();
  t.spoke_count = v.spoke_count;
  t.knob_count = v.knob_count;
  t.distance_m = to_sensor.norm();
  const double c = t.distance_m > 0.0 ? t.normal_sensor.dot(to_sensor) / t.distance_m : 1.0;
  t.view_angle_deg = std::acos(std::min(1.0, std::max(-1.0, c))) * 180.0 / kPi<double>;
  t.ring_hit_pixels = detail::count_range(hits, t.ring_label, t.ring_label);
  t.ring_returned_points = detail::count_range(returned, t.ring_label, t.ring_label);
  return t;
}

/// The truth of `scene` seen from T_world_sensor; pixel counts are filled
/// when `render` (a successful render of that view) is given.
inline SceneTruth ground_truth(const Scene& scene, const RigidTransformd& T_world_sensor, const PinholeIntrinsics& K,
                               const RenderResult* render = nullptr) {
  SceneTruth truth;
  truth.scene_name = scene.name;
  truth.T_world_sensor = T_world_sensor;
  truth.intrinsics = K;
  const RigidTransformd T_sensor_world = T_world_sensor.inverse();
  std::uint32_t limit = 0;
  for (const ObjectInfo& o : scene.objects) limit = std::max(limit, o.label_max + 1);
  const bool counted = render != nullptr && render->ok();
  const auto hits = counted ? detail::label_histogram(render->true_labels, limit) : std::vector<std::size_t>();
  const auto returned = counted && render->cloud.has_labels() ? detail::label_histogram(render->cloud.labels, limit)
                                                              : std::vector<std::size_t>();
  for (const ObjectInfo& o : scene.objects) {
    ObjectTruth t{o.name, o.kind, o.background, o.label_min, o.label_max, o.T_world_object,
                  T_sensor_world * o.T_world_object, o.sizes, 0, 0};
    t.hit_pixels = detail::count_range(hits, o.label_min, o.label_max);
    t.returned_points = detail::count_range(returned, o.label_min, o.label_max);
    truth.objects.push_back(std::move(t));
  }
  for (const ValveInstance& v : scene.valves) truth.valves.push_back(valve_truth(scene, v, T_sensor_world, hits, returned));
  return truth;
}

}  // namespace cpatch::sim
