#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "cpatch/sim/experiment_set.hpp"
#include "cpatch/sim/ground_truth.hpp"
#include "cpatch/sim/plant_wall.hpp"
#include "cpatch/sim/renderer.hpp"
#include "cpatch/sim/table_scene.hpp"
#include "cpatch/sim/valve_scene.hpp"
#include "sim_test_support.hpp"

namespace cpatch::sim {
namespace {

using test::kK;
using test::noiseless;

double deg(double rad) { return rad * 180.0 / kPi<double>; }

TEST(ValveScene, DefaultSceneHasTheDocumentedGeometry) {
  const SceneResult r = make_valve_scene({});
  ASSERT_TRUE(r.ok()) << r.message;
  const Scene& s = r.scene;
  ASSERT_TRUE(s.validate());
  ASSERT_EQ(s.valves.size(), 1u);
  const ValveInstance& v = s.valves[0];
  const ValveOptions d;
  EXPECT_EQ(v.ring_radius_m, d.ring_radius_m);
  EXPECT_EQ(v.tube_radius_m, d.tube_radius_m);
  EXPECT_NEAR(v.outer_radius_m(), d.ring_radius_m + d.tube_radius_m, 1e-15);
  EXPECT_NEAR((v.axis_world - Vec3d::UnitY()).norm(), 0.0, 1e-12);
  // The stem meets the wall: the centre is depth_behind_ring in front of it.
  EXPECT_NEAR(v.centre_world.y(), d.depth_behind_ring_m(), 1e-12);
  EXPECT_NEAR(v.centre_world.z(), 1.2, 1e-12);
  EXPECT_EQ(s.objects[v.object].label_min, 20u);
  EXPECT_EQ(s.objects[v.object].kind, ObjectKind::kValve);
  int spokes = 0;
  for (const Part& p : s.parts) spokes += p.label == 20 + kValveSpokes;
  EXPECT_EQ(spokes, d.spoke_count);
}

TEST(ValveScene, RenderedRingPointsLieOnTheTorus) {
  ValveSceneOptions o;
  o.tilt_deg = 25;
  o.tilt_azimuth_deg = 60;
  o.sensor_yaw_deg = 20;
  const SceneResult r = make_valve_scene(o);
  ASSERT_TRUE(r.ok()) << r.message;
  const ValveInstance& v = r.scene.valves[0];
  EXPECT_NEAR(deg(std::acos(v.axis_world.dot(Vec3d::UnitY()))), 25.0, 1e-9);
  const RenderResult img = render(r.scene, r.scene.T_world_sensor_default, kK, noiseless());
  ASSERT_TRUE(img.ok());
  const RigidTransformd T_sensor_valve =
      r.scene.T_world_sensor_default.inverse() * r.scene.objects[v.object].T_world_object;
  int ring = 0;
  for (std::size_t i = 0; i < img.cloud.size(); ++i) {
    if (img.cloud.labels[i] != 20) continue;
    ++ring;
    const Vec3d q = T_sensor_valve.inverse_apply(img.cloud.points[i].cast<double>());
    ASSERT_NEAR(std::hypot(std::hypot(q.x(), q.y()) - v.ring_radius_m, q.z()), v.tube_radius_m, 1e-5);
  }
  EXPECT_GT(ring, 3000);
}

TEST(ValveScene, TiltedStemStillReachesTheWall) {
  ValveSceneOptions o;
  o.tilt_deg = 30;
  o.valve.stem_length_m = 0.2;  // long enough for the tilted ring to clear the wall
  const SceneResult r = make_valve_scene(o);
  ASSERT_TRUE(r.ok()) << r.message;
  for (const Part& p : r.scene.parts) {
    if (p.label != 20 + kValveStem) continue;
    const Cylinder& c = std::get<Cylinder>(p.shape);
    const Vec3d back = p.T_world_part * Vec3d(0, 0, -c.half_length), front = p.T_world_part * Vec3d(0, 0, c.half_length);
    EXPECT_LT(std::min(back.y(), front.y()), -0.005);  // into the wall
  }
}

TEST(ValveScene, BadOptionsAreRejectedNamingTheField) {
  ValveSceneOptions o;
  o.valve.tube_radius_m = 0.2;
  SceneResult r = make_valve_scene(o);
  EXPECT_EQ(r.status, SceneStatus::kInvalidOptions);
  EXPECT_NE(r.message.find("ValveOptions.tube_radius_m"), std::string::npos) << r.message;
  o = {};
  o.valve.spoke_count = 13;
  EXPECT_NE(make_valve_scene(o).message.find("ValveOptions.spoke_count"), std::string::npos);
  o = {};
  o.valve.hub_radius_m = 0.11;  // wider than the hole
  EXPECT_NE(make_valve_scene(o).message.find("ValveOptions.hub_radius_m"), std::string::npos);
  o = {};
  o.valve.knob_count = 1;
  o.valve.knob_length_m = 0.001;
  EXPECT_NE(make_valve_scene(o).message.find("ValveOptions.knob_length_m"), std::string::npos);
  o = {};
  o.tilt_deg = 60;  // the ring would cut the wall with the default stem
  r = make_valve_scene(o);
  EXPECT_NE(r.message.find("ValveSceneOptions.tilt_deg"), std::string::npos) << r.message;
  o = {};
  o.centre_height_m = std::nan("");
  EXPECT_NE(make_valve_scene(o).message.find("centre_height_m"), std::string::npos);
  o = {};
  o.sensor_yaw_deg = 90;
  EXPECT_NE(make_valve_scene(o).message.find("sensor_yaw_deg"), std::string::npos);
  EXPECT_TRUE(make_valve_scene(o).scene.parts.empty());
}

TEST(ValveModel, FromOuterRadiusFollowsThePapersDefinition) {
  for (const double outer : {0.07, 0.12, 0.2}) {
    for (const double thickness : {0.03, 0.05}) {
      const ValveOptions v = ValveOptions::from_outer_radius(outer, thickness);
      EXPECT_NEAR(v.ring_radius_m + v.tube_radius_m, outer, 1e-15);
      EXPECT_NEAR(2.0 * v.tube_radius_m, thickness, 1e-15);
      std::string why;
      EXPECT_TRUE(v.validate(&why)) << why;
    }
  }
}

TEST(PlantWall, IsDeterministicFromItsSeed) {
  PlantWallOptions o;
  const SceneResult a = make_plant_wall_scene(o), b = make_plant_wall_scene(o);
  ASSERT_TRUE(a.ok()) << a.message;
  ASSERT_EQ(a.scene.parts.size(), b.scene.parts.size());
  for (std::size_t i = 0; i < a.scene.parts.size(); ++i) {
    EXPECT_EQ(a.scene.parts[i].T_world_part.translation, b.scene.parts[i].T_world_part.translation);
    EXPECT_EQ(a.scene.parts[i].label, b.scene.parts[i].label);
  }
  o.seed = 2;
  const SceneResult c = make_plant_wall_scene(o);
  EXPECT_NE(c.scene.valves[0].centre_world, a.scene.valves[0].centre_world);
}

TEST(PlantWall, HasTheHardCasesAcrossSeeds) {
  // Over 20 seeds: valves come first (labels 20, 30, ...), sizes in range,
  // axes tilted within the limit, and the scene has pipes, occluders that
  // hide part of a ring, knobs, and distractors of every kind.
  int occluded_rings = 0, knobs = 0, pipe_valves = 0;
  std::set<ObjectKind> kinds;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    PlantWallOptions o;
    o.seed = seed;
    const SceneResult r = make_plant_wall_scene(o);
    ASSERT_TRUE(r.ok()) << r.message;
    ASSERT_TRUE(r.scene.validate());
    ASSERT_EQ(r.scene.valves.size(), 2u);
    for (std::size_t k = 0; k < r.scene.valves.size(); ++k) {
      const ValveInstance& v = r.scene.valves[k];
      EXPECT_EQ(r.scene.objects[v.object].label_min, object_label_base(k));
      EXPECT_GE(v.outer_radius_m(), o.min_outer_radius_m - 1e-12);
      EXPECT_LE(v.outer_radius_m(), o.max_outer_radius_m + 1e-12);
      EXPECT_LE(deg(std::acos(v.axis_world.y())), o.max_tilt_deg + 1e-9);
      // The tilted ring clears the wall: its lowest y is c.y - R sin(tilt) - r.
      const double sin_tilt = std::sqrt(1.0 - v.axis_world.y() * v.axis_world.y());
      EXPECT_GT(v.centre_world.y() - v.ring_radius_m * sin_tilt - v.tube_radius_m, 0.02);
      knobs += v.knob_count;
    }
    for (const ObjectInfo& obj : r.scene.objects) {
      kinds.insert(obj.kind);
      pipe_valves += obj.name.rfind("valve_pipe_", 0) == 0;
    }
    // Occlusion, measured: the ring's pixels with and without the occluders.
    Scene bare = r.scene;
    std::vector<Part> kept;
    for (const Part& p : bare.parts) {
      if (bare.objects[p.object].kind != ObjectKind::kOccluder) kept.push_back(p);
    }
    if (kept.size() == bare.parts.size()) continue;
    bare.parts = kept;
    const RenderResult with = render(r.scene, r.scene.T_world_sensor_default, kK, noiseless());
    const RenderResult without = render(bare, r.scene.T_world_sensor_default, kK, noiseless());
    const SceneTruth tw = ground_truth(r.scene, r.scene.T_world_sensor_default, kK, &with);
    const SceneTruth to = ground_truth(bare, r.scene.T_world_sensor_default, kK, &without);
    for (std::size_t k = 0; k < tw.valves.size(); ++k) {
      EXPECT_LE(tw.valves[k].ring_hit_pixels, to.valves[k].ring_hit_pixels);
      occluded_rings += tw.valves[k].ring_hit_pixels < 0.95 * to.valves[k].ring_hit_pixels;
    }
  }
  EXPECT_GE(occluded_rings, 5);
  EXPECT_GE(knobs, 5);
  EXPECT_GE(pipe_valves, 10);
  for (const ObjectKind k : {ObjectKind::kPipe, ObjectKind::kOccluder, ObjectKind::kGauge, ObjectKind::kElbow,
                             ObjectKind::kSphere, ObjectKind::kBox}) {
    EXPECT_EQ(kinds.count(k), 1u) << to_string(k);
  }
}

TEST(PlantWall, ValvesAreVisibleFromTheDefaultView) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    PlantWallOptions o;
    o.seed = seed;
    const SceneResult r = make_plant_wall_scene(o);
    RenderOptions ro;
    ro.noise = DepthNoiseOptions::harsh();
    const RenderResult img = render(r.scene, r.scene.T_world_sensor_default, kK, ro);
    ASSERT_TRUE(img.ok());
    const SceneTruth t = ground_truth(r.scene, r.scene.T_world_sensor_default, kK, &img);
    for (const ValveTruth& v : t.valves) EXPECT_GT(v.ring_returned_points, 200u) << "seed " << seed;
  }
}

