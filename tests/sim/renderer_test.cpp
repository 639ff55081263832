#include "cpatch/sim/renderer.hpp"

#include "cpatch/sim/sim.hpp"  // the umbrella header compiles on its own

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>

#include "cpatch/sim/poses.hpp"
#include "sim_test_support.hpp"

namespace cpatch::sim {
namespace {

using test::kIdentity;
using test::kK;
using test::noiseless;

// World = sensor frame throughout (T_world_sensor = identity): z forward.

/// A scene of one part facing the sensor.
Scene one_part(const Shape& shape, const RigidTransformd& T, ObjectKind kind = ObjectKind::kBox) {
  Scene s;
  const std::size_t obj = s.add_object("thing", kind, T);
  s.add_part(obj, 0, shape, T, {{200, 100, 50}});
  return s;
}

Vec3d pixel_ray(int u, int v) { return Vec3d((u - kK.cx) / kK.fx, (v - kK.cy) / kK.fy, 1.0); }

TEST(Renderer, FrontoParallelPlaneAtKnownDistance) {
  const Scene s = one_part(Rectangle{10.0, 10.0}, translation(Vec3d(0, 0, 2.0)));
  const RenderResult r = render(s, kIdentity, kK, noiseless());
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.cloud.width, 640);
  ASSERT_EQ(r.cloud.height, 480);
  ASSERT_TRUE(r.cloud.validate());
  ASSERT_TRUE(r.cloud.intrinsics.has_value());
  for (int v = 0; v < 480; v += 7) {
    for (int u = 0; u < 640; u += 5) {
      const Vec3f& p = r.cloud.at(u, v);
      // Float storage: relative rounding 6e-8 of 2 m.
      EXPECT_NEAR(p.z(), 2.0f, 2e-7f);
      EXPECT_NEAR(p.x(), (u - kK.cx) / kK.fx * 2.0, 2e-7);
      EXPECT_NEAR(p.y(), (v - kK.cy) / kK.fy * 2.0, 2e-7);
      EXPECT_EQ(r.states[r.cloud.index(u, v)], PixelState::kValid);
      EXPECT_EQ(r.cloud.labels[r.cloud.index(u, v)], object_label_base(0));
    }
  }
}

TEST(Renderer, TiltedPlaneDepthIsAnalytic) {
  // Plane through (0, 0, 2) with normal n: depth z = (n . p0) / (n . ray).
  const Vec3d n = Vec3d(0.3, -0.4, -1.0).normalized();
  const Scene s = one_part(Rectangle{10.0, 10.0}, pose_z_along(Vec3d(0, 0, 2.0), n));
  const RenderResult r = render(s, kIdentity, kK, noiseless());
  ASSERT_TRUE(r.ok());
  for (int v = 0; v < 480; v += 11) {
    for (int u = 0; u < 640; u += 13) {
      const double z = n.dot(Vec3d(0, 0, 2.0)) / n.dot(pixel_ray(u, v));
      EXPECT_NEAR(r.cloud.at(u, v).z(), z, 1e-6 * z);
    }
  }
}

TEST(Renderer, SphereSilhouetteAndDepthAreAnalytic) {
  const Vec3d c(0.1, -0.05, 3.0);
  const double rad = 0.4;
  const Scene s = one_part(Sphere{rad}, translation(c), ObjectKind::kSphere);
  const RenderResult r = render(s, kIdentity, kK, noiseless());
  ASSERT_TRUE(r.ok());
  int hits = 0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const Vec3d d = pixel_ray(u, v);
      const double a = d.squaredNorm(), b = d.dot(c), disc = b * b - a * (c.squaredNorm() - rad * rad);
      const std::size_t i = r.cloud.index(u, v);
      if (std::abs(disc) < 1e-9) continue;  // skip the silhouette's rounding band
      ASSERT_EQ(disc > 0.0, r.states[i] == PixelState::kValid) << u << "," << v;
      if (disc <= 0.0) {
        EXPECT_FALSE(r.cloud.points[i].allFinite());
        EXPECT_EQ(r.cloud.labels[i], kLabelNoReturn);
        continue;
      }
      ++hits;
      EXPECT_NEAR(r.cloud.points[i].z(), (b - std::sqrt(disc)) / a, 2e-6);
    }
  }
  EXPECT_GT(hits, 10000);  // a 0.4 m sphere at 3 m covers ~ pi (0.4 * 525 / 3)^2 = 15000 px
}

