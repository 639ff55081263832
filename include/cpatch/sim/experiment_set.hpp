#pragma once
/// \file
/// The paper's evaluation set (Section 5.1), simulated: 10 valve wheels of
/// outer radius 7-20 cm and ring thickness 3-5 cm, each on a wall, seen from
/// 5 viewpoints at -60, -30, 0, 30 and 60 degrees around the valve (about
/// the vertical through its centre, 0 = along the valve axis), the sensor
/// 0.5-3 m from the valve centre and looking at it. 50 frames, deterministic
/// from `seed`.
///
/// Sizes are stratified so the set spans the range: valve i's outer radius
/// is drawn from the i-th of 10 equal bins of [min, max]; the 50 distances
/// likewise come one from each of 50 equal bins of [min, max], shuffled over
/// the frames. Frame index = valve * views + view. Each frame also carries
/// its own render seed and noise model, so rendering the set is
/// deterministic too.
///
/// Two kinds of scene (ExperimentScenes): the paper's, each valve alone on a
/// clean wall (Kinect noise), and the hard case, each valve of the same size
/// on a plant wall of its own (plant_wall.hpp: on a pipe or the wall, a bar
/// or pipe in front of the ring, a knob, distractors, a tilted axis; harsh
/// noise), the same plant wall from all its viewpoints.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "cpatch/core/rigid_transform.hpp"
#include "cpatch/sim/depth_noise.hpp"
#include "cpatch/sim/intersect.hpp"
#include "cpatch/sim/plant_wall.hpp"
#include "cpatch/sim/random.hpp"
#include "cpatch/sim/scene.hpp"
#include "cpatch/sim/valve_model.hpp"
#include "cpatch/sim/valve_scene.hpp"

namespace cpatch::sim {

/// What surrounds the set's valves (see the file comment).
enum class ExperimentScenes {
  kCleanWall,  ///< the paper's: the valve alone on a wall with a floor, Kinect noise
  kPlantWall,  ///< each valve on a plant wall of its own, harsh noise
};

/// The depth noise the frames of `s` are rendered with (and so the
/// sensor model a task run on them should be given).
inline DepthNoiseOptions experiment_noise(ExperimentScenes s) {
  return s == ExperimentScenes::kPlantWall ? DepthNoiseOptions::harsh() : DepthNoiseOptions::kinect();
}

inline const char* experiment_scenes_name(ExperimentScenes s) {
  return s == ExperimentScenes::kPlantWall ? "plant-wall" : "clean";
}

struct ExperimentSetOptions {
  std::uint64_t seed = 2016;
  ExperimentScenes scenes = ExperimentScenes::kCleanWall;
  int valve_count = 10;                                     ///< [1, 100]
  std::vector<double> view_angles_deg{-60, -30, 0, 30, 60}; ///< each in (-85, 85)
  double min_distance_m = 0.5;                              ///< sensor to valve centre
  double max_distance_m = 3.0;
  double min_outer_radius_m = 0.07;                         ///< centre to the outside of the ring
  double max_outer_radius_m = 0.20;
  double min_ring_thickness_m = 0.03;                       ///< 2 r
  double max_ring_thickness_m = 0.05;
  double max_elevation_deg = 10.0;  ///< the sensor's height varies: elevation drawn in [-max, max]
  double max_tilt_deg = 0.0;        ///< clean walls: valve axis tilt from the wall normal (the paper's valves: 0)
  /// The plant walls' valve axis tilt, at most. The viewpoints go around
  /// each valve's own axis, so a tilt moves the sensor, not the view of the
  /// ring: at 20 degrees a 60 degree view from 3 m stays 0.5 m off the wall.
  double plant_max_tilt_deg = 20.0;

  int frame_count() const { return valve_count * static_cast<int>(view_angles_deg.size()); }