TEST(PlantWall, BadOptionsAreRejectedNamingTheField) {
  PlantWallOptions o;
  o.valve_count = 0;
  EXPECT_NE(make_plant_wall_scene(o).message.find("PlantWallOptions.valve_count"), std::string::npos);
  o = {};
  o.max_tilt_deg = 50;
  EXPECT_NE(make_plant_wall_scene(o).message.find("max_tilt_deg"), std::string::npos);
  o = {};
  o.min_outer_radius_m = 0.3;  // above the maximum
  EXPECT_NE(make_plant_wall_scene(o).message.find("min_outer_radius_m"), std::string::npos);
  o = {};
  o.occluder_probability = std::nan("");
  EXPECT_NE(make_plant_wall_scene(o).message.find("occluder_probability"), std::string::npos);
  o = {};
  o.distractor_count = -1;
  const SceneResult r = make_plant_wall_scene(o);
  EXPECT_EQ(r.status, SceneStatus::kInvalidOptions);
  EXPECT_NE(r.message.find("distractor_count"), std::string::npos);
}

TEST(TableScene, ObjectsStandOnTheTableWithoutOverlap) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    TableSceneOptions o;
    o.seed = seed;
    const SceneResult r = make_table_scene(o);
    ASSERT_TRUE(r.ok()) << r.message;
    ASSERT_TRUE(r.scene.validate());
    std::vector<const ObjectInfo*> things;
    for (const ObjectInfo& obj : r.scene.objects) {
      if (obj.background) continue;
      things.push_back(&obj);
      EXPECT_NEAR(obj.T_world_object.translation.z(), o.table_height_m, 1e-12);
      EXPECT_LE(std::abs(obj.T_world_object.translation.x()), 0.5 * o.table_width_m);
      EXPECT_LE(std::abs(obj.T_world_object.translation.y() - o.table_y()), 0.5 * o.table_depth_m);
    }
    EXPECT_GE(things.size(), 4u);  // placement may skip an object that does not fit, rarely
    for (std::size_t i = 0; i < things.size(); ++i) {
      for (std::size_t j = i + 1; j < things.size(); ++j) {
        const Vec3d d = things[i]->T_world_object.translation - things[j]->T_world_object.translation;
        EXPECT_GT(d.norm(), 0.05) << things[i]->name << " / " << things[j]->name;
      }
    }
  }
}

