#include "cpatch/sim/depth_noise.hpp"

#include <cmath>
#include <cstring>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "cpatch/sim/poses.hpp"
#include "cpatch/sim/renderer.hpp"
#include "sim_test_support.hpp"

namespace cpatch::sim {
namespace {

using test::kIdentity;
using test::kK;

Scene wall_at(double z, const Vec3d& normal = -Vec3d::UnitZ()) {
  Scene s;
  const std::size_t w = s.add_background("wall", ObjectKind::kWall, kLabelWall);
  s.add_part(w, 0, Rectangle{50, 50}, pose_z_along(Vec3d(0, 0, z), normal), {{200, 200, 200}});
  return s;
}

/// Only the axial (and optionally lateral) noise: no dropouts, no flying pixels.
DepthNoiseOptions gaussian_only(bool lateral) {
  DepthNoiseOptions n;
  n.random_dropout_probability = 0.0;
  n.grazing_dropout = false;
  n.flying_pixel_probability = 0.0;
  n.lateral_noise = lateral;
  return n;
}

RenderOptions with_noise(const DepthNoiseOptions& n, std::uint64_t seed = 1) {
  RenderOptions o;
  o.noise = n;
  o.seed = seed;
  o.max_depth_m = 20.0;
  return o;
}

TEST(DepthNoise, AxialSigmaMatchesTheFitsDisparityModelAtEveryDepth) {
  // sigma_z = sqrt(m) z^2 / (f b) (DisparityRangeError::depth_sigma): the
  // quantisation step is part of the variance m, not added to it. With
  // n = 307200 samples the standard error of a standard deviation is
  // 1 / sqrt(2 n) = 0.13%; the first-order model's bias at 4 m,
  // 3 (sigma_d / d)^2 = 0.08%; a 1.5% tolerance is > 10 standard errors.
  const DepthNoiseOptions n = gaussian_only(false);
  for (const double z : {0.8, 1.5, 2.5, 4.0}) {
    const RenderResult r = render(wall_at(z), kIdentity, kK, with_noise(n, 7));
    ASSERT_TRUE(r.ok());
    double s1 = 0, s2 = 0;
    int count = 0;
    for (const Vec3f& p : r.cloud.points) {
      if (!p.allFinite()) continue;
      const double e = p.z() - z;
      s1 += e, s2 += e * e, ++count;
    }
    ASSERT_EQ(count, 640 * 480);
    const double mean = s1 / count, sd = std::sqrt(s2 / count - mean * mean);
    EXPECT_NEAR(sd / n.model.depth_sigma(z), 1.0, 0.015) << "z = " << z;
    EXPECT_NEAR(n.depth_sigma(z), n.model.depth_sigma(z), 1e-15);
    EXPECT_LT(std::abs(mean), 0.05 * sd) << "z = " << z;  // unbiased to first order
  }
  // The Kinect numbers the header promises: 4.0 mm at 1 m, 16 mm at 2 m.
  EXPECT_NEAR(n.depth_sigma(1.0), 0.00398, 2e-5);
  EXPECT_NEAR(n.depth_sigma(2.0), 0.01593, 5e-5);
}

TEST(DepthNoise, LateralSigmaIsThePixelVarianceAtDepth) {
  // x = x_n z' + sqrt(p) z' / f g: residual sd sqrt(p) z / f, to the same 1.5%.
  const DepthNoiseOptions n = gaussian_only(true);
  const double z = 2.0;
  const RenderResult r = render(wall_at(z), kIdentity, kK, with_noise(n, 8));
  double sx = 0, sy = 0;
  int count = 0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const Vec3f& p = r.cloud.at(u, v);
      const double ex = (p.x() - (u - kK.cx) / kK.fx * p.z()) / p.z();  // normalised by the measured depth
      const double ey = (p.y() - (v - kK.cy) / kK.fy * p.z()) / p.z();
      sx += ex * ex, sy += ey * ey, ++count;
    }
  }
  const double expected = std::sqrt(n.model.pixel_variance_px2) / n.model.focal_length_px;
  EXPECT_NEAR(std::sqrt(sx / count) / expected, 1.0, 0.015);
  EXPECT_NEAR(std::sqrt(sy / count) / expected, 1.0, 0.015);
}

