#pragma once
/// \file
/// The scene simulator, all of it: analytic scenes ray-cast into organized
/// clouds with a Kinect-like depth error model and exact ground truth, so the
/// method can be seen working and measured without a robot.
///
/// \code
///   #include "cpatch/sim/sim.hpp"
///   using namespace cpatch::sim;
///   SceneResult s = make_plant_wall_scene({});          // or make_valve_scene, make_table_scene
///   RenderOptions ro;
///   ro.noise = DepthNoiseOptions::harsh();              // nullopt for exact depths
///   RenderResult frame = render(s.scene, s.scene.T_world_sensor_default,
///                               cpatch::PinholeIntrinsics::kinect_vga(), ro);
///   SceneTruth truth = ground_truth(s.scene, s.scene.T_world_sensor_default,
///                                   cpatch::PinholeIntrinsics::kinect_vga(), &frame);
///   // frame.cloud: 640x480 OrganizedCloud (NaN = no return, labels, colours);
///   // truth.valves[k]: centre, normal toward the sensor, R, r, R + r, ...
///   // The fit's covariances: DisparityRangeError ro.noise->model (same numbers).
/// \endcode
///
/// Headers, one idea each:
/// - random.hpp: seeded, platform-independent uniform / normal variates;
/// - shapes.hpp, intersect.hpp: the primitives and their exact ray intersection;
/// - scene.hpp, poses.hpp: parts, objects, labels, pose helpers;
/// - valve_model.hpp: a valve wheel (and the radius definitions);
/// - valve_scene.hpp, plant_wall.hpp, table_scene.hpp, experiment_set.hpp: scenes;
/// - depth_noise.hpp: the sensor's errors; renderer.hpp: ray casting;
/// - ground_truth.hpp: the truth of a rendered view.
///
/// Everything is header-only and depends on cpatch core and sensor only.

#include "cpatch/sim/depth_noise.hpp"
#include "cpatch/sim/experiment_set.hpp"
#include "cpatch/sim/ground_truth.hpp"
#include "cpatch/sim/intersect.hpp"
#include "cpatch/sim/plant_wall.hpp"
#include "cpatch/sim/poses.hpp"
#include "cpatch/sim/random.hpp"
#include "cpatch/sim/renderer.hpp"
#include "cpatch/sim/scene.hpp"
#include "cpatch/sim/shapes.hpp"
#include "cpatch/sim/table_scene.hpp"
#include "cpatch/sim/valve_model.hpp"
#include "cpatch/sim/valve_scene.hpp"