TEST(TableScene, MugsShowTheirInsideAndTheTablePlaneIsLabelled) {
  TableSceneOptions o;
  o.mug_count = 3;
  o.can_count = o.box_count = o.bowl_count = 0;
  o.sensor_elevation_deg = 60;
  const SceneResult r = make_table_scene(o);
  const RenderResult img = render(r.scene, r.scene.T_world_sensor_default, kK, noiseless());
  ASSERT_TRUE(img.ok());
  std::size_t table = 0, on_plane = 0;
  for (std::size_t i = 0; i < img.cloud.size(); ++i) {
    if (img.cloud.labels[i] != kLabelTableTop) continue;
    ++table;
    // Table-top pixels lie on the top plane, or on the 3 cm edge of the slab.
    const Vec3d p_world = r.scene.T_world_sensor_default * img.cloud.points[i].cast<double>();
    ASSERT_GT(p_world.z(), o.table_height_m - 0.03 - 1e-4);
    ASSERT_LT(p_world.z(), o.table_height_m + 1e-4);
    on_plane += std::abs(p_world.z() - o.table_height_m) < 1e-4;
  }
  EXPECT_GT(table, 50000u);
  EXPECT_GT(on_plane, 0.95 * table);
  // Inside a mug seen from above, some body pixels lie below the rim and
  // inside the outer wall (on the inner wall or bottom): the ray went
  // through the opening.
  const RigidTransformd T_world_sensor = r.scene.T_world_sensor_default;
  int handles = 0;
  for (const ObjectInfo& mug : r.scene.objects) {
    if (mug.kind != ObjectKind::kMug) continue;
    const double radius = mug.sizes.at("radius_m"), height = mug.sizes.at("height_m");
    int inside = 0, handle = 0;
    for (std::size_t i = 0; i < img.cloud.size(); ++i) {
      if (img.cloud.labels[i] < mug.label_min || img.cloud.labels[i] > mug.label_max) continue;
      handle += img.cloud.labels[i] == mug.label_min + 1;
      const Vec3d q = mug.T_world_object.inverse_apply(T_world_sensor * img.cloud.points[i].cast<double>());
      inside += std::hypot(q.x(), q.y()) < radius - 0.003 && q.z() < height - 0.01;  // inner wall: r - 4 mm
    }
    EXPECT_GT(inside, 30) << mug.name;
    handles += handle;
  }
  EXPECT_GT(handles, 50);  // the handles (label + 1) show, for at least some mugs
}

