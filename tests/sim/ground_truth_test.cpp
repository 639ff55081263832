#include "cpatch/sim/ground_truth.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "cpatch/sim/renderer.hpp"
#include "cpatch/sim/valve_scene.hpp"
#include "sim_test_support.hpp"

namespace cpatch::sim {
namespace {

using test::kK;

TEST(GroundTruth, ValveInTheSensorFrame) {
  ValveSceneOptions o;
  o.tilt_deg = 15;
  o.tilt_azimuth_deg = 200;
  o.sensor_yaw_deg = -35;
  o.sensor_pitch_deg = 10;
  o.sensor_distance_m = 1.4;
  const SceneResult r = make_valve_scene(o);
  ASSERT_TRUE(r.ok()) << r.message;
  const RigidTransformd& T = r.scene.T_world_sensor_default;
  RenderOptions ro;
  ro.noise.reset();
  const RenderResult img = render(r.scene, T, kK, ro);
  const SceneTruth t = ground_truth(r.scene, T, kK, &img);
  ASSERT_EQ(t.valves.size(), 1u);
  const ValveTruth& v = t.valves[0];
  EXPECT_NEAR(v.distance_m, 1.4, 1e-9);
  EXPECT_NEAR(v.normal_sensor.norm(), 1.0, 1e-12);
  EXPECT_GT(v.normal_sensor.dot(-v.centre_sensor), 0.0);  // toward the sensor
  EXPECT_NEAR((T.rotation * v.normal_sensor - v.axis_world).norm(), 0.0, 1e-12);  // here the axis faces the sensor
  EXPECT_NEAR((T * v.centre_sensor - v.centre_world).norm(), 0.0, 1e-12);
  EXPECT_NEAR(v.outer_radius_m, v.ring_radius_m + v.tube_radius_m, 1e-15);
  EXPECT_NEAR(v.inner_radius_m, v.ring_radius_m - v.tube_radius_m, 1e-15);
  EXPECT_NEAR((v.T_sensor_valve.rotation.col(2) - v.normal_sensor).norm(), 0.0, 1e-12);
  EXPECT_NEAR((v.T_sensor_valve.translation - v.centre_sensor).norm(), 0.0, 1e-12);
  // The ring's returned points, in the sensor frame, are within the tube
  // around the centre circle the truth describes.
  std::size_t ring = 0;
  for (std::size_t i = 0; i < img.cloud.size(); ++i) {
    if (img.cloud.labels[i] != v.ring_label) continue;
    ++ring;
    const Vec3d d = img.cloud.points[i].cast<double>() - v.centre_sensor;
    const double axial = d.dot(v.normal_sensor), radial = (d - axial * v.normal_sensor).norm();
    ASSERT_NEAR(std::hypot(radial - v.ring_radius_m, axial), v.tube_radius_m, 1e-5);
  }
  EXPECT_EQ(ring, v.ring_returned_points);
  EXPECT_EQ(v.ring_hit_pixels, v.ring_returned_points);  // clean render: every hit returns
  EXPECT_GT(ring, 1000u);
  // The view angle: axis tilted 15 deg, sensor 35 deg round and 10 up.
  EXPECT_GT(v.view_angle_deg, 20.0);
  EXPECT_LT(v.view_angle_deg, 60.0);
}

TEST(GroundTruth, NormalFlipsToFaceTheSensor) {
  ValveSceneOptions o;
  SceneResult r = make_valve_scene(o);
  ASSERT_TRUE(r.ok());
  r.scene.valves[0].axis_world = -r.scene.valves[0].axis_world;  // as if the axis were stored the other way
  const SceneTruth t = ground_truth(r.scene, r.scene.T_world_sensor_default, kK);
  EXPECT_GT(t.valves[0].normal_sensor.dot(-t.valves[0].centre_sensor), 0.0);
  EXPECT_NEAR(t.valves[0].view_angle_deg, 0.0, 1e-6);
}

TEST(GroundTruth, ObjectsCarryPosesLabelsAndPixelCounts) {
  const SceneResult r = make_valve_scene({});
  const RigidTransformd& T = r.scene.T_world_sensor_default;
  const RenderResult img = render(r.scene, T, kK);  // Kinect noise: some pixels drop
  const SceneTruth t = ground_truth(r.scene, T, kK, &img);
  ASSERT_EQ(t.objects.size(), r.scene.objects.size());
  std::size_t total_hits = 0;
  for (const ObjectTruth& o : t.objects) {
    EXPECT_NEAR((T * o.T_sensor_object.translation - o.T_world_object.translation).norm(), 0.0, 1e-12);
    EXPECT_LE(o.returned_points, o.hit_pixels);
    total_hits += o.hit_pixels;
  }
  std::size_t any = 0;
  for (const std::uint32_t l : img.true_labels) any += l != kLabelNoReturn;
  EXPECT_EQ(total_hits, any);
  EXPECT_EQ(t.objects[0].kind, ObjectKind::kWall);
  EXPECT_GT(t.objects[0].hit_pixels, 200000u);
  // Without a render the counts are zero and the geometry is still there.
  const SceneTruth bare = ground_truth(r.scene, T, kK);
  EXPECT_EQ(bare.objects[0].hit_pixels, 0u);
  EXPECT_EQ(bare.valves[0].ring_radius_m, t.valves[0].ring_radius_m);
}

}  // namespace
}  // namespace cpatch::sim
