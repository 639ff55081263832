#include "cpatch/detect/template_matching.hpp"

#include <gtest/gtest.h>

#include "cloud/synthetic_scene.hpp"
#include "cpatch/sim/ground_truth.hpp"
#include "cpatch/sim/renderer.hpp"
#include "cpatch/sim/valve_scene.hpp"

namespace cpatch {
namespace {

using testing::NoiseModel;
using testing::Scene;

/// An asymmetric object (two boxes and a post) at pose T_sensor_object.
OrganizedCloud render_object(const RigidTransformd& T, std::uint64_t seed, bool with_table = true) {
  Scene s;
  const Mat3d& R = T.rotation;
  s.box(T * Vec3d(0, 0, 0), R, {0.06, 0.04, 0.03}, 2);
  s.box(T * Vec3d(0.075, 0.03, 0.0), R, {0.015, 0.07, 0.03}, 2);
  s.cylinder(T * Vec3d(-0.035, -0.015, 0.06), R.col(2), 0.018, 0.03, 2);
  if (with_table) s.plane(T * Vec3d(0, 0, -0.03), R.col(2), 1);  // the surface it stands on
  return s.render(NoiseModel{0.001, 0.0, 0.0, 6.0, seed});
}

/// The object seen from yaw (about its own z) and pitch, 0.7 m away.
RigidTransformd pose(double yaw_deg, double pitch_deg, const Vec3d& t = Vec3d(0, 0, 0.7)) {
  const double y = yaw_deg * kPi<double> / 180, p = pitch_deg * kPi<double> / 180;
  // Object z up toward the camera's -y (the camera looks down at it).
  const Mat3d base = (Mat3d() << 1, 0, 0, 0, 0, -1, 0, 1, 0).finished();
  const Mat3d r = Eigen::AngleAxisd(p, Vec3d::UnitX()).toRotationMatrix() * base *
                  Eigen::AngleAxisd(y, Vec3d::UnitZ()).toRotationMatrix();
  return {r, t};
}

std::vector<Vec3f> object_points(const OrganizedCloud& c) {
  std::vector<Vec3f> out;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c.labels[i] == 2 && c.points[i].allFinite()) out.push_back(c.points[i]);
  }
  return out;
}

TemplateDatabase database(const TemplateMatchingOptions& o) {
  TemplateDatabase db(o);
  for (int k = 0; k < 6; ++k) {
    const RigidTransformd T = pose(60.0 * k, 35.0);
    const auto pts_sensor = object_points(render_object(T, std::uint64_t(k + 1)));
    std::vector<Vec3f> pts_object;
    for (const Vec3f& p : pts_sensor) pts_object.push_back(T.inverse_apply(p.cast<double>()).cast<float>());
    std::string why;
    EXPECT_EQ(db.add_view("bracket", pts_object, T.inverse_apply(Vec3d::Zero()).cast<float>(), &why), k) << why;
  }
  return db;
}

double rotation_error_deg(const Mat3d& a, const Mat3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180 / kPi<double>;
}

TEST(TemplateMatching, RecoversThePoseFromAnUnseenViewpoint) {
  TemplateMatchingOptions o;
  const TemplateDatabase db = database(o);
  ASSERT_EQ(db.size(), 6u);
  const RigidTransformd truth = pose(35.0, 28.0, Vec3d(0.05, -0.03, 0.75));
  const auto cluster = object_points(render_object(truth, 99));
  const TemplateMatch m = match_templates(db, cluster, o);
  ASSERT_TRUE(m.ok()) << m.message;
  EXPECT_TRUE(m.accepted) << "inliers " << m.inlier_fraction << " rms " << m.rms;
  EXPECT_EQ(m.object, "bracket");
  // SAC-IA + ICP on 5 mm voxels: a few millimetres and a few degrees.
  const RigidTransformd est = m.T_sensor_object.cast<double>();
  EXPECT_LT((est.translation - truth.translation).norm(), 0.01);
  EXPECT_LT(rotation_error_deg(est.rotation, truth.rotation), 5.0);
  // Measured 0.95 both ways, RMS 2.9 mm (1 mm noise, 5 mm voxels): margins to the thresholds.
  EXPECT_GT(m.inlier_fraction, 0.85);
  EXPECT_GT(m.template_fraction, 0.8);
  EXPECT_LT(m.rms, 0.004);
  // Deterministic.
  const TemplateMatch again = match_templates(db, cluster, o);
  EXPECT_EQ(again.view, m.view);
  EXPECT_TRUE(again.T_sensor_object.translation.isApprox(m.T_sensor_object.translation));
}

