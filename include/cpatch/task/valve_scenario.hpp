#pragma once
/// \file
/// Simulated valve-turning scenarios: a rendered frame of a sim scene, its
/// ground truth, and the COMAN-like robot standing in front of a chosen
/// valve, as in the paper's experiments (the valve 30-40 cm in front of the
/// torso, at the right hand). The robot's placement is part of the scenario
/// (where the robot walked to), so it uses the scene's valve; the task never
/// sees it, only the rendered cloud and T_sensor_base.

#include <string>

#include "cpatch/robot/models.hpp"
#include "cpatch/sim/ground_truth.hpp"
#include "cpatch/sim/plant_wall.hpp"
#include "cpatch/sim/renderer.hpp"

namespace cpatch {

/// Where the valve centre sits in the COMAN-like pelvis frame (x forward,
/// y left, z up) [m]: in front of the right shoulder.
inline const Vec3d kValveInPelvis{0.42, -0.16, 0.42};

/// The pelvis pose in the world for a robot facing the valve along the
/// horizontal part of its axis (the wall normal), z up, with the valve
/// centre at `valve_in_base`.
inline RigidTransformd pelvis_facing_valve(const sim::ValveInstance& v, const Vec3d& valve_in_base = kValveInPelvis) {
  Vec3d back(v.axis_world.x(), v.axis_world.y(), 0.0);  // from the valve toward the robot
  if (back.norm() < 1e-6) back = Vec3d::UnitY();
  const Vec3d x = -back.normalized(), z = Vec3d::UnitZ(), y = z.cross(x);
  Mat3d R;
  R << x, y, z;
  return {R, v.centre_world - R * valve_in_base};
}

struct ValveScenario {
  sim::RenderResult render;         ///< the frame (cloud with intrinsics, labels)
  sim::SceneTruth truth;            ///< every valve and object seen from the sensor
  RigidTransformd T_world_sensor;
  RigidTransformd T_sensor_base;    ///< the COMAN-like pelvis in the sensor frame
  bool ok() const { return render.ok(); }
};

/// Renders `scene` from T_world_sensor and places the robot in front of
/// valve `valve` (its pelvis pose from pelvis_facing_valve).
inline ValveScenario make_valve_scenario(const sim::Scene& scene, const RigidTransformd& T_world_sensor,
                                         const sim::RenderOptions& render_options, std::size_t valve = 0) {
  ValveScenario s;
  s.T_world_sensor = T_world_sensor;
  const PinholeIntrinsics K = PinholeIntrinsics::kinect_vga();
  s.render = sim::Renderer().render(scene, T_world_sensor, K, render_options);
  if (!s.render.ok()) return s;
  s.truth = sim::ground_truth(scene, T_world_sensor, K, &s.render);
  if (valve < scene.valves.size()) {
    s.T_sensor_base = T_world_sensor.inverse() * pelvis_facing_valve(scene.valves[valve]);
  }
  return s;
}

}  // namespace cpatch