TEST(Renderer, BoxFacesAtKnownDepths) {
  const Scene s = one_part(Box{Vec3d(0.3, 0.2, 0.1)}, translation(Vec3d(0, 0, 3.0)));
  RenderResult r = render(s, kIdentity, kK, noiseless());
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r.cloud.at(320, 240).z(), 2.9f, 1e-6f);  // the front face
  EXPECT_NEAR(r.cloud.at(370, 270).z(), 2.9f, 1e-6f);
  // Turned 45 deg about the vertical: the nearest edge is at 3 - 0.3 cos45 - 0.1 sin45.
  const Scene turned = one_part(Box{Vec3d(0.3, 0.2, 0.1)},
                                {rotation_about(Vec3d::UnitY(), 0.25 * kPi<double>), Vec3d(0, 0, 3.0)});
  r = render(turned, kIdentity, kK, noiseless());
  ASSERT_TRUE(r.ok());
  const Mat3d R = rotation_about(Vec3d::UnitY(), 0.25 * kPi<double>);
  for (int v = 200; v < 280; v += 3) {
    for (int u = 250; u < 400; u += 3) {
      const Vec3f& p = r.cloud.at(u, v);
      if (!p.allFinite()) continue;
      // Every point lies on a face: some |local coordinate| equals its half extent.
      const Vec3d q = R.transpose() * (p.cast<double>() - Vec3d(0, 0, 3.0));
      const double on_face = std::min({std::abs(std::abs(q.x()) - 0.3), std::abs(std::abs(q.y()) - 0.2),
                                       std::abs(std::abs(q.z()) - 0.1)});
      EXPECT_LT(on_face, 2e-6);
    }
  }
  float nearest = 10.0f;
  for (const Vec3f& p : r.cloud.points) nearest = p.allFinite() ? std::min(nearest, p.z()) : nearest;
  EXPECT_NEAR(nearest, 3.0 - 0.4 * std::sqrt(0.5), 3e-3);  // within a pixel footprint of the edge
}

TEST(Renderer, TorusHitsLieOnTheTorusAndMissesMissIt) {
  // A valve-sized torus facing the sensor at 1.2 m, slightly turned.
  const double R = 0.13, r = 0.02;
  const RigidTransformd T = pose_z_along(Vec3d(0.05, 0.02, 1.2), Vec3d(0.2, -0.1, -1.0));
  const Scene s = one_part(Torus{R, r, 2.0 * kPi<double>}, T, ObjectKind::kValve);
  const RenderResult res = render(s, kIdentity, kK, noiseless());
  ASSERT_TRUE(res.ok());
  int hits = 0;
  for (std::size_t i = 0; i < res.cloud.size(); ++i) {
    const Vec3f& p = res.cloud.points[i];
    if (!p.allFinite()) continue;
    ++hits;
    const Vec3d q = T.inverse_apply(p.cast<double>());
    EXPECT_NEAR(std::hypot(std::hypot(q.x(), q.y()) - R, q.z()), r, 3e-6);  // float storage at 1.2 m
  }
  // Seen face-on the ring covers the annulus 4 pi R r = 0.0327 m^2, at
  // (525 / 1.2)^2 px/m^2 about 6250 px (fewer at the slight turn).
  EXPECT_GT(hits, 5500);
  // Through the centre of the hole the ray misses.
  const Vec2<double> c = kK.project(Vec3d(0.05, 0.02, 1.2));
  EXPECT_FALSE(res.cloud.at(static_cast<int>(std::lround(c.x())), static_cast<int>(std::lround(c.y()))).allFinite());
}

TEST(Renderer, NearestSurfaceWinsAndLabelsNameTheObjectHit) {
  // Overlapping parts at different depths; each pixel's point must be the
  // nearest intersection over all parts of its ray, and its label that part's.
  Scene s;
  const std::size_t wall = s.add_background("wall", ObjectKind::kWall, kLabelWall);
  s.add_part(wall, 0, Rectangle{5.0, 5.0}, translation(Vec3d(0, 0, 3.0)), {{200, 200, 200}});
  const std::size_t a = s.add_object("ball", ObjectKind::kSphere, translation(Vec3d(-0.2, 0, 2.0)));
  s.add_part(a, 0, Sphere{0.3}, translation(Vec3d(-0.2, 0, 2.0)), {{200, 0, 0}});
  const std::size_t b = s.add_object("ring", ObjectKind::kValve, translation(Vec3d(0.2, 0.1, 1.6)));
  s.add_part(b, 0, Torus{0.15, 0.03, 2.0 * kPi<double>}, pose_z_along(Vec3d(0.2, 0.1, 1.6), Vec3d(0.3, 0, -1)),
             {{0, 200, 0}});
  s.add_part(b, 2, Cylinder{0.02, 0.4, true, true}, pose_z_along(Vec3d(0.2, 0.1, 1.9), Vec3d(0, 0, 1)),
             {{0, 0, 200}});
  const RenderResult r = render(s, kIdentity, kK, noiseless());
  ASSERT_TRUE(r.ok());
  int per_label[4] = {0, 0, 0, 0};
  for (int v = 0; v < 480; v += 2) {
    for (int u = 0; u < 640; u += 2) {
      const std::size_t i = r.cloud.index(u, v);
      double best = std::numeric_limits<double>::infinity();
      std::uint32_t best_label = kLabelNoReturn;
      for (const Part& part : s.parts) {
        Hit h;
        const Vec3d o = part.T_world_part.inverse_apply(Vec3d::Zero());
        const Vec3d d = part.T_world_part.rotation.transpose() * pixel_ray(u, v);
        if (intersect(part.shape, o, d, 1e-9, best, &h)) best = h.t, best_label = part.label;
      }
      ASSERT_EQ(r.cloud.labels[i], best_label) << u << "," << v;
      ASSERT_EQ(r.true_labels[i], best_label);
      EXPECT_NEAR(r.cloud.points[i].z(), best, 1e-6 * best);
      per_label[best_label == kLabelWall ? 0 : best_label == 20 ? 1 : best_label == 30 ? 2 : 3]++;
    }
  }
  for (const int n : per_label) EXPECT_GT(n, 50);  // every part is visible somewhere
}