TEST(DepthNoise, DisparityQuantisationIsVisible) {
  // On a tilted plane without Gaussian noise every depth is f b / (k s) for
  // an integer k, and neighbouring levels are s z^2 / (f b) apart.
  DepthNoiseOptions n = gaussian_only(false);
  n.axial_noise = false;
  const double fb = n.model.focal_length_px * n.model.baseline_m, s = n.disparity_step_px;
  const RenderResult r = render(wall_at(1.5, Vec3d(0, -0.6, -1).normalized()), kIdentity, kK, with_noise(n));
  ASSERT_TRUE(r.ok());
  std::set<float> levels;
  for (const Vec3f& p : r.cloud.points) {
    if (!p.allFinite()) continue;
    const double k = fb / (p.z() * s);
    ASSERT_NEAR(k, std::round(k), 1e-4);  // float storage: relative 6e-8 of k ~ 300
    levels.insert(p.z());
  }
  EXPECT_LT(levels.size(), 400u);  // 307200 points on a few hundred depth levels
  // Near 1.5 m the step is 0.125 * 1.5^2 / 43.5 = 6.5 mm.
  const auto near = levels.lower_bound(1.5f);
  ASSERT_NE(near, levels.end());
  ASSERT_NE(std::next(near), levels.end());
  const double step = *std::next(near) - *near;
  EXPECT_NEAR(step, s * 1.5 * 1.5 / fb, 0.1e-3);
  // With the Gaussian noise on, depths still sit on the lattice.
  const RenderResult noisy = render(wall_at(1.5), kIdentity, kK, with_noise(gaussian_only(false)));
  for (std::size_t i = 0; i < noisy.cloud.size(); i += 97) {
    const double k = fb / (noisy.cloud.points[i].z() * s);
    ASSERT_NEAR(k, std::round(k), 1e-4);
  }
}

TEST(DepthNoise, RandomDropoutFractionMatchesItsProbability) {
  for (const double p : {0.01, 0.1, 0.5}) {
    DepthNoiseOptions n = gaussian_only(false);
    n.random_dropout_probability = p;
    const RenderResult r = render(wall_at(2.0), kIdentity, kK, with_noise(n, 3));
    std::size_t dropped = 0;
    for (const PixelState s : r.states) dropped += s == PixelState::kDroppedRandom;
    const double N = 640.0 * 480.0, sd = std::sqrt(N * p * (1 - p));
    EXPECT_NEAR(double(dropped), N * p, 5.0 * sd) << "p = " << p;  // 5 standard deviations
    EXPECT_EQ(r.cloud.finite_count(), 640u * 480u - dropped);
  }
  DepthNoiseOptions all = gaussian_only(false);
  all.random_dropout_probability = 1.0;
  EXPECT_EQ(render(wall_at(2.0), kIdentity, kK, with_noise(all)).cloud.finite_count(), 0u);
}