TEST(TableScene, BadOptionsAreRejectedNamingTheField) {
  TableSceneOptions o;
  o.mug_count = 9;
  EXPECT_NE(make_table_scene(o).message.find("TableSceneOptions.mug_count"), std::string::npos);
  o = {};
  o.table_height_m = 2;
  EXPECT_NE(make_table_scene(o).message.find("table_height_m"), std::string::npos);
  o = {};
  o.sensor_elevation_deg = 90;
  EXPECT_NE(make_table_scene(o).message.find("sensor_elevation_deg"), std::string::npos);
}

TEST(ExperimentSet, TenValvesFiveViewsStratifiedAndDeterministic) {
  const ExperimentSetOptions o;
  const ExperimentSetResult set = make_experiment_set(o);
  ASSERT_TRUE(set.ok()) << set.message;
  ASSERT_EQ(set.frames.size(), 50u);
  std::set<int> distance_bins, radius_bins;
  for (const ExperimentFrame& f : set.frames) {
    EXPECT_EQ(f.index, f.valve * 5 + f.view);
    EXPECT_EQ(f.view_angle_deg, o.view_angles_deg[f.view]);
    EXPECT_GE(f.distance_m, 0.5);
    EXPECT_LE(f.distance_m, 3.0);
    distance_bins.insert(static_cast<int>((f.distance_m - 0.5) / (2.5 / 50)));
    const ValveInstance& v = f.scene.valves.at(0);
    EXPECT_GE(v.outer_radius_m(), 0.07);
    EXPECT_LE(v.outer_radius_m(), 0.20);
    EXPECT_GE(2 * v.tube_radius_m, 0.03 - 1e-12);
    EXPECT_LE(2 * v.tube_radius_m, 0.05 + 1e-12);
    EXPECT_GE(v.spoke_count, 3);
    EXPECT_LE(v.spoke_count, 5);
    radius_bins.insert(static_cast<int>((v.outer_radius_m() - 0.07) / 0.013));
    // The sensor is where the frame says, looking at the valve centre.
    const Vec3d c_sensor = f.T_world_sensor.inverse() * v.centre_world;
    EXPECT_NEAR(c_sensor.norm(), f.distance_m, 1e-9);
    EXPECT_NEAR(c_sensor.normalized().z(), 1.0, 1e-9);
    const SceneTruth t = ground_truth(f.scene, f.T_world_sensor, kK);
    const double expected = deg(std::acos(std::cos(f.view_angle_deg * kPi<double> / 180) *
                                          std::cos(f.elevation_deg * kPi<double> / 180)));
    EXPECT_NEAR(t.valves[0].view_angle_deg, expected, 1e-6);
  }
  EXPECT_EQ(distance_bins.size(), 50u);  // one distance per stratum
  EXPECT_EQ(radius_bins.size(), 10u);    // one valve per radius stratum
  const ExperimentSetResult again = make_experiment_set(o);
  const ExperimentSetResult single = make_experiment_frame(o, 37);
  ASSERT_TRUE(single.ok());
  EXPECT_EQ(single.frames[0].T_world_sensor.translation, set.frames[37].T_world_sensor.translation);
  EXPECT_EQ(single.frames[0].render_seed, set.frames[37].render_seed);
  EXPECT_EQ(again.frames[12].scene.valves[0].ring_radius_m, set.frames[12].scene.valves[0].ring_radius_m);
  ExperimentSetOptions other = o;
  other.seed = 7;
  EXPECT_NE(make_experiment_set(other).frames[12].distance_m, set.frames[12].distance_m);
}

