#include "cpatch/detect/ransac.hpp"

#include <random>

#include <gtest/gtest.h>

#include "cpatch/detect/model_refinement.hpp"
#include "support/test_helpers.hpp"

namespace cpatch {
namespace {

using testing::axis_angle_deg;

/// Points on a circle (centre, normal, radius) over `arc` radians, with
/// Gaussian noise of `sigma` along the viewing ray (a range sensor's) and
/// sigma / 10 across it, and a fraction of uniform outliers in a box around it.
std::vector<Vec3f> circle_points(const Circle3d& c, double arc, int n, double sigma, double outliers, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(-1, 1);
  Vec3d t1 = c.normal.unitOrthogonal(), t2 = c.normal.cross(t1);
  std::vector<Vec3f> pts;
  for (int i = 0; i < n; ++i) {
    if (u(rng) * 0.5 + 0.5 < outliers) {
      pts.push_back((c.centre + 1.5 * c.radius * Vec3d(u(rng), u(rng), u(rng))).cast<float>());
      continue;
    }
    const double a = arc * (u(rng) * 0.5 + 0.5);
    const Vec3d p = c.centre + c.radius * (std::cos(a) * t1 + std::sin(a) * t2);
    const Vec3d ray = p.normalized();
    const Vec3d lateral = 0.1 * sigma * Vec3d(g(rng), g(rng), g(rng));
    pts.push_back((p + sigma * g(rng) * ray + lateral - lateral.dot(ray) * ray).cast<float>());
  }
  return pts;
}

TEST(MinimalSamples, CircleThroughThreePointsAnySize) {
  for (double R : {0.003, 0.03, 0.3, 3.0}) {
    const Circle3d truth{Vec3d(0.1, -0.2, 2.0), Vec3d(0.3, 0.1, -1).normalized(), R};
    const Vec3d t1 = truth.normal.unitOrthogonal(), t2 = truth.normal.cross(t1);
    auto at = [&](double a) { return truth.centre + R * (std::cos(a) * t1 + std::sin(a) * t2); };
    Circle3d c;
    ASSERT_TRUE(circle_through(at(0.1), at(2.0), at(4.0), &c)) << R;
    // Relative precision: the test is scale-invariant.
    EXPECT_NEAR((c.centre - truth.centre).norm() / R, 0.0, 1e-9);
    EXPECT_NEAR(c.radius / R, 1.0, 1e-9);
    EXPECT_LT(axis_angle_deg(c.normal, truth.normal), 1e-6);
    // A 10 degree arc is too short to condition a circle; collinear points never do.
    EXPECT_FALSE(circle_through(at(0.0), at(0.09), at(0.17), &c));
    EXPECT_FALSE(circle_through(at(0.0), at(0.0), at(1.0), &c));
  }
  Circle3d c;
  EXPECT_FALSE(circle_through(Vec3d(0, 0, 1), Vec3d(1, 1, 1), Vec3d(2, 2, 1), &c));
}

TEST(MinimalSamples, PlaneSphereCylinder) {
  Plane3d pl;
  ASSERT_TRUE(plane_through(Vec3d(0, 0, 1), Vec3d(1, 0, 1), Vec3d(0, 1, 1), &pl));
  EXPECT_NEAR(std::abs(pl.normal.z()), 1.0, 1e-12);
  EXPECT_NEAR(pl.distance(Vec3d(5, 5, 1)), 0.0, 1e-12);
  EXPECT_FALSE(plane_through(Vec3d(0, 0, 1), Vec3d(1, 1, 1), Vec3d(2, 2, 1), &pl));

  const Sphere3d truth{Vec3d(0.2, 0.1, 1.5), 0.04};
  Sphere3d sp;
  ASSERT_TRUE(sphere_through(truth.centre + 0.04 * Vec3d::UnitX(), truth.centre + 0.04 * Vec3d::UnitY(),
                             truth.centre - 0.04 * Vec3d::UnitZ(), truth.centre + 0.04 * Vec3d(0.6, 0, 0.8), &sp));
  EXPECT_NEAR((sp.centre - truth.centre).norm(), 0.0, 1e-9);
  EXPECT_NEAR(sp.radius, 0.04, 1e-9);
  EXPECT_FALSE(sphere_through(Vec3d(0, 0, 1), Vec3d(1, 0, 1), Vec3d(0, 1, 1), Vec3d(1, 1, 1), &sp));  // coplanar

  // Cylinder of radius 0.05 along x through (0, 0, 1).
  Cylinder3d cy;
  ASSERT_TRUE(cylinder_through(Vec3d(0.1, 0, 0.95), -Vec3d::UnitZ(), Vec3d(-0.2, 0.05, 1.0), Vec3d::UnitY(), &cy));
  EXPECT_LT(axis_angle_deg(cy.axis, Vec3d::UnitX()), 1e-6);
  EXPECT_NEAR(cy.radius, 0.05, 1e-9);
  EXPECT_NEAR(cy.axis_distance(Vec3d(3, 0, 1)), 0.0, 1e-9);
  EXPECT_FALSE(cylinder_through(Vec3d(0, 0, 1), Vec3d::UnitZ(), Vec3d(1, 0, 1), Vec3d::UnitZ(), &cy));
}

// RANSAC and the least-squares refinement recover circles of 3-25 cm at
// 0.5-3 m, whole and as half circles, with Kinect-like noise (1.5 mm at
// 1 m, growing with z^2) and 30 % outliers.
TEST(Ransac, CirclesSmallAndLargeNearAndFar) {
  int case_id = 0;
  for (double R : {0.03, 0.08, 0.25}) {
    for (double z : {0.5, 1.5, 3.0}) {
      for (double arc : {2 * kPi<double>, kPi<double>}) {
        const Circle3d truth{Vec3d(0.05, -0.03, z), Vec3d(0.2, -0.3, -1).normalized(), R};
        const double sigma = 0.0015 * z * z;
        const auto pts = circle_points(truth, arc, 600, sigma, 0.3, unsigned(++case_id));
        CircleModel m;
        m.points = pts;
        RansacOptions o;
        o.threshold = 3 * sigma + 0.001;
        o.seed = unsigned(case_id);
        const auto r = ransac(m, o);
        ASSERT_TRUE(r.ok()) << "R " << R << " z " << z;
        std::vector<std::uint32_t> in;
        ransac_inliers(m, r.shape, o.threshold, &in);
        std::vector<Vec3f> inl;
        for (auto i : in) inl.push_back(pts[i]);
        const Circle3d c = refine_circle(inl, r.shape);
        // The circle's shape is fixed by the precise lateral coordinates
        // (sigma / 10), its position along the ray by ~420 depth samples
        // (sigma / sqrt(420) = sigma / 20). A half circle leaves the tilt
        // about its chord to depth alone (~sigma / R rad), which moves the
        // centre by up to a couple of sigma.
        const double arc_factor = arc < 6 ? 3.0 : 1.0;
        const double centre_tol = arc < 6 ? 2.0 * sigma + 0.006 * R : 0.3 * sigma + 0.002 * R;
        EXPECT_LT((c.centre - truth.centre).norm(), centre_tol + 2e-4)
            << "R " << R << " z " << z << " arc " << arc;
        EXPECT_NEAR(c.radius, R, arc_factor * (0.2 * sigma + 0.002 * R) + 2e-4) << "R " << R << " z " << z << " arc " << arc;
        // The tilt of the plane is seen in depth only: sigma against the radius.
        if (sigma < 0.2 * R) {
          EXPECT_LT(axis_angle_deg(c.normal, truth.normal), arc_factor * (1.0 + 200.0 * sigma / R))
              << "R " << R << " z " << z << " arc " << arc;
        }
      }
    }
  }
}

TEST(Ransac, PlaneSphereCylinderModels) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0, 0.001);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vec3f> sphere;
  const Sphere3d st{Vec3d(0, 0, 1.2), 0.07};
  for (int i = 0; i < 500; ++i) {
    Vec3d d(u(rng), u(rng), -std::abs(u(rng)));  // the visible (front) half
    sphere.push_back((st.centre + (st.radius + g(rng)) * d.normalized()).cast<float>());
  }
  SphereModel sm;
  sm.points = sphere;
  RansacOptions o;
  o.threshold = 0.003;
  const auto rs = ransac(sm, o);
  ASSERT_TRUE(rs.ok());
  const Sphere3d sr = refine_sphere(sphere, rs.shape);
  EXPECT_LT((sr.centre - st.centre).norm(), 0.002);
  EXPECT_NEAR(sr.radius, 0.07, 0.001);

