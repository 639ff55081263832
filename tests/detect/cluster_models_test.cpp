#include "cpatch/detect/cluster_models.hpp"

#include <gtest/gtest.h>

#include "cloud/synthetic_scene.hpp"

namespace cpatch {
namespace {

using testing::NoiseModel;
using testing::Scene;

double angle_deg(const Vec3d& a, const Vec3d& b) {
  return std::acos(std::min(1.0, std::abs(a.dot(b)))) * 180 / kPi<double>;
}

struct WallScene {
  OrganizedCloud cloud;
  Vec3d valve_centre, valve_normal;
  double ring_radius, tube_radius;
};

/// A wall at `z` with a valve (ring R, tube a, 10 cm stem) and distractors:
/// a sphere, a box and a pipe. Kinect-like noise (2 mm at 1 m, x z^2).
WallScene valve_wall(double z, double R, double a, std::uint64_t seed, double tilt = 0.2) {
  WallScene w;
  Scene s;
  const Vec3d wall_n = Vec3d(tilt, -0.1, -1).normalized();  // toward the sensor
  const Vec3d wall_p(0, 0, z);
  s.plane(wall_p, wall_n, 1);
  w.valve_centre = wall_p + 0.10 * wall_n + Vec3d(-0.05 * z, 0.0, 0.0);
  w.valve_normal = wall_n;
  w.ring_radius = R;
  w.tube_radius = a;
  testing::add_valve(s, w.valve_centre, wall_n, R, a, 0.10, 20);
  s.sphere(wall_p + Vec3d(0.25 * z, -0.12 * z, 0) + 0.09 * wall_n, 0.08, 30);
  s.box(wall_p + Vec3d(0.22 * z, 0.15 * z, 0) + 0.05 * wall_n, testing::frame_with_z(wall_n), {0.08, 0.06, 0.05}, 40);
  s.cylinder(wall_p + Vec3d(0, 0.25 * z, 0) + 0.06 * wall_n, Vec3d(1, 0, tilt), 0.035, 0.5, 50);
  w.cloud = s.render(NoiseModel{0.002, 0.01, 0.005, 6.0, seed});
  return w;
}

TEST(ClusterModels, FindsTheValveAndOnlyTheValve) {
  for (double z : {0.8, 1.5, 2.2}) {
    const WallScene w = valve_wall(z, 0.12, 0.02, 3);
    const ClusterModelsResult r = detect_cluster_models(OrganizedView::of(w.cloud));
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_GE(r.planes.size(), 1u);
    ASSERT_EQ(r.valves.size(), 1u) << "z " << z;
    const ValveDetection& v = r.valves[0];
    // Millimetres at these ranges with thousands of ring points (see refinement_test).
    EXPECT_LT((v.ring.centre - w.valve_centre).norm(), 0.008 * z) << z;
    EXPECT_LT(angle_deg(v.ring.normal, w.valve_normal), 1.5) << z;
    EXPECT_GT(v.ring.normal.dot(-v.ring.centre), 0);  // toward the sensor
    EXPECT_NEAR(v.ring.radius, 0.12, 0.006) << z;
    EXPECT_NEAR(v.tube_radius, 0.02, 0.006) << z;
    std::size_t on_ring = 0;
    for (auto i : v.inliers) on_ring += w.cloud.labels[i] == 20 ? 1 : 0;
    EXPECT_GT(on_ring, 0.95 * double(v.inliers.size()));
    EXPECT_EQ(r.models[v.cluster].type, ModelType::kRing);
  }
}

TEST(ClusterModels, SmallRingsAndOtherModels) {
  const WallScene w = valve_wall(0.9, 0.05, 0.015, 5);
  ClusterModelOptions o;
  const ClusterModelsResult r = detect_cluster_models(OrganizedView::of(w.cloud), o);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.valves.size(), 1u);
  EXPECT_LT((r.valves[0].ring.centre - w.valve_centre).norm(), 0.008);
  EXPECT_NEAR(r.valves[0].ring.radius, 0.05, 0.005);
  // The sphere's cluster is explained by a sphere of its radius.
  bool sphere = false;
  for (std::size_t k = 0; k < r.models.size(); ++k) {
    if (r.models[k].type != ModelType::kSphere) continue;
    const auto& sp = std::get<Sphere3d>(r.models[k].shape);
    if (std::abs(sp.radius - 0.08) < 0.01) sphere = true;
  }
  EXPECT_TRUE(sphere);
}

TEST(ClusterModels, BadInput) {
  OrganizedCloud nan_cloud(640, 480);
  EXPECT_EQ(detect_cluster_models(OrganizedView::of(nan_cloud)).status, DetectStatus::kNoValidPoints);
  OrganizedCloud row(640, 1);
  EXPECT_EQ(detect_cluster_models(OrganizedView::of(row)).status, DetectStatus::kNotOrganized);
  ClusterModelOptions bad;
  bad.min_radius = 0.5;  // above max_radius
  std::string why;
  EXPECT_FALSE(bad.validate(&why));
  EXPECT_NE(why.find("min_radius"), std::string::npos);
  const ClusterModelsResult r = detect_cluster_models(OrganizedView::of(nan_cloud), bad);
  EXPECT_EQ(r.status, DetectStatus::kInvalidOptions);
  // A wall alone: no valve, no clusters worth a model.
  Scene s;
  s.plane({0, 0, 1.5}, {0.1, 0, -1}, 1);
  const OrganizedCloud wall = s.render(NoiseModel{0.002, 0.01, 0.0, 6, 1});
  const ClusterModelsResult e = detect_cluster_models(OrganizedView::of(wall));
  ASSERT_TRUE(e.ok());
  EXPECT_TRUE(e.valves.empty());
  EXPECT_EQ(e.planes.size(), 1u);
}

}  // namespace
}  // namespace cpatch

namespace cpatch {
namespace {

TEST(RingValidation, FastAtan2MatchesStd) {
  // The sector angle of the ring tests: within 1e-5 rad everywhere,
  // including the axes, the octant borders and the origin.
  double worst = 0;
  for (int i = 0; i < 3600; ++i) {
    const double a = -kPi<double> + 2 * kPi<double> * i / 3600.0;
    for (double r : {1e-6, 0.3, 250.0}) {
      const double y = r * std::sin(a), x = r * std::cos(a);
      worst = std::max(worst, std::abs(detail::fast_atan2(y, x) - std::atan2(y, x)));
    }
  }
  EXPECT_LT(worst, 1e-5);
  for (const auto& [y, x] : std::vector<std::pair<double, double>>{{0, 1}, {1, 0}, {0, -1}, {-1, 0}, {1, 1}, {-1, -1}}) {
    EXPECT_NEAR(detail::fast_atan2(y, x), std::atan2(y, x), 1e-5) << y << " " << x;
  }
  EXPECT_EQ(detail::fast_atan2(0, 0), 0.0);
}

}  // namespace
}  // namespace cpatch
