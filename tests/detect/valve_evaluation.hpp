#pragma once
// Test and benchmark support: Method I (detect_cluster_models) scored on
// simulated valve walls rendered by cpatch::sim with Kinect noise.
//
// Data sets:
// - experiment_frame(i): the paper's evaluation set (experiment_set.hpp):
//   10 valves of outer radius 7-20 cm, 5 viewpoints each (-60..60 degrees),
//   0.5-3 m away, on a wall with a floor, or each on a plant wall;
// - plant_wall_frame(seed): a plant wall (plant_wall.hpp) with 2 valves on
//   pipes or the wall, tilted axes, bars in front of rings, knobs, and
//   distractors (spheres, boxes, round gauges, pipe elbows, pipe runs).
//
// Matching rule: a detection finds a valve when its centre lies within half
// the ring radius R (at least 3 cm) of a not yet matched valve's centre (the
// centre of the ring tube's centre circle, so the tube-radius offset of the
// visible front is part of the error). A detection is false ("on a thing
// that is not a valve") when most of its ring points carry no valve's label;
// a detection on a valve that matches no valve (a second, worse circle on
// an already found ring) is a duplicate. Errors are measured on matched
// detections only: centre distance [m] and the angle between the normals
// [deg].

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cpatch/detect/cluster_models.hpp"
#include "cpatch/sim/experiment_set.hpp"
#include "cpatch/sim/ground_truth.hpp"
#include "cpatch/sim/plant_wall.hpp"
#include "cpatch/sim/renderer.hpp"

namespace cpatch::testing {

struct ValveFrame {
  std::string name;
  OrganizedCloud cloud;
  std::vector<sim::ValveTruth> valves;
  bool ok = false;
  std::string message;
};

inline ValveFrame render_valve_frame(const sim::Scene& scene, const RigidTransformd& T_world_sensor, std::uint64_t seed,
                                     const sim::DepthNoiseOptions& noise, std::string name) {
  ValveFrame f;
  f.name = std::move(name);
  sim::RenderOptions ro;
  ro.colors = false;
  ro.noise = noise;
  ro.seed = seed;
  const PinholeIntrinsics K = PinholeIntrinsics::kinect_vga();
  sim::RenderResult r = sim::render(scene, T_world_sensor, K, ro);
  if (!r.ok()) {
    f.message = r.message;
    return f;
  }
  f.valves = sim::ground_truth(scene, T_world_sensor, K, &r).valves;
  f.cloud = std::move(r.cloud);
  f.ok = true;
  return f;
}

/// Frame i (0..49) of the paper's evaluation set, on clean walls (Kinect
/// noise) or on plant walls (harsh noise).
inline ValveFrame experiment_frame(int i, sim::ExperimentScenes scenes = sim::ExperimentScenes::kCleanWall,
                                   std::uint64_t seed = 2016) {
  sim::ExperimentSetOptions o;
  o.seed = seed;
  o.scenes = scenes;
  sim::ExperimentSetResult set = sim::make_experiment_frame(o, i);
  if (!set.ok()) {
    ValveFrame f;
    f.message = set.message;
    return f;
  }
  const sim::ExperimentFrame& e = set.frames.front();
  return render_valve_frame(e.scene, e.T_world_sensor, e.render_seed, e.noise,
                            std::string(sim::experiment_scenes_name(scenes)) + " experiment " + std::to_string(i));
}

/// A plant wall with distractors, seen from its default viewpoint (1.8 m).
inline ValveFrame plant_wall_frame(std::uint64_t seed, bool harsh = false) {
  sim::PlantWallOptions o;
  o.seed = seed;
  sim::SceneResult s = sim::make_plant_wall_scene(o);
  if (!s.ok()) {
    ValveFrame f;
    f.message = s.message;
    return f;
  }
  return render_valve_frame(s.scene, s.scene.T_world_sensor_default, seed * 7919 + 1,
                            harsh ? sim::DepthNoiseOptions::harsh() : sim::DepthNoiseOptions::kinect(),
                            "plant wall " + std::to_string(seed));
}

struct ValveScore {
  std::size_t valves = 0;            ///< ground-truth valves with at least min_ring_points ring points
  std::size_t found = 0;             ///< of those, matched by a detection
  std::size_t detections = 0;
  std::size_t false_detections = 0;  ///< detections whose ring points are mostly not on a valve
  std::size_t duplicates = 0;        ///< detections on a valve that match none (off centre or a second circle)
  std::size_t radius_off = 0;        ///< matches whose radius is more than 10 % off (a circle through part of the wheel)
  std::vector<double> centre_error_m, axis_error_deg, radius_error_m;
  std::vector<std::string> misses;   ///< frame names of missed valves and false detections (for messages)

  double recall() const { return valves ? double(found) / double(valves) : 1.0; }
  double false_rate() const { return detections ? double(false_detections) / double(detections) : 0.0; }
  static double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  }
  static double percentile(std::vector<double> v, double q) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, std::size_t(q * double(v.size())))];
  }
};

/// Scores one frame's detections; valves with fewer than `min_ring_points`
/// returned ring points (out of view, hidden) do not count toward recall,
/// but a detection on them is not false either.
inline void score_valves(const ValveFrame& f, const ClusterModelsResult& r, ValveScore* s,
                         std::size_t min_ring_points = 50) {
  std::vector<bool> used(f.valves.size(), false);
  for (const ValveDetection& d : r.valves) {
    ++s->detections;
    int best = -1;
    double best_d = 1e9;
    for (std::size_t k = 0; k < f.valves.size(); ++k) {
      const double dist = (d.ring.centre - f.valves[k].centre_sensor).norm();
      if (!used[k] && dist < std::max(0.5 * f.valves[k].ring_radius_m, 0.03) && dist < best_d) {
        best = int(k);
        best_d = dist;
      }
    }
    if (best < 0) {
      std::size_t on_valve = 0;
      for (std::uint32_t i : d.inliers) {
        const std::uint32_t l = f.cloud.labels[i];
        for (const sim::ValveTruth& t : f.valves) on_valve += l >= t.ring_label && l < t.ring_label + sim::kLabelsPerObject ? 1 : 0;
      }
      const bool is_false = 2 * on_valve <= d.inliers.size();
      ++(is_false ? s->false_detections : s->duplicates);
      s->misses.push_back(f.name + (is_false ? ": false detection R " : ": duplicate R ") + std::to_string(d.ring.radius));
      continue;
    }
    used[best] = true;
    const sim::ValveTruth& t = f.valves[best];
    if (t.ring_returned_points < min_ring_points) continue;
    s->centre_error_m.push_back(best_d);
    const double c = std::min(1.0, std::abs(d.ring.normal.dot(t.normal_sensor)));
    s->axis_error_deg.push_back(std::acos(c) * 180.0 / kPi<double>);
    s->radius_error_m.push_back(std::abs(d.ring.radius - t.ring_radius_m));
    if (std::abs(d.ring.radius - t.ring_radius_m) > 0.1 * t.ring_radius_m) {
      ++s->radius_off;
      s->misses.push_back(f.name + ": radius " + std::to_string(d.ring.radius) + " for " + std::to_string(t.ring_radius_m));
    }
  }
  for (std::size_t k = 0; k < f.valves.size(); ++k) {
    if (f.valves[k].ring_returned_points < min_ring_points) continue;
    ++s->valves;
    if (used[k]) {
      ++s->found;
    } else {
      s->misses.push_back(f.name + ": missed valve R " + std::to_string(f.valves[k].ring_radius_m) + " at " +
                          std::to_string(f.valves[k].distance_m) + " m");
    }
  }
}

}  // namespace cpatch::testing