TEST(DepthNoise, GrazingDropoutFollowsTheIncidenceRamp) {
  // A wall turned 78 deg from fronto-parallel: incidence spans ~70-85 deg
  // across the image. Expected count = sum over pixels of the ramp's
  // probability at that pixel's own incidence; bound 5 sd of the sum of
  // Bernoulli variances.
  DepthNoiseOptions n = gaussian_only(false);
  n.axial_noise = false;
  n.disparity_step_px = 0.0;
  n.grazing_dropout = true;
  const Vec3d normal = Vec3d(std::sin(78.0 * kPi<double> / 180), 0, -std::cos(78.0 * kPi<double> / 180));
  const RenderResult r = render(wall_at(3.0, normal), kIdentity, kK, with_noise(n, 5));
  ASSERT_TRUE(r.ok());
  const DepthNoiseSampler ramp(n, 0);
  double expected = 0, var = 0;
  std::size_t dropped = 0, surface = 0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * 640 + u;
      if (r.states[i] == PixelState::kNoHit || r.states[i] == PixelState::kOutOfRange) continue;
      ++surface;
      const Vec3d ray = Vec3d((u - kK.cx) / kK.fx, (v - kK.cy) / kK.fy, 1).normalized();
      const double p = ramp.grazing_probability(std::abs(ray.dot(normal)));
      expected += p, var += p * (1 - p);
      dropped += r.states[i] == PixelState::kDroppedGrazing;
    }
  }
  EXPECT_GT(surface, 100000u);
  EXPECT_GT(expected, 0.05 * surface);  // the test sees the ramp, not only its ends
  EXPECT_LT(expected, 0.95 * surface);
  EXPECT_NEAR(double(dropped), expected, 5.0 * std::sqrt(var));
  // A fronto-parallel wall has no grazing dropouts at all.
  const RenderResult front = render(wall_at(3.0), kIdentity, kK, with_noise(n));
  for (const PixelState s : front.states) ASSERT_NE(s, PixelState::kDroppedGrazing);
}

TEST(DepthNoise, GrazingRampValues) {
  DepthNoiseOptions n;
  n.grazing_start_deg = 60;
  n.grazing_end_deg = 80;
  const DepthNoiseSampler s(n, 0);
  const auto at = [&](double deg) { return s.grazing_probability(std::cos(deg * kPi<double> / 180.0)); };
  EXPECT_EQ(at(0), 0.0);
  EXPECT_EQ(at(59.9), 0.0);
  EXPECT_NEAR(at(70), 0.5, 1e-9);
  EXPECT_NEAR(at(75), 0.75, 1e-9);
  EXPECT_EQ(at(80.1), 1.0);
  EXPECT_EQ(at(90), 1.0);
  n.grazing_dropout = false;
  EXPECT_EQ(DepthNoiseSampler(n, 0).grazing_probability(0.0), 0.0);
}

TEST(DepthNoise, FlyingPixelsOnlyAtDepthEdgesAndBetweenTheSurfaces) {
  // A box 1 m in front of a wall; every flying pixel must have a 4-neighbour
  // across a jump > edge_min_jump_m in the clean depth, and lie between its
  // own clean depth and that neighbour's.
  Scene s = wall_at(3.0);
  const std::size_t b = s.add_object("box", ObjectKind::kBox, translation(Vec3d(0, 0, 2)));
  s.add_part(b, 0, Box{Vec3d(0.3, 0.2, 0.1)}, {rotation_about(Vec3d::UnitZ(), 0.3), Vec3d(0, 0, 2)}, {{1, 2, 3}});
  DepthNoiseOptions n = gaussian_only(false);
  n.axial_noise = false;
  n.disparity_step_px = 0.0;
  n.flying_pixel_probability = 1.0;
  const RenderResult r = render(s, kIdentity, kK, with_noise(n));
  ASSERT_TRUE(r.ok());
  std::size_t flying = 0, edges = 0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * 640 + u;
      const double z = r.true_depth[i];
      double lo = z, hi = z;
      bool edge = false;
      const int du[4] = {-1, 1, 0, 0}, dv[4] = {0, 0, -1, 1};
      for (int k = 0; k < 4; ++k) {
        const int x = u + du[k], y = v + dv[k];
        if (x < 0 || y < 0 || x >= 640 || y >= 480) continue;
        const double zn = r.true_depth[static_cast<std::size_t>(y) * 640 + x];
        if (std::abs(zn - z) > n.edge_min_jump_m) edge = true, lo = std::min(lo, zn), hi = std::max(hi, zn);
      }
      edges += edge;
      if (r.states[i] != PixelState::kFlying) {
        ASSERT_FALSE(edge) << "p = 1 mixes every edge pixel: " << u << "," << v;
        continue;
      }
      ++flying;
      ASSERT_TRUE(edge) << u << "," << v;
      EXPECT_GE(r.cloud.points[i].z(), lo - 1e-6);
      EXPECT_LE(r.cloud.points[i].z(), hi + 1e-6);
    }
  }
  EXPECT_GT(flying, 500u);  // the box outline, both sides
  EXPECT_EQ(flying, edges);
  // Without edges there are no flying pixels.
  const RenderResult flat = render(wall_at(3.0), kIdentity, kK, with_noise(n));
  for (const PixelState st : flat.states) ASSERT_NE(st, PixelState::kFlying);
  // With probability 0.3 about 30% of the edge pixels fly (binomial, 5 sd).
  n.flying_pixel_probability = 0.3;
  const RenderResult some = render(s, kIdentity, kK, with_noise(n, 9));
  std::size_t f = 0;
  for (const PixelState st : some.states) f += st == PixelState::kFlying;
  EXPECT_NEAR(double(f), 0.3 * edges, 5.0 * std::sqrt(0.21 * edges));
}