  bool validate(std::string* why = nullptr) const {
    const char* t = "ExperimentSetOptions";
    if (valve_count < 1 || valve_count > 100) return detail::field_error(why, t, "valve_count", valve_count, "in [1, 100]");
    if (view_angles_deg.empty() || view_angles_deg.size() > 36)
      return detail::field_error(why, t, "view_angles_deg.size()", static_cast<double>(view_angles_deg.size()),
                                 "in [1, 36]");
    for (const double a : view_angles_deg) {
      if (!(std::abs(a) < 85.0)) return detail::field_error(why, t, "view_angles_deg[]", a, "in (-85, 85)");
    }
    if (!(min_distance_m >= 0.3 && min_distance_m <= max_distance_m))
      return detail::field_error(why, t, "min_distance_m", min_distance_m, ">= 0.3 and <= max_distance_m");
    if (!(max_distance_m <= 10.0)) return detail::field_error(why, t, "max_distance_m", max_distance_m, "<= 10");
    if (!(min_outer_radius_m >= 0.03 && min_outer_radius_m <= max_outer_radius_m))
      return detail::field_error(why, t, "min_outer_radius_m", min_outer_radius_m, ">= 0.03 and <= max_outer_radius_m");
    if (!(max_outer_radius_m <= 0.5)) return detail::field_error(why, t, "max_outer_radius_m", max_outer_radius_m, "<= 0.5");
    if (!(min_ring_thickness_m >= 0.005 && min_ring_thickness_m <= max_ring_thickness_m))
      return detail::field_error(why, t, "min_ring_thickness_m", min_ring_thickness_m,
                                 ">= 0.005 and <= max_ring_thickness_m");
    if (!(max_ring_thickness_m <= 0.8 * min_outer_radius_m))
      return detail::field_error(why, t, "max_ring_thickness_m", max_ring_thickness_m,
                                 "<= 0.8 min_outer_radius_m = " + detail::number(0.8 * min_outer_radius_m));
    if (!(max_elevation_deg >= 0.0 && max_elevation_deg <= 45.0))
      return detail::field_error(why, t, "max_elevation_deg", max_elevation_deg, "in [0, 45]");
    if (!(max_tilt_deg >= 0.0 && max_tilt_deg <= 30.0))
      return detail::field_error(why, t, "max_tilt_deg", max_tilt_deg, "in [0, 30]");
    if (!(plant_max_tilt_deg >= 0.0 && plant_max_tilt_deg <= 20.0))
      return detail::field_error(why, t, "plant_max_tilt_deg", plant_max_tilt_deg, "in [0, 20]");
    if (scenes != ExperimentScenes::kCleanWall && scenes != ExperimentScenes::kPlantWall)
      return detail::field_error(why, t, "scenes", static_cast<int>(scenes), "kCleanWall or kPlantWall");
    return true;
  }
};

struct ExperimentFrame {
  int index = 0;              ///< valve * views + view
  int valve = 0;              ///< which of the valves
  int view = 0;               ///< which of the viewpoints
  double view_angle_deg = 0;  ///< around the valve, from its axis
  double elevation_deg = 0;   ///< sensor above (+) or below the valve's height
  double distance_m = 0;      ///< sensor origin to the valve centre
  Scene scene;                ///< wall, floor and the valve (scene.valves[0]); on a plant wall also its surroundings
  RigidTransformd T_world_sensor;
  std::uint64_t render_seed = 0;  ///< pass as RenderOptions::seed
  DepthNoiseOptions noise = DepthNoiseOptions::kinect();  ///< pass as RenderOptions::noise (plant walls: harsh)
};

struct ExperimentSetResult {
  SceneStatus status = SceneStatus::kOk;
  std::string message;
  std::vector<ExperimentFrame> frames;
  bool ok() const { return status == SceneStatus::kOk; }
};

namespace detail {
/// SplitMix64: decorrelated seeds for the parts of the set from one seed.
inline std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// The valve-scene options of valve i (stratified radius, random rest).
inline ValveSceneOptions experiment_valve(const ExperimentSetOptions& o, int i) {
  Rng rng(mix_seed(o.seed, 1000 + static_cast<std::uint64_t>(i)));
  const double bin = (o.max_outer_radius_m - o.min_outer_radius_m) / o.valve_count;
  const double outer = o.min_outer_radius_m + bin * (i + rng.uniform());
  ValveSceneOptions s;
  s.valve = ValveOptions::from_outer_radius(outer, rng.uniform(o.min_ring_thickness_m, o.max_ring_thickness_m));
  s.valve.spoke_count = rng.uniform_int(3, 5);
  s.valve.spoke_phase_rad = rng.uniform(0.0, 2.0 * kPi<double>);
  s.valve.ring_color = Rgb{{static_cast<std::uint8_t>(rng.uniform_int(20, 230)),
                            static_cast<std::uint8_t>(rng.uniform_int(20, 80)),
                            static_cast<std::uint8_t>(rng.uniform_int(20, 80))}};
  s.tilt_deg = rng.uniform(0.0, o.max_tilt_deg);
  s.tilt_azimuth_deg = rng.uniform(0.0, 360.0);
  s.centre_height_m = 1.2;
  s.wall_width_m = 10.0;  // wide enough that the oblique views see no wall edge
  s.wall_height_m = 3.0;
  return s;
}

/// Valve i on a plant wall of its own (the same from all its viewpoints):
/// the size of experiment_valve(o, i), the rest of the valve and its
/// surroundings drawn by make_plant_wall_scene. The wall is as wide as the
/// clean one, so the oblique views see no wall edge.
inline SceneResult experiment_plant_wall(const ExperimentSetOptions& o, int i) {
  const ValveOptions size = experiment_valve(o, i).valve;
  PlantWallOptions p;
  p.seed = mix_seed(o.seed, 9000 + static_cast<std::uint64_t>(i));
  p.valve_count = 1;
  p.min_outer_radius_m = p.max_outer_radius_m = size.ring_radius_m + size.tube_radius_m;
  p.min_ring_thickness_m = p.max_ring_thickness_m = 2.0 * size.tube_radius_m;
  p.max_tilt_deg = o.plant_max_tilt_deg;
  p.wall_width_m = 10.0;
  return make_plant_wall_scene(p);
}

/// Of 36 points evenly around the front of valve v's ring (at each angle,
/// the point of the tube nearest `eye`), the fraction that a ray from `eye`
/// meets on the ring before any other part of `scene`.
inline double ring_front_in_sight(const Scene& scene, const ValveInstance& v, const Vec3d& eye) {
  constexpr int kSamples = 36;
  const std::uint32_t ring_label = valve_ring_label(scene, v);
  const Mat3d axes = frame_with_z(v.axis_world);
  int seen = 0;
  for (int k = 0; k < kSamples; ++k) {
    const double angle = 2.0 * kPi<double> * k / kSamples;
    const Vec3d on_circle = v.centre_world + v.ring_radius_m * (std::cos(angle) * axes.col(0) + std::sin(angle) * axes.col(1));
    const Vec3d target = on_circle + v.tube_radius_m * (eye - on_circle).normalized();
    const double distance = (target - eye).norm();
    const Vec3d ray = (target - eye) / distance;
    double nearest = std::numeric_limits<double>::infinity();
    std::uint32_t label = 0;
    for (const Part& part : scene.parts) {
      const Mat3d rt = part.T_world_part.rotation.transpose();
      Hit hit;
      if (intersect(part.shape, rt * (eye - part.T_world_part.translation), rt * ray, 1e-6,
                    std::min(nearest, distance + v.tube_radius_m), &hit)) {
        nearest = hit.t;
        label = part.label;
      }
    }
    seen += label == ring_label && nearest > distance - v.tube_radius_m ? 1 : 0;
  }
  return double(seen) / kSamples;
}

/// Distance of each frame: one per stratum of [min, max], shuffled.
inline std::vector<double> experiment_distances(const ExperimentSetOptions& o) {
  const int n = o.frame_count();
  Rng rng(mix_seed(o.seed, 1));
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  for (int i = n - 1; i > 0; --i) std::swap(order[i], order[rng.uniform_int(0, i)]);  // Fisher-Yates
  std::vector<double> d(n);
  const double bin = (o.max_distance_m - o.min_distance_m) / n;
  for (int i = 0; i < n; ++i) d[i] = o.min_distance_m + bin * (order[i] + rng.uniform());
  return d;
}
}  // namespace detail

/// A plant-wall frame's elevation is drawn again, up to this many times,
/// while less than kMinRingFrontInSight of its ring's front is in sight.
constexpr int kElevationRedraws = 16;
constexpr double kMinRingFrontInSight = 0.25;

/// Frame `index` of the set, built alone (the same frame the full set holds).
inline ExperimentSetResult make_experiment_frame(const ExperimentSetOptions& o, int index) {
  ExperimentSetResult result;
  std::string why;
  if (!o.validate(&why)) {
    result.status = SceneStatus::kInvalidOptions;
    result.message = why;
    return result;
  }
  if (index < 0 || index >= o.frame_count()) {
    result.status = SceneStatus::kInvalidOptions;
    result.message = "experiment frame index = " + std::to_string(index) + ", expected in [0, " +
                     std::to_string(o.frame_count() - 1) + "]";
    return result;
  }
  const int views = static_cast<int>(o.view_angles_deg.size());
  ExperimentFrame f;
  f.index = index;
  f.valve = index / views;
  f.view = index % views;
  f.view_angle_deg = o.view_angles_deg[f.view];
  f.distance_m = detail::experiment_distances(o)[index];
  Rng rng(detail::mix_seed(o.seed, 5000 + static_cast<std::uint64_t>(index)));
  f.elevation_deg = rng.uniform(-o.max_elevation_deg, o.max_elevation_deg);
  f.render_seed = rng.next_u64();
  f.noise = experiment_noise(o.scenes);
  SceneResult built;
  if (o.scenes == ExperimentScenes::kPlantWall) {
    built = detail::experiment_plant_wall(o, f.valve);
    if (built.ok()) {
      const ValveInstance& v = built.scene.valves.front();
      auto view_from_elevation = [&] {
        built.scene.T_world_sensor_default =
            orbit_view(v.centre_world, v.axis_world, f.distance_m, f.view_angle_deg, f.elevation_deg);
      };
      view_from_elevation();
      // A view along the wall (an axis tilted away plus a 60 degree view)
      // can put the valve's own pipe in front of the ring. Of seeds
      // 2016-2025, three frames showed less than a quarter of the ring's
      // front: two showed none of it (seed 2019 frame 34, seed 2025 frame
      // 18), frames that measure no method. The elevation is drawn again,
      // from a stream of its own so that the render seed and every other
      // frame stay as drawn (seed 2016's are all kept), until at least a
      // quarter of the ring's front is in sight.
      Rng redraw(detail::mix_seed(o.seed, 7000 + static_cast<std::uint64_t>(index)));
      for (int k = 0; k < kElevationRedraws &&
                      detail::ring_front_in_sight(built.scene, v, built.scene.T_world_sensor_default.translation) <
                          kMinRingFrontInSight;
           ++k) {
        f.elevation_deg = redraw.uniform(-o.max_elevation_deg, o.max_elevation_deg);
        view_from_elevation();
      }
    }
  } else {
    ValveSceneOptions s = detail::experiment_valve(o, f.valve);
    s.sensor_distance_m = f.distance_m;
    s.sensor_yaw_deg = f.view_angle_deg;
    s.sensor_pitch_deg = f.elevation_deg;
    built = make_valve_scene(s);
  }
  if (!built.ok()) {
    result.status = built.status;
    result.message = "experiment frame " + std::to_string(index) + ": " + built.message;
    return result;
  }
  f.scene = std::move(built.scene);
  f.scene.name = o.scenes == ExperimentScenes::kPlantWall ? "experiment_plant_wall" : "experiment";
  f.T_world_sensor = f.scene.T_world_sensor_default;
  result.frames.push_back(std::move(f));
  return result;
}

/// All frames of the set, in index order.
inline ExperimentSetResult make_experiment_set(const ExperimentSetOptions& o = {}) {
  ExperimentSetResult all;
  std::string why;
  if (!o.validate(&why)) {
    all.status = SceneStatus::kInvalidOptions;
    all.message = why;
    return all;
  }
  for (int i = 0; i < o.frame_count(); ++i) {
    ExperimentSetResult one = make_experiment_frame(o, i);
    if (!one.ok()) return one;
    all.frames.push_back(std::move(one.frames.front()));
  }
  return all;
}

}  // namespace cpatch::sim
