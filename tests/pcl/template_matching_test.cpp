#include "cpatch/detect/template_matching.hpp"

#include <gtest/gtest.h>

#include "cloud/synthetic_scene.hpp"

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

}  // namespace
}  // namespace cpatch