TEST(ExperimentSet, EveryFrameSeesItsValve) {
  const ExperimentSetResult set = make_experiment_set({});
  Renderer renderer;
  RenderResult img;
  for (const ExperimentFrame& f : set.frames) {
    RenderOptions o;
    o.seed = f.render_seed;
    renderer.render(f.scene, f.T_world_sensor, kK, o, &img);
    ASSERT_TRUE(img.ok());
    const SceneTruth t = ground_truth(f.scene, f.T_world_sensor, kK, &img);
    EXPECT_GT(t.valves[0].ring_returned_points, 300u) << "frame " << f.index;
  }
}

TEST(ExperimentSet, PlantWallFramesKeepTheValvesAndTheirViewpoints) {
  ExperimentSetOptions o;
  o.scenes = ExperimentScenes::kPlantWall;
  const ExperimentSetResult set = make_experiment_set(o);
  const ExperimentSetResult clean = make_experiment_set({});
  ASSERT_TRUE(set.ok()) << set.message;
  ASSERT_EQ(set.frames.size(), 50u);
  double max_tilt = 0;
  Renderer renderer;
  RenderResult img;
  for (const ExperimentFrame& f : set.frames) {
    const ExperimentFrame& c = clean.frames[std::size_t(f.index)];
    EXPECT_EQ(f.valve, c.valve);
    EXPECT_EQ(f.distance_m, c.distance_m);
    EXPECT_EQ(f.elevation_deg, c.elevation_deg);
    // The clean set's valve size, in a scene with more in it.
    const ValveInstance& v = f.scene.valves.at(0);
    EXPECT_NEAR(v.ring_radius_m, c.scene.valves.at(0).ring_radius_m, 1e-12);
    EXPECT_NEAR(v.tube_radius_m, c.scene.valves.at(0).tube_radius_m, 1e-12);
    EXPECT_GT(f.scene.objects.size(), c.scene.objects.size() + 2);
    EXPECT_EQ(f.noise.random_dropout_probability, DepthNoiseOptions::harsh().random_dropout_probability);
    // One plant wall per valve, seen from all its viewpoints.
    const ExperimentFrame& first = set.frames[std::size_t(f.valve) * o.view_angles_deg.size()];
    EXPECT_EQ(v.centre_world, first.scene.valves.at(0).centre_world);
    EXPECT_EQ(f.scene.objects.size(), first.scene.objects.size());
    const double tilt = deg(std::acos(std::min(1.0, v.axis_world.y())));
    EXPECT_LE(tilt, 20.0 + 1e-9);
    max_tilt = std::max(max_tilt, tilt);
    // The viewpoints go around the valve's own (tilted) axis.
    const Vec3d c_sensor = f.T_world_sensor.inverse() * v.centre_world;
    EXPECT_NEAR(c_sensor.norm(), f.distance_m, 1e-9);
    EXPECT_NEAR(c_sensor.normalized().z(), 1.0, 1e-9);
    EXPECT_GT(f.T_world_sensor.translation.y(), 0.4) << "frame " << f.index << ": the sensor stays off the wall";
    RenderOptions ro;
    ro.seed = f.render_seed;
    ro.noise = f.noise;
    renderer.render(f.scene, f.T_world_sensor, kK, ro, &img);
    ASSERT_TRUE(img.ok());
    const SceneTruth t = ground_truth(f.scene, f.T_world_sensor, kK, &img);
    const double expected = deg(std::acos(std::cos(f.view_angle_deg * kPi<double> / 180) *
                                          std::cos(f.elevation_deg * kPi<double> / 180)));
    EXPECT_NEAR(t.valves[0].view_angle_deg, expected, 1e-6) << "frame " << f.index;
    EXPECT_GT(t.valves[0].ring_returned_points, 100u) << "frame " << f.index;
  }
  EXPECT_GT(max_tilt, 5.0);
  const ExperimentSetResult single = make_experiment_frame(o, 37);
  ASSERT_TRUE(single.ok());
  EXPECT_EQ(single.frames[0].T_world_sensor.translation, set.frames[37].T_world_sensor.translation);
  EXPECT_EQ(single.frames[0].scene.parts.size(), set.frames[37].scene.parts.size());
}