TEST(DepthNoise, SameSeedIsBitIdenticalOtherSeedDiffers) {
  Scene s = wall_at(2.5, Vec3d(0.2, 0.1, -1).normalized());
  const std::size_t b = s.add_object("ball", ObjectKind::kSphere, translation(Vec3d(0, 0, 1.5)));
  s.add_part(b, 0, Sphere{0.3}, translation(Vec3d(0, 0, 1.5)), {{1, 2, 3}});
  const RenderOptions o = with_noise(DepthNoiseOptions::harsh(), 42);
  const RenderResult a = render(s, kIdentity, kK, o), again = render(s, kIdentity, kK, o);
  ASSERT_EQ(a.cloud.size(), again.cloud.size());
  EXPECT_EQ(std::memcmp(a.cloud.points.data(), again.cloud.points.data(), a.cloud.size() * sizeof(Vec3f)), 0);
  EXPECT_EQ(a.states, again.states);
  EXPECT_EQ(a.cloud.labels, again.cloud.labels);
  EXPECT_EQ(a.cloud.colors, again.cloud.colors);
  const RenderResult other = render(s, kIdentity, kK, with_noise(DepthNoiseOptions::harsh(), 43));
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.cloud.size(); ++i) {
    const bool fa = a.cloud.points[i].allFinite(), fo = other.cloud.points[i].allFinite();
    differ += fa != fo || (fa && a.cloud.points[i] != other.cloud.points[i]);
  }
  EXPECT_GT(differ, a.cloud.size() / 2);
  EXPECT_EQ(a.true_depth, other.true_depth);  // the truth does not depend on the seed
}

TEST(DepthNoise, ValidateNamesTheField) {
  std::string why;
  DepthNoiseOptions n;
  EXPECT_TRUE(n.validate(&why));
  EXPECT_TRUE(DepthNoiseOptions::harsh().validate(&why));
  n.disparity_step_px = 0.7;  // step^2 / 12 = 0.041 > m = 0.03
  EXPECT_FALSE(n.validate(&why));
  EXPECT_NE(why.find("DepthNoiseOptions.disparity_step_px"), std::string::npos) << why;
  n = {};
  n.random_dropout_probability = -0.1;
  EXPECT_FALSE(n.validate(&why));
  EXPECT_NE(why.find("random_dropout_probability"), std::string::npos) << why;
  n = {};
  n.grazing_end_deg = 50;  // below the start
  EXPECT_FALSE(n.validate(&why));
  EXPECT_NE(why.find("grazing_end_deg"), std::string::npos) << why;
  n = {};
  n.grazing_start_deg = std::nan("");
  EXPECT_FALSE(n.validate(&why));
  EXPECT_NE(why.find("grazing_start_deg"), std::string::npos) << why;
  n = {};
  n.edge_min_jump_m = 0;
  EXPECT_FALSE(n.validate(&why));
  EXPECT_NE(why.find("edge_min_jump_m"), std::string::npos) << why;
  n = {};
  n.model.baseline_m = -1;
  EXPECT_FALSE(n.validate(&why));
  EXPECT_NE(why.find("baseline_m"), std::string::npos) << why;
}

}  // namespace
}  // namespace cpatch::sim
