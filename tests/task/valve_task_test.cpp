// The valve task end to end on simulated frames, its bad-input statuses,
// and the pieces it reports with (patch status, timings, success criteria).

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "cpatch/refine/patch_status.hpp"
#include "cpatch/sim/valve_scene.hpp"
#include "cpatch/task/robot_choice.hpp"
#include "cpatch/task/valve_evaluation.hpp"
#include "cpatch/task/valve_scenario.hpp"
#include "cpatch/task/valve_task.hpp"

namespace cpatch {
namespace {

/// A valve (R = 12 cm, tube 2 cm) on a wall seen from `distance` at `yaw`,
/// Kinect noise, the COMAN-like robot in front of it.
ValveScenario wall_valve(double distance = 1.2, double yaw_deg = 0.0, std::uint64_t seed = 3) {
  sim::ValveSceneOptions so;
  so.valve.ring_radius_m = 0.12;
  so.valve.tube_radius_m = 0.02;
  so.sensor_distance_m = distance;
  so.sensor_yaw_deg = yaw_deg;
  const sim::SceneResult scene = sim::make_valve_scene(so);
  sim::RenderOptions ro;
  ro.seed = seed;
  return make_valve_scenario(scene.scene, scene.scene.T_world_sensor_default, ro, 0);
}

struct TaskRun {
  ValveScenario scenario;
  ValveTaskResult result;
  std::vector<ValveMatch> matches;
};

TaskRun run_task(bool baseline, double distance = 1.2, double yaw_deg = 0.0) {
  TaskRun r;
  r.scenario = wall_valve(distance, yaw_deg);
  ValveTaskOptions o;
  o.baseline = baseline;
  ValveTask task(make_coman_like_upper_body(r.scenario.T_sensor_base), o);
  task.run(r.scenario.render.cloud, &r.result);
  r.matches = match_valves(r.result, r.scenario.truth.valves);
  return r;
}

TEST(ValveTask, FindsTheValveAndAGraspOnTheRing) {
  const TaskRun r = run_task(false);
  ASSERT_TRUE(r.scenario.ok());
  ASSERT_TRUE(r.result.ok()) << r.result.message;
  ASSERT_EQ(r.result.valves.size(), 1u);
  const ValveMatch& m = r.matches[0];
  ASSERT_EQ(m.detection, 0);
  // Method I at 1.2 m: measured 1-3 mm centre, < 1 deg normal; the
  // tolerances leave about 2x room for other noise seeds.
  EXPECT_LT(m.centre_error_m, 0.006);
  EXPECT_LT(m.normal_error_deg, 2.0);
  EXPECT_LT(std::abs(m.radius_error_m), 0.006);
  const ValveTaskValve& v = r.result.valves[0];
  // Eq. 2: ceil(1.2 x 2 pi 0.12 / 0.08) = 12 seeds, one patch each.
  EXPECT_EQ(v.patches.size(), 12u);
  ASSERT_TRUE(v.grasp.found()) << v.grasp.message;
  ASSERT_TRUE(m.grasp.has_value());
  EXPECT_TRUE(m.grasp->standard) << "ring distance " << m.grasp->ring_distance_m << " y " << m.grasp->y_angle_deg
                                 << " z " << m.grasp->z_angle_deg;
  ASSERT_TRUE(v.refined_radius.has_value());
  // Step 14: the apex projects near the centre circle (experiment median |error| 7.6 mm).
  EXPECT_NEAR(*v.refined_radius, 0.12, 0.015);
  int selected = 0;
  for (const ValveTaskPatch& p : v.patches) selected += p.status == PatchStatus::kSelected ? 1 : 0;
  EXPECT_EQ(selected, 1);
  EXPECT_EQ(v.patches[static_cast<std::size_t>(v.grasp.candidate)].status, PatchStatus::kSelected);
  EXPECT_TRUE(v.grasp.has_joint_solution);
  // Every step timed, the total covers them.
  for (const char* step : {"detection", "seeds", "neighbourhoods", "localization", "validation", "reachability",
                           "min_torque"}) {
    EXPECT_GT(r.result.timings.get(step), 0.0) << step;
  }
  EXPECT_GE(r.result.timings.get("total"), r.result.timings.get("detection") + r.result.timings.get("localization"));
}

/// The sector of ValveTaskValve::reachable_sectors that point p falls in.
int sector_of(const ValveDetection& d, const Vec3d& p, int sectors) {
  const Vec3d a = d.ring.normal, u = a.unitOrthogonal(), w = a.cross(u), q = p - d.ring.centre;
  const double angle = std::atan2(q.dot(w), q.dot(u)) + kPi<double>;
  return std::min(sectors - 1, static_cast<int>(angle / (2.0 * kPi<double> / sectors)));
}

TEST(ValveTask, SeedsGoWhereTheArmCanReach) {
  // Seen from 35 degrees off the axis the COMAN-like right arm reaches only
  // part of the ring: every seed lies in a reachable sector, the sectors
  // share all n_s seeds, and no fewer patches survive the reachability stage
  // than when the seeds are spread over the whole ring.
  const ValveScenario s = wall_valve(1.6, 35.0);
  ASSERT_TRUE(s.ok());
  ValveTaskOptions o;
  ValveTask task(make_coman_like_upper_body(s.T_sensor_base), o);
  const ValveTaskResult on = task.run(s.render.cloud);
  task.options().seed_reachable_sectors = false;
  const ValveTaskResult off = task.run(s.render.cloud);
  ASSERT_TRUE(on.ok() && off.ok()) << on.message << off.message;
  ASSERT_EQ(on.valves.size(), 1u);
  ASSERT_EQ(off.valves.size(), 1u);
  const ValveTaskValve& v = on.valves[0];
  EXPECT_TRUE(off.valves[0].reachable_sectors.empty());
  const int n = static_cast<int>(v.reachable_sectors.size());
  ASSERT_EQ(n, 12);  // Eq. 2 for R = 12 cm, r = 4 cm
  int reachable = 0;
  for (const char r : v.reachable_sectors) reachable += r ? 1 : 0;
  ASSERT_GT(reachable, 0);
  ASSERT_LT(reachable, n) << "the scene should leave part of the ring out of reach";
  EXPECT_EQ(v.patches.size(), off.valves[0].patches.size());
  auto survivors = [](const ValveTaskValve& x) {
    int k = 0;
    for (const ValveTaskPatch& p : x.patches)
      k += p.status == PatchStatus::kAccepted || p.status == PatchStatus::kSelected ? 1 : 0;
    return k;
  };
  for (const ValveTaskPatch& p : v.patches) {
    const Vec3d seed = s.render.cloud.points[static_cast<std::size_t>(p.seed_index)].cast<double>();
    EXPECT_TRUE(v.reachable_sectors[static_cast<std::size_t>(sector_of(v.detection, seed, n))]) << p.seed_index;
  }
  EXPECT_GE(survivors(v), survivors(off.valves[0]));
  EXPECT_GT(on.timings.get("seed_reachability"), 0.0);
}

TEST(ValveTask, BaselineGraspsTheDetectedCircle) {
  const TaskRun r = run_task(true);
  ASSERT_TRUE(r.result.ok()) << r.result.message;
  ASSERT_EQ(r.result.valves.size(), 1u);
  const ValveTaskValve& v = r.result.valves[0];
  ASSERT_TRUE(v.grasp.found()) << v.grasp.message;
  EXPECT_FALSE(v.refined_radius.has_value());
  const ValveDetection& d = v.detection;
  const Vec3d p = v.grasp.T_sensor_hand.translation;
  // On the detected circle, z along the detected normal (to IK tolerance).
  EXPECT_NEAR(std::abs(d.ring.normal.dot(p - d.ring.centre)), 0.0, 1e-9);
  EXPECT_NEAR((p - d.ring.centre).norm(), d.ring.radius, 1e-9);
  EXPECT_LT(angle_between<double>(v.grasp.T_sensor_hand.rotation.col(2), d.ring.normal), 1e-6);
  EXPECT_EQ(r.result.timings.get("localization"), 0.0);
  ASSERT_TRUE(r.matches[0].grasp.has_value());
  EXPECT_TRUE(r.matches[0].grasp->standard);
}

TEST(ValveTask, SameInputSameResult) {
  const TaskRun a = run_task(false);
  const TaskRun b = run_task(false);
  ASSERT_TRUE(a.result.ok() && b.result.ok());
  ASSERT_EQ(a.result.valves.size(), b.result.valves.size());
  ASSERT_TRUE(a.result.valves[0].grasp.found());
  EXPECT_EQ(a.result.valves[0].grasp.candidate, b.result.valves[0].grasp.candidate);
  EXPECT_EQ(a.result.valves[0].grasp.T_sensor_hand.translation, b.result.valves[0].grasp.T_sensor_hand.translation);
}

TEST(ValveTask, AWallWithoutValvesIsOkWithNoValves) {
  sim::Scene wall;
  sim::detail::add_wall_and_floor(&wall, 4.0, 3.0, true, sim::Rgb{{200, 200, 200}}, sim::Rgb{{100, 100, 100}});
  const RigidTransformd T_world_sensor = sim::orbit_view(Vec3d(0, 0, 1.2), Vec3d::UnitY(), 1.2, 20.0, 10.0);
  sim::RenderOptions ro;
  const sim::RenderResult render = sim::render(wall, T_world_sensor, PinholeIntrinsics::kinect_vga(), ro);
  ASSERT_TRUE(render.ok()) << render.message;
  ValveTask task(make_coman_like_upper_body());
  ValveTaskResult r;
  task.run(render.cloud, &r);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.valves.empty());
  EXPECT_GT(r.timings.get("detection"), 0.0);
}

TEST(ValveTask, BadInputGetsAStatus) {
  ValveTask task(make_coman_like_upper_body());
  ValveTaskResult r;
  OrganizedCloud empty;
  task.run(empty, &r);
  EXPECT_EQ(r.status, ValveTaskStatus::kNotOrganized);
  OrganizedCloud row(10, 1);
  for (auto& p : row.points) p = Vec3f(0, 0, 1);
  task.run(row, &r);
  EXPECT_EQ(r.status, ValveTaskStatus::kNotOrganized);
  EXPECT_NE(r.message.find("10x1"), std::string::npos) << r.message;
  OrganizedCloud nan(64, 48);  // every point NaN
  task.run(nan, &r);
  EXPECT_EQ(r.status, ValveTaskStatus::kNoValidPoints);
  OrganizedCloud broken(4, 4);
  broken.points.pop_back();
  task.run(broken, &r);
  EXPECT_EQ(r.status, ValveTaskStatus::kNotOrganized);
  OrganizedCloud flat(64, 48);
  for (auto& p : flat.points) p = Vec3f(0.1f, 0.1f, 1.0f);
  task.run(flat, PinholeIntrinsics::kinect_vga(), &r);  // 640x480 intrinsics for a 64x48 cloud
  EXPECT_EQ(r.status, ValveTaskStatus::kInvalidOptions);
  EXPECT_TRUE(r.valves.empty());
}

TEST(ValveTask, InvalidOptionsNameTheField) {
  const auto check = [](auto&& edit, const char* field) {
    ValveTaskOptions o;
    edit(o);
    std::string why;
    EXPECT_FALSE(o.validate(&why)) << field;
    EXPECT_NE(why.find(field), std::string::npos) << why;
    ValveTask task(make_coman_like_upper_body(), o);
    ValveTaskResult r;
    task.run(OrganizedCloud(8, 8), &r);
    EXPECT_EQ(r.status, ValveTaskStatus::kInvalidOptions) << field;
  };
  check([](ValveTaskOptions& o) { o.hand_half_size_m = 0.0; }, "hand_half_size_m");
  check([](ValveTaskOptions& o) { o.hand_half_size_m = std::numeric_limits<double>::quiet_NaN(); }, "hand_half_size_m");
  check([](ValveTaskOptions& o) { o.turn_deg = 720.0; }, "turn_deg");
  check([](ValveTaskOptions& o) { o.seed_oversampling = -1.0; }, "seed_oversampling");
  check([](ValveTaskOptions& o) { o.seeds_per_ring = -2; }, "seeds_per_ring");
  check([](ValveTaskOptions& o) { o.max_valves = 0; }, "max_valves");
  check([](ValveTaskOptions& o) { o.seed_placement = static_cast<SeedPlacement>(7); }, "seed_placement");
  check([](ValveTaskOptions& o) { o.detection.min_radius = -1.0; }, "detection");
  check([](ValveTaskOptions& o) { o.localization.threads = -1; }, "localization");
  check([](ValveTaskOptions& o) { o.pipeline.stage<OrientationStage>().options.max_z_angle_deg = 200.0; }, "pipeline");
}

TEST(StageTimings, AccumulatesByNameInFirstUseOrder) {
  StageTimings t;
  t.add("a", 1.0);
  t.add("b", 2.0);
  t.add("a", 0.5);
  ASSERT_EQ(t.entries().size(), 2u);
  EXPECT_EQ(t.entries()[0].first, "a");
  EXPECT_DOUBLE_EQ(t.get("a"), 1.5);
  EXPECT_DOUBLE_EQ(t.get("missing"), 0.0);
  {
    ScopedTimer s(&t, "c");
  }
  EXPECT_GE(t.get("c"), 0.0);
  EXPECT_EQ(t.entries().size(), 3u);
}

TEST(GraspCheck, StandardAndStrictCriteria) {
  sim::ValveTruth v;
  v.centre_sensor = Vec3d(0, 0, 1);
  v.normal_sensor = Vec3d(0, 0, -1);
  v.ring_radius_m = 0.1;
  v.tube_radius_m = 0.02;
  // A hand on the front of the tube at the ring's right: z toward the sensor, y toward the centre.
  Mat3d R;
  R.col(2) = Vec3d(0, 0, -1);
  R.col(1) = Vec3d(-1, 0, 0);
  R.col(0) = R.col(1).cross(R.col(2));
  const RigidTransformd on_surface{R, Vec3d(0.1, 0, 1 - 0.02)};
  GraspCheck c = check_grasp(on_surface, v);
  EXPECT_TRUE(c.standard);
  EXPECT_TRUE(c.strict);
  EXPECT_NEAR(c.surface_distance_m, 0.0, 1e-12);
  // On the centre circle (the baseline's point): standard yes, strict no (2 cm from the surface).
  c = check_grasp({R, Vec3d(0.1, 0, 1)}, v);
  EXPECT_TRUE(c.standard);
  EXPECT_FALSE(c.strict);
  // 3.5 cm off the circle: neither (a + 1 cm = 3 cm).
  EXPECT_FALSE(check_grasp({R, Vec3d(0.135, 0, 1)}, v).standard);
  // Fingers along the ring (y tangent): neither.
  Mat3d T;
  T.col(2) = R.col(2);
  T.col(1) = Vec3d(0, 1, 0);
  T.col(0) = T.col(1).cross(T.col(2));
  EXPECT_FALSE(check_grasp({T, on_surface.translation}, v).standard);
}

TEST(RobotChoice, BuiltInsByNameAndUnknownNames) {
  for (const char* name : {"coman", "panda", "iiwa"}) {
    const auto T = default_sensor_base(name);
    ASSERT_TRUE(T.has_value()) << name;
    EXPECT_TRUE(builtin_robot(name, *T).has_value()) << name;
  }
  EXPECT_FALSE(default_sensor_base("r2d2").has_value());
  EXPECT_FALSE(builtin_robot("r2d2", RigidTransformd::identity()).has_value());
}

}  // namespace
}  // namespace cpatch