TEST(Renderer, DepthRangeDropsNearAndFarReturns) {
  RenderOptions o = noiseless();
  for (const double z : {0.3, 7.0}) {
    const RenderResult r = render(one_part(Rectangle{10, 10}, translation(Vec3d(0, 0, z))), kIdentity, kK, o);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.cloud.finite_count(), 0u) << z;
    EXPECT_EQ(r.states[1000], PixelState::kOutOfRange);
    EXPECT_NEAR(r.true_depth[1000], z, 1e-6);  // the truth is still there
  }
  o.max_depth_m = std::numeric_limits<double>::infinity();
  EXPECT_EQ(render(one_part(Rectangle{100, 100}, translation(Vec3d(0, 0, 50))), kIdentity, kK, o).cloud.finite_count(),
            640u * 480u);
}

TEST(Renderer, EmptySceneAndObjectsBehindTheSensorGiveNoPoints) {
  const RenderResult empty = render(Scene{}, kIdentity, kK, noiseless());
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(empty.cloud.finite_count(), 0u);
  EXPECT_EQ(empty.states[0], PixelState::kNoHit);
  const RenderResult behind = render(one_part(Sphere{0.5}, translation(Vec3d(0, 0, -2))), kIdentity, kK, noiseless());
  ASSERT_TRUE(behind.ok());
  EXPECT_EQ(behind.cloud.finite_count(), 0u);
  // A wall straddling the image plane still renders its visible half.
  const RenderResult side = render(one_part(Rectangle{3, 3}, pose_z_along(Vec3d(0.5, 0, 0), Vec3d(1, 0, 0))),
                                   kIdentity, kK, noiseless());
  ASSERT_TRUE(side.ok());
  EXPECT_GT(side.cloud.finite_count(), 10000u);
}

TEST(Renderer, SensorPoseMovesTheView) {
  // The same plane seen from a sensor 1 m back along z reads 1 m deeper.
  const Scene s = one_part(Rectangle{10, 10}, translation(Vec3d(0, 0, 2.0)));
  const RenderResult r = render(s, translation(Vec3d(0, 0, -1.0)), kK, noiseless());
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r.cloud.at(100, 100).z(), 3.0f, 1e-6f);
  const RenderResult looked = render(s, look_at(Vec3d(0, 0, 0), Vec3d(0, 0, 2.0), -Vec3d::UnitY()), kK, noiseless());
  EXPECT_NEAR(looked.cloud.at(320, 240).z(), 2.0f, 1e-5f);
}

TEST(Renderer, ColorsAndLabelsAreOptional) {
  const Scene s = one_part(Sphere{0.3}, translation(Vec3d(0, 0, 2)));
  RenderOptions o = noiseless();
  RenderResult r = render(s, kIdentity, kK, o);
  EXPECT_TRUE(r.cloud.has_colors());
  EXPECT_TRUE(r.cloud.has_labels());
  const auto& c = r.cloud.colors[r.cloud.index(320, 240)];
  EXPECT_GT(c[0], c[1]);  // the part's colour, shaded
  EXPECT_EQ(r.cloud.colors[0][0], 0);  // no return: black
  o.colors = false;
  o.labels = false;
  r = render(s, kIdentity, kK, o);
  EXPECT_FALSE(r.cloud.has_colors());
  EXPECT_FALSE(r.cloud.has_labels());
  EXPECT_FALSE(r.true_labels.empty());  // ground truth is always there
}