  // A pipe of radius 4 cm along a tilted axis, seen from the front, with normals.
  const Cylinder3d ct{Vec3d(0, 0, 1.0), Vec3d(1, 0.2, 0.1).normalized(), 0.04};
  const Vec3d t1 = ct.axis.unitOrthogonal(), t2 = ct.axis.cross(t1);
  std::vector<Vec3f> cyl, normals;
  for (int i = 0; i < 400; ++i) {
    const double a = kPi<double> * (u(rng) * 0.5 + 0.5), s = 0.3 * u(rng);
    const Vec3d n = std::cos(a) * t1 + std::sin(a) * t2;
    cyl.push_back((ct.point + s * ct.axis + (ct.radius + g(rng)) * n).cast<float>());
    normals.push_back(n.cast<float>());
  }
  CylinderModel cm;
  cm.points = cyl;
  cm.normals = normals;
  const auto rc = ransac(cm, o);
  ASSERT_TRUE(rc.ok());
  const Cylinder3d cr = refine_cylinder(cyl, rc.shape);
  EXPECT_LT(axis_angle_deg(cr.axis, ct.axis), 0.5);
  EXPECT_NEAR(cr.radius, 0.04, 0.001);
  EXPECT_LT(cr.axis_distance(ct.point), 0.001);

  PlaneModel pm;
  pm.points = cyl;  // no plane explains a half pipe well
  const auto rp = ransac(pm, o);
  ASSERT_TRUE(rp.ok());
  EXPECT_LT(rp.inlier_fraction(), 0.5);
}

TEST(Ransac, BadInputAndDeterminism) {
  std::vector<Vec3f> two = {Vec3f(0, 0, 1), Vec3f(1, 0, 1)};
  CircleModel m;
  m.points = two;
  EXPECT_EQ(ransac(m, {}).status, RansacStatus::kTooFewPoints);
  std::vector<Vec3f> line;
  for (int i = 0; i < 50; ++i) line.emplace_back(0.01f * i, 0.f, 1.f);
  m.points = line;
  EXPECT_EQ(ransac(m, {}).status, RansacStatus::kNoModel);  // every sample collinear
  RansacOptions bad;
  bad.threshold = 0;
  EXPECT_EQ(ransac(m, bad).status, RansacStatus::kInvalidOptions);
  std::string why;
  EXPECT_FALSE(bad.validate(&why));
  EXPECT_NE(why.find("threshold"), std::string::npos);
  const auto pts = circle_points({Vec3d(0, 0, 1), Vec3d::UnitZ(), 0.1}, 6.3, 300, 0.001, 0.2, 3);
  m.points = pts;
  RansacOptions o;
  o.threshold = 0.004;
  const auto a = ransac(m, o), b = ransac(m, o);
  EXPECT_EQ(a.shape.centre, b.shape.centre);
  EXPECT_EQ(a.iterations, b.iterations);
}

}  // namespace
}  // namespace cpatch