TEST(TemplateMatching, RejectsAnotherObject) {
  TemplateMatchingOptions o;
  const TemplateDatabase db = database(o);
  Scene s;
  s.sphere({0.0, 0.0, 0.7}, 0.07, 2);
  const auto sphere = object_points(s.render(NoiseModel{0.001, 0, 0, 6, 3}));
  const TemplateMatch m = match_templates(db, sphere, o);
  ASSERT_TRUE(m.ok()) << m.message;
  EXPECT_FALSE(m.accepted) << "inliers " << m.inlier_fraction << " template " << m.template_fraction << " rms " << m.rms;
  // Measured 0.61 / 0.48 / 5.8 mm: the best alignment of the bracket to a
  // sphere fails every threshold.
  EXPECT_LT(m.inlier_fraction, o.min_inlier_fraction);
  EXPECT_LT(m.template_fraction, o.min_template_fraction);
}

TEST(TemplateMatching, BadInput) {
  TemplateMatchingOptions o;
  TemplateDatabase empty(o);
  std::vector<Vec3f> few = {Vec3f(0, 0, 1), Vec3f(0.01f, 0, 1)};
  EXPECT_EQ(match_templates(empty, few, o).status, DetectStatus::kNoTemplates);
  std::string why;
  EXPECT_EQ(empty.add_view("x", few, Vec3f::Zero(), &why), -1);
  EXPECT_NE(why.find("points after downsampling"), std::string::npos);
  const TemplateDatabase db = database(o);
  const TemplateMatch m = match_templates(db, few, o);
  EXPECT_EQ(m.status, DetectStatus::kNoValidPoints);
  TemplateMatchingOptions bad;
  bad.feature_radius = bad.normal_radius;
  EXPECT_FALSE(bad.validate(&why));
  EXPECT_NE(why.find("feature_radius"), std::string::npos);
  EXPECT_THROW(TemplateDatabase{bad}, std::invalid_argument);
  EXPECT_EQ(match_templates(db, few, bad).status, DetectStatus::kInvalidOptions);
  for (auto breaker : std::vector<void (*)(TemplateMatchingOptions&)>{
           [](TemplateMatchingOptions& b) { b.max_sac_points = 2; }, [](TemplateMatchingOptions& b) { b.icp_candidates = 0; },
           [](TemplateMatchingOptions& b) { b.icp_iterations = 0; },
           [](TemplateMatchingOptions& b) { b.min_template_fraction = 1.5; },
           [](TemplateMatchingOptions& b) { b.voxel_size = std::nanf(""); }, [](TemplateMatchingOptions& b) { b.sac_samples = 2; }}) {
    TemplateMatchingOptions b;
    breaker(b);
    EXPECT_FALSE(b.validate(&why));
    EXPECT_EQ(match_templates(db, few, b).status, DetectStatus::kInvalidOptions) << why;
  }
  // NaN points are skipped: a cloud of NaNs has no valid points.
  std::vector<Vec3f> nans(500, Vec3f::Constant(std::nanf("")));
  EXPECT_EQ(match_templates(db, nans, o).status, DetectStatus::kNoValidPoints);
  EXPECT_EQ(match_templates(db, Span<const Vec3f>(), o).status, DetectStatus::kNoValidPoints);
  // Copies share the features; adding to a copy leaves the original alone.
  TemplateDatabase copy = db;
  const auto pts = object_points(render_object(pose(0, 35), 1));
  EXPECT_GE(copy.add_view("again", pts, Vec3f::Zero()), 0);
  EXPECT_EQ(copy.size(), db.size() + 1);
}

