#pragma once
// A simulated valve frame seen by the COMAN-like robot's head sensor, with
// what the refinement needs: the cloud, the ground-truth valve as the
// ObjectModel, seeds on the ring and brute-force r-ball neighbourhoods.
// Shared by the refinement tests and benchmarks; deterministic from the seed.
//
// Geometry: the world of sim::make_valve_scene (wall y = 0 facing +y, z up);
// the robot's pelvis is placed so that the valve centre sits at
// `valve_in_base` in the pelvis frame (x forward, y left, z up): in front of
// the right shoulder, 30-40 cm from the torso as in the paper's experiments.
// The valve is tilted up toward the head sensor by `tilt_deg`, so that the
// line of sight meets the ring within Step 10's 25 degrees.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "cpatch/refine/neighbourhood_list.hpp"
#include "cpatch/refine/object_model.hpp"
#include "cpatch/robot/models.hpp"
#include "cpatch/sim/sim.hpp"

namespace cpatch::testing {

struct ValveFrameOptions {
  Vec3d valve_in_base{0.50, -0.14, 0.40};  ///< valve centre in the pelvis frame [m]
  double tilt_deg = 30.0;                  ///< valve axis tilted up from the horizontal
  double tilt_azimuth_deg = 90.0;          ///< 90: the tilt turns the axis toward +z (up)
  double sensor_tilt_down = 0.45;          ///< head sensor pitch [rad]
  double ring_radius_m = 0.12;
  double tube_radius_m = 0.02;
  double hand_half_size_m = 0.04;  ///< r: the r-ball radius and the hand's half-size
  double oversampling = 1.2;       ///< p_s of the paper's Eq. 2
  int seeds = 0;                   ///< > 0 overrides Eq. 2
  bool noise = true;
  std::uint64_t seed = 7;
};

struct ValveFrame {
  sim::RenderResult render;
  sim::ValveTruth truth;
  ObjectModel<double> object;  ///< from the ground truth: centre, normal toward the sensor, R
  RigidTransformd T_sensor_base;
  std::vector<std::uint32_t> seed_indices;  ///< grid indices of the seeds, in angular order
  NeighbourhoodList neighbourhoods;         ///< r-balls around the seeds
  bool ok = false;
};

/// The paper's Eq. 2: n_s = p_s 2 pi R / 2 r, rounded up.
inline int seed_count(double oversampling, double radius, double hand_half_size) {
  return static_cast<int>(std::ceil(oversampling * 2.0 * kPi<double> * radius / (2.0 * hand_half_size)));
}

/// Seeds on the ring's pixels: the ring split into n equal angular sectors
/// about the valve axis, in each the ring point nearest the sector's middle
/// angle (a deterministic stand-in for the paper's uniform random pick).
inline std::vector<std::uint32_t> ring_seeds(const OrganizedCloud& cloud, const sim::ValveTruth& v, int n) {
  const Mat3d& R = v.T_sensor_valve.rotation;
  std::vector<double> best(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
  std::vector<std::uint32_t> seeds(static_cast<std::size_t>(n), std::numeric_limits<std::uint32_t>::max());
  const double sector = 2.0 * kPi<double> / n;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    if (cloud.labels[i] != v.ring_label || !cloud.points[i].allFinite()) continue;
    const Vec3d d = R.transpose() * (cloud.points[i].cast<double>() - v.centre_sensor);
    const double a = std::atan2(d.y(), d.x()) + kPi<double>;  // [0, 2 pi]
    const int k = std::min(n - 1, static_cast<int>(a / sector));
    const double off = std::abs(a - (k + 0.5) * sector);
    if (off < best[static_cast<std::size_t>(k)]) {
      best[static_cast<std::size_t>(k)] = off;
      seeds[static_cast<std::size_t>(k)] = static_cast<std::uint32_t>(i);
    }
  }
  seeds.erase(std::remove(seeds.begin(), seeds.end(), std::numeric_limits<std::uint32_t>::max()), seeds.end());
  return seeds;
}

/// All finite points within `radius` of each seed point, by brute force.
inline void brute_force_neighbourhoods(const OrganizedCloud& cloud, const std::vector<std::uint32_t>& seeds,
                                       double radius, NeighbourhoodList* out) {
  out->clear();
  std::vector<std::uint32_t> nb;
  const float r2 = static_cast<float>(radius * radius);
  for (const std::uint32_t s : seeds) {
    nb.clear();
    const Vec3f c = cloud.points[s];
    for (std::size_t i = 0; i < cloud.points.size(); ++i) {
      const Vec3f& p = cloud.points[i];
      if (p.allFinite() && (p - c).squaredNorm() <= r2) nb.push_back(static_cast<std::uint32_t>(i));
    }
    out->add(nb);
  }
}

inline ValveFrame make_valve_frame(const ValveFrameOptions& o = {}) {
  ValveFrame f;
  sim::ValveSceneOptions so;
  so.valve.ring_radius_m = o.ring_radius_m;
  so.valve.tube_radius_m = o.tube_radius_m;
  so.valve.stem_length_m = 0.15;  // room for the tilt in front of the wall
  so.tilt_deg = o.tilt_deg;
  so.tilt_azimuth_deg = o.tilt_azimuth_deg;
  const sim::SceneResult scene = sim::make_valve_scene(so);
  if (!scene.ok()) return f;
  const Vec3d centre_world = scene.scene.valves[0].centre_world;
  // Pelvis frame in the world: x forward = -y (toward the wall), y left = +x, z up.
  Mat3d R_world_base;
  R_world_base << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  const RigidTransformd T_world_base{R_world_base, centre_world - R_world_base * o.valve_in_base};
  f.T_sensor_base = coman_like_head_sensor_pose(o.sensor_tilt_down);
  const RigidTransformd T_world_sensor = T_world_base * f.T_sensor_base.inverse();
  sim::RenderOptions ro;
  if (!o.noise) ro.noise.reset();
  ro.seed = o.seed;
  const PinholeIntrinsics K = PinholeIntrinsics::kinect_vga();
  f.render = sim::Renderer().render(scene.scene, T_world_sensor, K, ro);
  if (!f.render.ok()) return f;
  f.truth = sim::ground_truth(scene.scene, T_world_sensor, K, &f.render).valves[0];
  f.object = ObjectModel<double>::circle(f.truth.centre_sensor, f.truth.normal_sensor, f.truth.ring_radius_m);
  const int n = o.seeds > 0 ? o.seeds : seed_count(o.oversampling, o.ring_radius_m, o.hand_half_size_m);
  f.seed_indices = ring_seeds(f.render.cloud, f.truth, n);
  brute_force_neighbourhoods(f.render.cloud, f.seed_indices, o.hand_half_size_m, &f.neighbourhoods);
  f.ok = !f.seed_indices.empty();
  return f;
}

}  // namespace cpatch::testing