TEST(Renderer, RejectsBadInputWithAStatusNamingTheProblem) {
  const Scene s = one_part(Sphere{0.3}, translation(Vec3d(0, 0, 2)));
  RenderOptions o = noiseless();
  o.min_depth_m = -1.0;
  RenderResult r = render(s, kIdentity, kK, o);
  EXPECT_EQ(r.status, RenderStatus::kInvalidOptions);
  EXPECT_NE(r.message.find("RenderOptions.min_depth_m"), std::string::npos) << r.message;
  EXPECT_TRUE(r.cloud.empty());
  o = noiseless();
  o.max_depth_m = std::nan("");
  EXPECT_NE(render(s, kIdentity, kK, o).message.find("max_depth_m"), std::string::npos);
  o = RenderOptions{};
  o.noise->flying_pixel_probability = 2.0;
  r = render(s, kIdentity, kK, o);
  EXPECT_EQ(r.status, RenderStatus::kInvalidOptions);
  EXPECT_NE(r.message.find("DepthNoiseOptions.flying_pixel_probability"), std::string::npos) << r.message;

  PinholeIntrinsics bad = kK;
  bad.fx = 0.0;
  r = render(s, kIdentity, bad, noiseless());
  EXPECT_EQ(r.status, RenderStatus::kInvalidIntrinsics);
  EXPECT_NE(r.message.find("fx"), std::string::npos);

  RigidTransformd T = kIdentity;
  T.translation.x() = std::nan("");
  EXPECT_EQ(render(s, T, kK, noiseless()).status, RenderStatus::kInvalidSensorPose);
  T = kIdentity;
  T.rotation(0, 0) = 2.0;  // not a rotation
  EXPECT_EQ(render(s, T, kK, noiseless()).status, RenderStatus::kInvalidSensorPose);

  Scene broken = one_part(Torus{0.1, 0.3, 1.0}, translation(Vec3d(0, 0, 2)));
  r = render(broken, kIdentity, kK, noiseless());
  EXPECT_EQ(r.status, RenderStatus::kInvalidScene);
  EXPECT_NE(r.message.find("Torus.tube_radius"), std::string::npos) << r.message;
  broken = one_part(Sphere{0.3}, translation(Vec3d(0, 0, 2)));
  broken.parts[0].T_world_part.rotation *= 1.5;
  EXPECT_EQ(render(broken, kIdentity, kK, noiseless()).status, RenderStatus::kInvalidScene);
  broken = one_part(Sphere{0.3}, translation(Vec3d(0, 0, 2)));
  broken.parts[0].label = 5;  // outside its object's labels
  EXPECT_EQ(render(broken, kIdentity, kK, noiseless()).status, RenderStatus::kInvalidScene);
}

TEST(Renderer, ReusedResultMatchesAFreshRender) {
  Scene s = one_part(Sphere{0.3}, translation(Vec3d(0, 0, 2)));
  Renderer renderer;
  RenderResult reused;
  RenderOptions o;
  o.seed = 4;
  renderer.render(one_part(Rectangle{1, 1}, translation(Vec3d(0, 0, 1))), kIdentity, kK, o, &reused);
  renderer.render(s, kIdentity, kK, o, &reused);
  const RenderResult fresh = render(s, kIdentity, kK, o);
  ASSERT_EQ(reused.cloud.size(), fresh.cloud.size());
  EXPECT_EQ(std::memcmp(reused.cloud.points.data(), fresh.cloud.points.data(), fresh.cloud.size() * sizeof(Vec3f)), 0);
  EXPECT_EQ(reused.cloud.labels, fresh.cloud.labels);
  EXPECT_EQ(reused.states, fresh.states);
}

TEST(Scene, AddPartRejectsBadIndices) {
  Scene s;
  EXPECT_THROW(s.add_part(0, 0, Sphere{0.1}, kIdentity, {{1, 2, 3}}), std::invalid_argument);
  const std::size_t obj = s.add_object("x", ObjectKind::kBox, kIdentity);
  EXPECT_THROW(s.add_part(obj, 10, Sphere{0.1}, kIdentity, {{1, 2, 3}}), std::invalid_argument);
  EXPECT_THROW(s.add_part(obj, -1, Sphere{0.1}, kIdentity, {{1, 2, 3}}), std::invalid_argument);
  s.add_part(obj, 9, Sphere{0.1}, kIdentity, {{1, 2, 3}});
  EXPECT_EQ(s.parts.back().label, object_label_base(0) + 9);
  EXPECT_TRUE(s.validate());
}

TEST(Renderer, SmallIntrinsicsWork) {
  PinholeIntrinsics K;
  K.width = 1;
  K.height = 1;
  K.cx = 0;
  K.cy = 0;
  const RenderResult r = render(one_part(Rectangle{1, 1}, translation(Vec3d(0, 0, 1))), kIdentity, K, noiseless());
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r.cloud.at(0, 0).z(), 1.0f, 1e-7f);
}

}  // namespace
}  // namespace cpatch::sim