/// A sim valve wheel seen from `yaw_deg` around it, `distance` away, Kinect
/// noise: its points (labels of the valve object) and its truth.
struct ValveView {
  std::vector<Vec3f> points_sensor;
  sim::ValveTruth truth;
};

ValveView render_valve(double yaw_deg, double distance, std::uint64_t seed) {
  sim::ValveSceneOptions o;
  o.valve = sim::ValveOptions::from_outer_radius(0.12, 0.035);
  o.sensor_yaw_deg = yaw_deg;
  o.sensor_pitch_deg = 10.0;
  o.sensor_distance_m = distance;
  const sim::SceneResult s = sim::make_valve_scene(o);
  EXPECT_TRUE(s.ok()) << s.message;
  sim::RenderOptions ro;
  ro.colors = false;
  ro.seed = seed;
  const sim::RenderResult r = sim::render(s.scene, s.scene.T_world_sensor_default, PinholeIntrinsics::kinect_vga(), ro);
  EXPECT_TRUE(r.ok()) << r.message;
  ValveView v;
  v.truth = sim::ground_truth(s.scene, s.scene.T_world_sensor_default, PinholeIntrinsics::kinect_vga(), &r).valves.at(0);
  const std::uint32_t lo = v.truth.ring_label, hi = lo + sim::kLabelsPerObject;
  for (std::size_t i = 0; i < r.cloud.size(); ++i) {
    if (r.cloud.labels[i] >= lo && r.cloud.labels[i] < hi && r.cloud.points[i].allFinite()) v.points_sensor.push_back(r.cloud.points[i]);
  }
  return v;
}

TEST(TemplateMatching, SimulatorTemplatesOfAValve) {
  // Offline: five views of the wheel rendered by cpatch::sim, in the valve frame.
  TemplateMatchingOptions o;
  TemplateDatabase db(o);
  for (double yaw : {-50.0, -25.0, 0.0, 25.0, 50.0}) {
    const ValveView v = render_valve(yaw, 1.0, std::uint64_t(100 + yaw));
    const RigidTransformd& T = v.truth.T_sensor_valve;
    std::vector<Vec3f> pts_valve;
    for (const Vec3f& p : v.points_sensor) pts_valve.push_back(T.inverse_apply(p.cast<double>()).cast<float>());
    std::string why;
    EXPECT_GE(db.add_view("valve", pts_valve, T.inverse_apply(Vec3d::Zero()).cast<float>(), &why), 0) << why;
  }
  ASSERT_EQ(db.size(), 5u);
  // Online: an unseen viewpoint and distance.
  const ValveView seen = render_valve(12.0, 1.3, 7);
  const TemplateMatch m = match_templates(db, seen.points_sensor, o);
  ASSERT_TRUE(m.ok()) << m.message;
  EXPECT_TRUE(m.accepted) << "inliers " << m.inlier_fraction << " template " << m.template_fraction << " rms " << m.rms;
  // The wheel's spokes repeat every 360/n degrees, so only the centre and
  // the axis are checked. Measured: centre 3.2 mm, axis 1.2 deg, inlier
  // fractions 0.94 / 0.94, RMS 4.1 mm (depth noise at 1.3 m is near 5 mm
  // voxels' size); bounds: 1 cm and 4 deg.
  const RigidTransformd est = m.T_sensor_object.cast<double>();
  EXPECT_LT((est.translation - seen.truth.centre_sensor).norm(), 0.01);
  const double axis_deg =
      std::acos(std::min(1.0, std::abs(est.rotation.col(2).dot(seen.truth.normal_sensor)))) * 180 / kPi<double>;
  EXPECT_LT(axis_deg, 4.0);
}

}  // namespace
}  // namespace cpatch