// Seeds 2019 (frame 34) and 2025 (frame 18) once drew a plant-wall view
// along the wall, a tilted axis turned away plus a 60 degree view, where the
// valve's own pipe hid the whole ring: no returned ring pixel, a frame that
// measures no method (seed 2021 frame 4 showed less than a quarter of it).
// Such a frame's elevation is drawn again. Without the redraw this test
// fails on those three frames.
TEST(ExperimentSet, PlantWallFramesShowTheirRingOnOtherSeeds) {
  Renderer renderer;
  RenderResult img;
  for (std::uint64_t seed = 2016; seed < 2026; ++seed) {
    ExperimentSetOptions o;
    o.seed = seed;
    o.scenes = ExperimentScenes::kPlantWall;
    for (int i = 0; i < o.frame_count(); ++i) {
      const ExperimentSetResult r = make_experiment_frame(o, i);
      ASSERT_TRUE(r.ok()) << r.message;
      const ExperimentFrame& f = r.frames[0];
      const ValveInstance& v = f.scene.valves.at(0);
      EXPECT_GE(detail::ring_front_in_sight(f.scene, v, f.T_world_sensor.translation), kMinRingFrontInSight)
          << "seed " << seed << " frame " << i;
      EXPECT_LE(std::abs(f.elevation_deg), o.max_elevation_deg);
      if (!((seed == 2019 && i == 34) || (seed == 2025 && i == 18))) continue;
      RenderOptions ro;
      ro.seed = f.render_seed;
      ro.noise = f.noise;
      renderer.render(f.scene, f.T_world_sensor, kK, ro, &img);
      ASSERT_TRUE(img.ok());
      EXPECT_GT(ground_truth(f.scene, f.T_world_sensor, kK, &img).valves[0].ring_returned_points, 300u)
          << "seed " << seed << " frame " << i;
    }
  }
}

