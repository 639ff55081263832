// The object-grasp task: a simulated table scene (always) and the real
// Kinect frames (skipped when CPATCH_DATA_DIR is absent).

#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "cpatch/pcl/pcd_io.hpp"
#include "cpatch/sim/renderer.hpp"
#include "cpatch/sim/table_scene.hpp"
#include "cpatch/task/object_grasp_task.hpp"

namespace cpatch {
namespace {

/// Checks that every grasp sits on its object's patch, faces the sensor
/// within the orientation limit and is a unit rotation.
void expect_sane_grasps(const ObjectGraspResult& r, double max_z_deg) {
  for (const ObjectGraspObject& o : r.objects) {
    if (!o.grasp.found()) continue;
    const RigidTransformd& T = o.grasp.T_sensor_hand;
    EXPECT_LT((T.rotation.transpose() * T.rotation - Mat3d::Identity()).norm(), 1e-6);
    const double z = angle_between<double>(T.rotation.col(2), Vec3d(-T.translation)) * 180.0 / kPi<double>;
    EXPECT_LE(z, max_z_deg + 1e-9);
    ASSERT_GE(o.grasp.candidate, 0);
    EXPECT_EQ(o.patches[static_cast<std::size_t>(o.grasp.candidate)].status, PatchStatus::kSelected);
    // On the object: within the object's extent of its centroid (0.3 m covers the scenes' objects).
    EXPECT_LT((T.translation - o.centroid).norm(), 0.3);
  }
}

TEST(ObjectGraspTask, OneGraspPerObjectOnASimulatedTable) {
  sim::TableSceneOptions so;
  so.seed = 4;
  const sim::SceneResult scene = sim::make_table_scene(so);
  ASSERT_TRUE(scene.ok()) << scene.message;
  sim::RenderOptions ro;
  ro.seed = 4;
  const sim::RenderResult render = sim::render(scene.scene, scene.scene.T_world_sensor_default,
                                               PinholeIntrinsics::kinect_vga(), ro);
  ASSERT_TRUE(render.ok());
  ObjectGraspTask task;
  ObjectGraspResult r;
  task.run(render.cloud, &r);
  ASSERT_TRUE(r.ok()) << r.message;
  // 6 objects on the table; the segmentation may split, merge or drop some,
  // and a box seen edge-on may offer no patch facing the sensor.
  EXPECT_GE(r.objects.size(), 2u);
  int grasps = 0;
  for (const ObjectGraspObject& o : r.objects) grasps += o.grasp.found() ? 1 : 0;
  EXPECT_GE(grasps, 1);
  expect_sane_grasps(r, task.options().pipeline.stage<OrientationStage>().options.max_z_angle_deg);
  EXPECT_GT(r.timings.get("total"), 0.0);
}

TEST(ObjectGraspTask, BadInputGetsAStatus) {
  ObjectGraspTask task;
  ObjectGraspResult r;
  task.run(OrganizedCloud(), &r);
  EXPECT_EQ(r.status, ObjectGraspStatus::kNotOrganized);
  task.run(OrganizedCloud(32, 24), &r);  // all NaN
  EXPECT_EQ(r.status, ObjectGraspStatus::kNoValidPoints);
  ObjectGraspOptions bad;
  bad.seeds_per_object = 0;
  ObjectGraspTask invalid(bad);
  invalid.run(OrganizedCloud(32, 24), &r);
  EXPECT_EQ(r.status, ObjectGraspStatus::kInvalidOptions);
  EXPECT_NE(r.message.find("seeds_per_object"), std::string::npos) << r.message;
}

TEST(ObjectGraspTask, RealKinectFrames) {
  namespace fs = std::filesystem;
  const fs::path dir(CPATCH_DATA_DIR);
  if (!fs::exists(dir / "mosd" / "learn0.pcd")) GTEST_SKIP() << "no data in " << dir;
  ObjectGraspTask task;
  for (const fs::path& p : {dir / "mosd" / "learn0.pcd", dir / "mosd" / "learn5.pcd",
                           dir / "table_scene_mug_stereo_textured.pcd"}) {
    if (!fs::exists(p)) continue;
    const PcdReadResult read = read_pcd(p.string());
    ASSERT_TRUE(read.ok()) << read.message;
    ObjectGraspResult r;
    task.run(read.cloud, &r);
    ASSERT_TRUE(r.ok()) << p << ": " << r.message;
    EXPECT_GE(r.objects.size(), 1u) << p;
    int grasps = 0;
    for (const ObjectGraspObject& o : r.objects) grasps += o.grasp.found() ? 1 : 0;
    EXPECT_GE(grasps, 1) << p;
    expect_sane_grasps(r, task.options().pipeline.stage<OrientationStage>().options.max_z_angle_deg);
  }
}

}  // namespace
}  // namespace cpatch