// The sight test itself: a ring in the open is in full sight, and a wall
// between the sensor and the ring hides all of it.
TEST(ExperimentSet, RingFrontInSightSeesThroughNothingButTheRing) {
  const SceneResult r = make_valve_scene({});
  ASSERT_TRUE(r.ok()) << r.message;
  const ValveInstance& v = r.scene.valves.at(0);
  const Vec3d eye = v.centre_world + 1.5 * v.axis_world;
  EXPECT_EQ(detail::ring_front_in_sight(r.scene, v, eye), 1.0);
  Scene blocked = r.scene;
  const std::size_t screen = blocked.add_background("screen", ObjectKind::kWall, kLabelWall);
  blocked.add_part(screen, 0, Rectangle{1.0, 1.0}, pose_z_along(v.centre_world + 0.7 * v.axis_world, v.axis_world), Rgb{{90, 90, 90}});
  EXPECT_EQ(detail::ring_front_in_sight(blocked, v, eye), 0.0);
  // From behind the wall the ring is out of sight too.
  EXPECT_EQ(detail::ring_front_in_sight(r.scene, v, v.centre_world - 1.5 * v.axis_world), 0.0);
}

TEST(ExperimentSet, BadOptionsAndIndicesAreRejected) {
  ExperimentSetOptions o;
  EXPECT_NE(make_experiment_frame(o, 50).message.find("index = 50"), std::string::npos);
  EXPECT_EQ(make_experiment_frame(o, -1).status, SceneStatus::kInvalidOptions);
  o.view_angles_deg = {0, 90};
  EXPECT_NE(make_experiment_set(o).message.find("view_angles_deg"), std::string::npos);
  o = {};
  o.min_distance_m = 4;
  EXPECT_NE(make_experiment_set(o).message.find("ExperimentSetOptions.min_distance_m"), std::string::npos);
  o = {};
  o.max_ring_thickness_m = 0.07;
  EXPECT_NE(make_experiment_set(o).message.find("max_ring_thickness_m"), std::string::npos);
  o = {};
  o.plant_max_tilt_deg = 25;
  EXPECT_NE(make_experiment_set(o).message.find("plant_max_tilt_deg"), std::string::npos);
  o.plant_max_tilt_deg = NAN;
  EXPECT_NE(make_experiment_set(o).message.find("plant_max_tilt_deg"), std::string::npos);
  o = {};
  o.scenes = static_cast<ExperimentScenes>(7);
  EXPECT_NE(make_experiment_set(o).message.find("scenes"), std::string::npos);
}

}  // namespace
}  // namespace cpatch::sim
