#include "cpatch/detect/cluster_models.hpp"
#include "cpatch/fit/simd_level.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <variant>
#include <vector>

#include "cloud/synthetic_scene.hpp"
#include "detect/valve_evaluation.hpp"
#include "support/test_helpers.hpp"

namespace cpatch {
namespace {

using testing::axis_angle_deg;

using testing::NoiseModel;
using testing::Scene;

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
    EXPECT_LT(axis_angle_deg(v.ring.normal, w.valve_normal), 1.5) << z;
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

// Beyond 2.5 m the wall's band (3 depth sigmas + 1 cm) is deeper than the
// valve's 10 cm stand-off: without the window test the back half of the
// ring went with the wall and the valve was lost.
TEST(ClusterModels, PlaneRemovalKeepsTheBackOfAFarRing) {
  const WallScene w = valve_wall(2.8, 0.12, 0.02, 7);
  auto kept_ring_fraction = [&](const ClusterModelOptions& o) {
    ClusterModelsWorkspace ws;
    ClusterModelsResult out;
    EXPECT_TRUE(detail::cluster_models_planes(OrganizedView::of(w.cloud), o, &ws, &out));
    std::size_t ring = 0, kept = 0;
    for (std::size_t i = 0; i < w.cloud.size(); ++i) {
      if (w.cloud.labels[i] != 20 || !w.cloud.points[i].allFinite()) continue;
      ++ring;
      kept += ws.mask[i];
    }
    return ring ? double(kept) / double(ring) : 0.0;
  };
  ClusterModelOptions off;
  off.plane_keep_fraction = 1.0;
  const double with = kept_ring_fraction(ClusterModelOptions{}), without = kept_ring_fraction(off);
  // Measured: 0.97 kept with the window test, 0.75 without (the ring's back).
  EXPECT_GT(with, 0.9);
  EXPECT_GT(with, without + 0.1);
}

TEST(ClusterModels, FarValveIsFound) {
  for (std::uint64_t seed : {7u, 8u, 9u, 10u}) {
    const WallScene w = valve_wall(2.8, 0.12, 0.02, seed);
    const ClusterModelsResult r = detect_cluster_models(OrganizedView::of(w.cloud));
    ASSERT_TRUE(r.ok()) << r.message;
    ASSERT_EQ(r.valves.size(), 1u) << seed;
    // Depth noise is 1.6 cm per point at 2.8 m, about 1000 ring points.
    // Measured over these seeds: centre 3.5-12.1 mm, axis 0.7-2.6 deg.
    EXPECT_LT((r.valves[0].ring.centre - w.valve_centre).norm(), 0.02) << seed;
    EXPECT_LT(axis_angle_deg(r.valves[0].ring.normal, w.valve_normal), 4.0) << seed;
    EXPECT_NEAR(r.valves[0].ring.radius, 0.12, 0.012) << seed;
  }
}

// Plant-wall experiment views where the wheel shares one cluster with its
// pipe (through the harsh depth noise at 2.5-2.9 m, or at 1.6 m for view
// 9's 6.5 cm ring seen 60 degrees off its axis): the global searches'
// circles run along the pipe, and only the searches local to a ball find
// the wheel. The views are checked to be such cases (missed without the
// local searches), so the test cannot pass on views any search finds.
TEST(ClusterModels, AWheelInOneClusterWithItsPipeIsFoundLocally) {
  ClusterModelOptions global_only;
  global_only.local_searches = 0;
  for (int view : {9, 22, 24, 31}) {
    const testing::ValveFrame f = testing::experiment_frame(view, sim::ExperimentScenes::kPlantWall);
    ASSERT_TRUE(f.ok) << f.message;
    testing::ValveScore without, with;
    testing::score_valves(f, detect_cluster_models(OrganizedView::of(f.cloud), global_only), &without);
    const ClusterModelsResult r = detect_cluster_models(OrganizedView::of(f.cloud));
    ASSERT_TRUE(r.ok()) << r.message;
    testing::score_valves(f, r, &with);
    EXPECT_EQ(without.found, 0u) << "view " << view << " is no longer a case for the local searches";
    EXPECT_EQ(with.found, 1u) << "view " << view;
    // View 9 has a false detection either way (a pipe elbow the global
    // searches take); the local searches add none.
    EXPECT_LE(with.false_detections, without.false_detections) << "view " << view;
    // Measured: centre errors 0.8, 4.1, 9.8 and 18.3 mm (the harsh noise
    // is 2.7-4.8 cm per point at 2.5-2.9 m).
    for (double e : with.centre_error_m) EXPECT_LT(e, 0.03) << "view " << view;
  }
}

// Valve-sized spheres and boxes on a wall: round, but no hole to see the
// wall through (the see-through test rejects them before any fit).
TEST(ClusterModels, SpheresAndBoxesAreNotValves) {
  for (double z : {1.2, 2.0, 2.8}) {
    Scene s;
    const Vec3d wall_n = Vec3d(0.15, -0.1, -1).normalized();
    const Vec3d wall_p(0, 0, z);
    s.plane(wall_p, wall_n, 1);
    s.sphere(wall_p + Vec3d(-0.12 * z, 0, 0) + 0.09 * wall_n, 0.08, 30);
    s.sphere(wall_p + Vec3d(0.1 * z, 0.1 * z, 0) + 0.14 * wall_n, 0.13, 31);
    s.box(wall_p + Vec3d(0.15 * z, -0.12 * z, 0) + 0.05 * wall_n, testing::frame_with_z(wall_n), {0.09, 0.09, 0.04}, 40);
    const OrganizedCloud c = s.render(NoiseModel{0.002, 0.01, 0.005, 6.0, 11});
    const ClusterModelsResult r = detect_cluster_models(OrganizedView::of(c));
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_TRUE(r.valves.empty()) << "z " << z << ": " << r.valves.size() << " valves, first R "
                                  << (r.valves.empty() ? 0.0 : r.valves[0].ring.radius);
  }
}

// A small wheel (outer radius 7.2 cm: R 4.9 cm, tube 2.3 cm, hub 1.5 cm)
// seen from the front at 1.2-1.8 m. The hole's test region (R - a - margin)
// is about the hub's size, so the hub fills it; the wall still shows
// around the hub, and the hub route of the hole test accepts the wheel.
TEST(ClusterModels, SmallWheelWhoseHubFillsTheHole) {
  ClusterModelOptions off;
  off.max_hub_hole_ratio = off.max_hole_ratio;
  testing::ValveScore with, without;
  for (double dish : {-0.01, 0.0}) {
    for (double distance : {1.2, 1.5, 1.8}) {
      sim::ValveSceneOptions so;
      so.valve = sim::ValveOptions::from_outer_radius(0.072, 0.046);
      so.valve.dish_m = dish;
      so.sensor_distance_m = distance;
      const sim::SceneResult scene = sim::make_valve_scene(so);
      ASSERT_TRUE(scene.ok()) << scene.message;
      for (std::uint64_t seed : {1u, 2u}) {
        const testing::ValveFrame f =
            testing::render_valve_frame(scene.scene, scene.scene.T_world_sensor_default, seed,
                                        sim::DepthNoiseOptions::kinect(), "small wheel");
        ASSERT_EQ(f.valves.size(), 1u);
        for (auto [o, score] : {std::pair{ClusterModelOptions{}, &with}, std::pair{off, &without}}) {
          const ClusterModelsResult r = detect_cluster_models(OrganizedView::of(f.cloud), o);
          EXPECT_TRUE(r.ok()) << r.message;
          testing::score_valves(f, r, score);
        }
      }
    }
  }
  // Measured: 11 of the 12 frames with the hub route, 9 without it.
  EXPECT_GE(with.found, 10u) << with.found << " with, " << without.found << " without";
  EXPECT_GT(with.found, without.found);
}

TEST(ClusterModels, RingsSplitByABarAreCompleted) {
  // Plant walls where a bar or pipe in front cuts a large ring into arcs
  // that are clusters of their own, each too sparse for min_ring_density:
  // the split-arc route completes them from the other clusters.
  ClusterModelOptions off;
  off.complete_split_arcs = false;
  testing::ValveScore with, without;
  for (auto [wall, harsh] : {std::pair{6, false}, std::pair{120, false}, std::pair{203, false}, std::pair{48, true},
                             std::pair{172, true}, std::pair{185, true}, std::pair{213, true}}) {
    const testing::ValveFrame f = testing::plant_wall_frame(std::uint64_t(wall), harsh);
    for (auto [o, score] : {std::pair{ClusterModelOptions{}, &with}, std::pair{off, &without}}) {
      const ClusterModelsResult r = detect_cluster_models(OrganizedView::of(f.cloud), o);
      EXPECT_TRUE(r.ok()) << r.message;
      testing::score_valves(f, r, score);
    }
  }
  // Measured: every valve of these walls with the route, 7 fewer without,
  // and no false detection either way.
  EXPECT_EQ(with.found, with.valves) << with.found << " of " << with.valves;
  EXPECT_GE(with.found, without.found + 5) << without.found << " without";
  EXPECT_EQ(with.false_detections, 0u);
}

TEST(ClusterModels, SubsetSearchesMatchFullSearches) {
  // A large close valve: its cluster far exceeds max_search_points, and the
  // subset search must find the same ring as the search on all points.
  const WallScene w = valve_wall(0.8, 0.12, 0.02, 3);
  ClusterModelOptions all;
  all.max_search_points = 0;
  const ClusterModelsResult a = detect_cluster_models(OrganizedView::of(w.cloud), all);
  const ClusterModelsResult b = detect_cluster_models(OrganizedView::of(w.cloud));
  ASSERT_EQ(a.valves.size(), 1u);
  ASSERT_EQ(b.valves.size(), 1u);
  ASSERT_GT(b.clusters.cluster_size(b.valves[0].cluster), 4 * ClusterModelOptions{}.max_search_points);
  // Both end in the same full-resolution final fit: within a millimetre.
  EXPECT_LT((a.valves[0].ring.centre - b.valves[0].ring.centre).norm(), 0.001);
  // Deterministic: the same frame twice gives the same ring.
  const ClusterModelsResult c = detect_cluster_models(OrganizedView::of(w.cloud));
  ASSERT_EQ(c.valves.size(), 1u);
  EXPECT_EQ(c.valves[0].ring.centre, b.valves[0].ring.centre);
}

TEST(ClusterModels, NewOptionsAreValidated) {
  // One bad field at a time on default options: refused, naming the field.
  auto expect_refused = [](const char* field, auto set) {
    ClusterModelOptions o;
    set(o);
    std::string why;
    EXPECT_FALSE(o.validate(&why)) << field;
    EXPECT_NE(why.find(field), std::string::npos) << why;
  };
  expect_refused("early_see_through_fraction", [](ClusterModelOptions& o) { o.early_see_through_fraction = 1.5; });
  expect_refused("plane_keep_fraction", [](ClusterModelOptions& o) { o.plane_keep_fraction = -0.1; });
  expect_refused("plane_keep_window", [](ClusterModelOptions& o) { o.plane_keep_window = 9; });
  expect_refused("plane_keep_sigmas", [](ClusterModelOptions& o) { o.plane_keep_sigmas = -1; });
  expect_refused("max_search_points", [](ClusterModelOptions& o) { o.max_search_points = 50; });
  expect_refused("max_plane_contact", [](ClusterModelOptions& o) { o.max_plane_contact = 1.5; });
  expect_refused("larger_ring_evidence", [](ClusterModelOptions& o) { o.larger_ring_evidence = -0.1; });
  expect_refused("larger_ring_evidence", [](ClusterModelOptions& o) { o.larger_ring_evidence = std::nan(""); });
  expect_refused("max_hub_hole_ratio", [](ClusterModelOptions& o) { o.max_hub_hole_ratio = std::nan(""); });
  expect_refused("whole_ring_coverage", [](ClusterModelOptions& o) { o.whole_ring_coverage = 1.5; });
  expect_refused("whole_ring_coverage", [](ClusterModelOptions& o) { o.whole_ring_coverage = -0.1; });
  expect_refused("whole_ring_coverage", [](ClusterModelOptions& o) { o.whole_ring_coverage = std::nan(""); });
  expect_refused("local_searches", [](ClusterModelOptions& o) { o.local_searches = -1; });
  expect_refused("local_searches", [](ClusterModelOptions& o) { o.local_searches = 65; });
  expect_refused("local_search_radius", [](ClusterModelOptions& o) { o.local_search_radius = 0; });
  expect_refused("local_search_radius", [](ClusterModelOptions& o) { o.local_search_radius = std::nan(""); });
  expect_refused("local_ring_coverage", [](ClusterModelOptions& o) { o.local_ring_coverage = 1.5; });
  expect_refused("local_ring_coverage", [](ClusterModelOptions& o) { o.local_ring_coverage = std::nan(""); });
  ClusterModelOptions o;
  o.max_search_points = 0;  // all points
  std::string why;
  EXPECT_TRUE(o.validate(&why)) << why;
}

ValveDetection ring_at(const Vec3d& centre, double R, double a, std::uint32_t cluster) {
  ValveDetection v;
  v.ring = {centre, Vec3d(0, 0, -1), R};
  v.tube_radius = a;
  v.cluster = cluster;
  return v;
}

// A ring whose centre lies in a larger ring's hole is part of that wheel:
// it goes, and the ring model of its cluster then names the larger valve.
TEST(ClusterModels, NestedValvesAreDropped) {
  ClusterModelsResult r;
  r.valves.push_back(ring_at({0.05, 0, 1.5}, 0.06, 0.02, 1));   // in the hole of the last (0.05 < 0.10 - 0.02)
  r.valves.push_back(ring_at({0.5, 0, 1.5}, 0.07, 0.02, 2));    // beside the others
  r.valves.push_back(ring_at({0.62, 0, 1.5}, 0.05, 0.02, 3));   // overlaps the one beside, centre outside its hole
  r.valves.push_back(ring_at({0, 0, 1.5}, 0.10, 0.02, 0));
  r.models.resize(4);
  for (std::uint32_t k = 0; k < 4; ++k) {
    r.models[k].type = ModelType::kRing;
    r.models[k].shape = r.valves[std::size_t(k == 0 ? 3 : k - 1)].ring;
    r.models[k].first_valve = k == 0 ? 3 : int(k) - 1;
  }
  detail::drop_nested_valves(&r);
  ASSERT_EQ(r.valves.size(), 3u);
  EXPECT_EQ(r.valves[0].cluster, 2u);
  EXPECT_EQ(r.valves[1].cluster, 3u);
  EXPECT_EQ(r.valves[2].cluster, 0u);
  EXPECT_EQ(r.models[0].first_valve, 2);
  EXPECT_EQ(r.models[1].first_valve, 2);  // cluster 1's ring was a part of the large wheel
  EXPECT_EQ(std::get<Circle3d>(r.models[1].shape).radius, 0.10);
  EXPECT_EQ(r.models[2].first_valve, 0);
  EXPECT_EQ(r.models[3].first_valve, 1);
  // Without nesting nothing changes.
  detail::drop_nested_valves(&r);
  EXPECT_EQ(r.valves.size(), 3u);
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

// The winner's inliers (ransac_inliers -> select_inliers) are decided in
// float lanes away from the threshold and in double near it: the same
// points as the double test one at a time, on rings from 0.5 to 3 m with
// Method I's tolerances there and with most points placed within half a
// percent of the threshold, for every length of a short last step. The
// float scores stay well inside the band that sends a point to double.
// The runs of a sorted index list inside a pixel window are exactly the
// indices whose pixel lies in it, in order, for windows at the image's
// edges, inside it, one pixel wide, beyond it and empty.
TEST(WindowRuns, VisitExactlyTheIndicesInTheWindow) {
  const std::size_t width = 37, height = 23;
  detail::SplitMix64 rng(5);
  for (const double density : {0.02, 0.3, 1.0}) {
    std::vector<std::uint32_t> sorted;
    for (std::uint32_t i = 0; i < width * height; ++i) {
      if (rng.uniform() < density) sorted.push_back(i);
    }
    std::vector<PixelWindow> windows = {{0, 36, 0, 22}, {5, 5, 3, 19}, {30, 36, 21, 22}, {10, 20, 0, 0},
                                        {0, 3, 7, 7},   {4, 3, 0, 22}, {0, 36, 9, 8}};
    for (int k = 0; k < 200; ++k) {
      const int u0 = int(rng.below(37)), v0 = int(rng.below(23));
      windows.push_back({u0, u0 + int(rng.below(std::uint32_t(37 - u0))), v0, v0 + int(rng.below(std::uint32_t(23 - v0)))});
    }
    for (const PixelWindow& w : windows) {
      std::vector<std::uint32_t> want, got;
      for (std::uint32_t i : sorted) {
        const int u = int(i % width), v = int(i / width);
        if (u >= w.u0 && u <= w.u1 && v >= w.v0 && v <= w.v1) want.push_back(i);
      }
      std::size_t last_end = 0;
      detail::for_each_window_run(sorted, width, w, [&](std::size_t first, std::size_t last) {
        ASSERT_LT(first, last);
        ASSERT_GE(first, last_end);  // runs in order, not overlapping
        last_end = last;
        got.insert(got.end(), sorted.begin() + std::ptrdiff_t(first), sorted.begin() + std::ptrdiff_t(last));
      });
      ASSERT_EQ(got, want) << "density " << density << " window u " << w.u0 << ".." << w.u1 << " v " << w.v0 << ".."
                           << w.v1;
    }
  }
}

// The windowed slab gather (gather_slab over the clusters' runs inside the
// projected window of the ring's region) gathers what a scan of every point
// gathers, in the same order, for the valves found on plant walls and for
// rings off them (larger, smaller, moved, tilted).
TEST(ClusterModels, WindowedSlabEqualsTheFullScan) {
  const ClusterModelOptions o;
  std::size_t gathered = 0, in_windows = 0, cluster_points = 0;
  for (int view : {2, 9, 22, 31, 44}) {
    const testing::ValveFrame f = testing::experiment_frame(view, sim::ExperimentScenes::kPlantWall);
    ASSERT_TRUE(f.ok) << f.message;
    const OrganizedView v = OrganizedView::of(f.cloud);
    ClusterModelsWorkspace ws;
    ClusterModelsResult out;
    ASSERT_TRUE(detail::cluster_models_planes(v, o, &ws, &out)) << out.message;
    detail::cluster_models_fit(v, o, &ws, &out);
    ASSERT_TRUE(ws.grid_projects) << "view " << view;
    ASSERT_FALSE(out.valves.empty()) << "view " << view;
    ws.claimed.assign(v.size(), 0);
    std::vector<RingFit> rings;
    for (const ValveDetection& d : out.valves) {
      const RingFit r{d.ring, d.tube_radius, d.fit};
      rings.push_back(r);
      RingFit larger = r, smaller = r, moved = r, tilted = r;
      larger.circle.radius *= 1.6;
      smaller.circle.radius *= 0.6;
      moved.circle.centre += Vec3d(0.7, -0.4, 0.2) * r.circle.radius;
      tilted.circle.normal = (r.circle.normal + Vec3d(0.6, 0.3, 0)).normalized();
      rings.insert(rings.end(), {larger, smaller, moved, tilted});
    }
    for (const RingFit& ring : rings) {
      const RingTolerances tol = detail::ring_tolerances(o, ring.circle.centre.z(), ring.tube_radius, ws.focal_px);
      ws.grid_projects = true;
      detail::gather_slab(v, out.clusters, ring, tol, &ws);
      const std::vector<Vec3f> windowed = ws.expanded;
      const std::vector<std::uint32_t> windowed_grid = ws.expanded_grid;
      ws.grid_projects = false;
      detail::gather_slab(v, out.clusters, ring, tol, &ws);
      EXPECT_EQ(windowed_grid, ws.expanded_grid) << "view " << view;
      EXPECT_TRUE(windowed == ws.expanded) << "view " << view;
      gathered += ws.expanded.size();
      const PixelWindow w = detail::padded_ball_window(ws, ring.circle.centre, detail::ring_region_reach(ring, tol));
      for (std::size_t k = 0; k < out.clusters.size(); ++k) {
        cluster_points += out.clusters.cluster_size(k);
        detail::for_each_window_run(out.clusters.cluster(k), ws.width, w,
                                    [&](std::size_t first, std::size_t last) { in_windows += last - first; });
      }
    }
  }
  EXPECT_GT(gathered, 10000u);
  EXPECT_LT(in_windows, cluster_points / 5);  // the windows leave most points out
}

TEST(ClusterModels, RayCircleInlierSelectionIsTheDoubleOne) {
  detail::SplitMix64 rng(11);
  for (const double z : {0.5, 1.2, 2.0, 3.0}) {
    const Circle3d c{Vec3d(0.3 * (rng.uniform() - 0.5), 0.2 * (rng.uniform() - 0.5), z),
                     Vec3d(0.4 * (rng.uniform() - 0.5), 0.4 * (rng.uniform() - 0.5), -1).normalized(), 0.07 + 0.13 * rng.uniform()};
    const double tl = 0.03 + 3 * 0.0006 * z, ta = 0.03 + 3 * 0.004 * z * z;
    detail::RayCircleModel m;
    m.inv_lateral2 = 1.0 / (tl * tl);
    m.inv_axial2 = 1.0 / (ta * ta);
    Vec3d t1, t2;
    detail::tangent_basis(c.normal, &t1, &t2);
    std::vector<Vec3f> pts;
    for (int i = 0; i < 3001; ++i) {
      const double ang = 2 * kPi<double> * rng.uniform();
      const Vec3d on = c.centre + c.radius * (std::cos(ang) * t1 + std::sin(ang) * t2);
      Vec3d off(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
      // Nine in ten within half a percent of the threshold (score 1), half
      // of them as near as float's rounding; the rest anywhere up to 4.
      const double spread = i % 2 ? 0.01 : 1e-5;
      const double target = i % 10 ? 1.0 + spread * (rng.uniform() - 0.5) : 4.0 * rng.uniform();
      std::vector<Vec3f> one(1);
      m.points = one;
      for (int k = 0; k < 4; ++k) {  // the score goes about with |off|^2
        one[0] = (on + off).cast<float>();
        off *= std::sqrt(target / std::max(m.squared_distance(c, 0), 1e-12));
      }
      pts.push_back((on + off).cast<float>());
    }
    m.points = pts;
    std::size_t near_threshold = 0;
    float worst = 0;
    for (std::size_t i = 0; i < pts.size(); i += detail::kPointLanes) {
      detail::PointLanes p;
      detail::load_point_lanes(pts, nullptr, pts.size(), i, &p);
      const detail::PointLane d2 = m.squared_distance(c, p.x, p.y, p.z);
      for (int j = 0, lanes = detail::valid_lanes(pts.size(), i); j < lanes; ++j) {
        const double exact_d2 = m.squared_distance(c, i + std::size_t(j));
        worst = std::max(worst, float(std::abs(d2[j] - exact_d2) / std::max(exact_d2, 1e-3)));
        near_threshold += std::abs(exact_d2 - 1.0) < 0.005 ? 1 : 0;
      }
    }
    EXPECT_LT(worst, 1e-3) << "float score error at " << z << " m";
    EXPECT_GT(near_threshold, 1500u) << z;
    for (std::size_t n : {pts.size(), pts.size() - 1, pts.size() - 2, pts.size() - 3}) {
      m.points = Span<const Vec3f>(pts.data(), n);
      std::vector<std::uint32_t> one_at_a_time, selected;
      for (std::size_t i = 0; i < n; ++i) {
        if (m.inlier(c, i, 1.0)) one_at_a_time.push_back(std::uint32_t(i));
      }
      ransac_inliers(m, c, 1.0, &selected);
      EXPECT_EQ(selected, one_at_a_time) << z << " m, " << n << " points";
      EXPECT_GT(one_at_a_time.size(), n / 4) << z;  // both sides of the threshold were tested
      EXPECT_LT(one_at_a_time.size(), 3 * n / 4) << z;
    }
  }
}

}  // namespace
}  // namespace cpatch

namespace cpatch {
namespace {

// The sectors of the ring tests (10 degrees) and of the tube radius (30
// degrees): floor((atan2 + pi) / width) at every angle off a boundary, at
// tiny and large radii; never outside [0, 4 x PerQuadrant).
template <int PerQuadrant>
void expect_sectors_of_atan2() {
  const double width = 2 * kPi<double> / (4 * PerQuadrant);
  int checked = 0;
  for (int i = 0; i < 7200; ++i) {
    const double a = -kPi<double> + 2 * kPi<double> * (i + 0.5) / 7200.0;  // never on a 10 degree boundary
    for (double r : {1e-6, 0.3, 250.0}) {
      const double y = r * std::sin(a), x = r * std::cos(a);
      const int want = int(std::floor((std::atan2(y, x) + kPi<double>) / width));
      ASSERT_EQ(detail::angle_sector<PerQuadrant>(y, x), want) << "angle " << a << " radius " << r;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 3 * 7200);
  // On the axes (quadrant boundaries) either neighbouring sector will do.
  auto near = [](int got, int upper) { return got == upper || got == upper - 1; };
  EXPECT_TRUE(near(detail::angle_sector<PerQuadrant>(0, 1), 2 * PerQuadrant));       // 0 degrees
  EXPECT_TRUE(near(detail::angle_sector<PerQuadrant>(1, 0), 3 * PerQuadrant));       // 90
  EXPECT_TRUE(near(detail::angle_sector<PerQuadrant>(-1, 0), PerQuadrant));          // -90
  EXPECT_EQ(detail::angle_sector<PerQuadrant>(0, -1), 4 * PerQuadrant - 1);          // 180: the last sector
  EXPECT_EQ(detail::angle_sector<PerQuadrant>(0, 0), 2 * PerQuadrant);               // the origin: as atan2(0, 0) = 0
}

TEST(RingValidation, AngleSectorsAreThoseOfAtan2) {
  expect_sectors_of_atan2<9>();
  expect_sectors_of_atan2<3>();
}

// RANSAC's ring circle divides the residual along the viewing ray by the
// depth tolerance and across it by the lateral one; its inlier test (squares,
// one root) agrees with its distance.
TEST(ClusterModels, RayCircleDistanceSplitsAlongAndAcrossTheRay) {
  const Circle3d c{Vec3d(0, 0, 2), Vec3d(0, 0, -1), 0.1};
  const Vec3d nearest(0.1, 0, 2), ray = nearest.normalized();
  const Vec3d lateral = Vec3d::UnitY().cross(ray).normalized();  // in the x-z plane, across the ray
  const double delta = 0.01, tl = 0.02, ta = 0.08;
  std::vector<Vec3f> pts{(nearest + delta * ray).cast<float>(), (nearest + delta * lateral).cast<float>()};
  detail::SplitMix64 rng(5);
  for (int i = 0; i < 2000; ++i) {
    const double ang = 2 * kPi<double> * rng.uniform(), off = 0.12 * rng.uniform();
    const Vec3d dir(std::cos(ang), std::sin(ang), 0);
    pts.push_back((c.centre + c.radius * dir + off * Vec3d(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5))
                      .cast<float>());
  }
  detail::RayCircleModel m;
  m.points = pts;
  m.inv_lateral2 = 1.0 / (tl * tl);
  m.inv_axial2 = 1.0 / (ta * ta);
  EXPECT_NEAR(m.distance(c, 0), delta / ta, 1e-5);
  EXPECT_NEAR(m.distance(c, 1), delta / tl, 1e-5);
  for (const double t : {0.6, 1.0, 1.7}) {
    int inliers = 0;
    for (std::size_t i = 2; i < pts.size(); ++i) {
      const double d = m.distance(c, i);
      if (std::abs(d - t) < 1e-9) continue;  // on the threshold: rounding may go either way
      ASSERT_EQ(m.inlier(c, i, t), d <= t) << "point " << i << " distance " << d << " threshold " << t;
      inliers += d <= t ? 1 : 0;
    }
    EXPECT_GT(inliers, 100) << t;  // both sides of the threshold were tested
    EXPECT_LT(inliers, 1900) << t;
  }
  // RANSAC scores several points at a time (count_inliers, in float lanes
  // of detail::kPointLanes points): the same count as one at a time, for
  // a short last step of every length, with a point on the circle's axis
  // and one at the sensor among them.
  pts.push_back(c.centre.cast<float>());
  pts.push_back(Vec3f::Zero());
  m.points = pts;
  std::vector<std::uint32_t> idx(pts.size());
  for (std::uint32_t i = 0; i < idx.size(); ++i) idx[i] = idx.size() - 1 - i;
  for (const double t : {0.6, 1.0, 1.7, 1e6}) {
    for (std::size_t n : {idx.size(), idx.size() - 1, idx.size() - 2, idx.size() - 3, std::size_t(1), std::size_t(0)}) {
      std::size_t one_at_a_time = 0;
      for (std::size_t k = 0; k < n; ++k) one_at_a_time += m.inlier(c, idx[k], t) ? 1 : 0;
      EXPECT_EQ(m.count_inliers(c, idx.data(), n, t), one_at_a_time) << "threshold " << t << ", " << n << " points";
    }
  }
  EXPECT_TRUE(std::isfinite(m.distance(c, pts.size() - 1)));
  EXPECT_TRUE(std::isfinite(m.distance(c, pts.size() - 2)));
}

#if CPATCH_WIDE_KERNELS
// Where the CPU has AVX2, RANSAC scores eight points at a time
// (detail/ray_circle_lanes.hpp): every score equals the four-lane one bit
// for bit, through an index and without, for a short last step of every
// length, with a point on the axis and one at the sensor among them; and
// count_inliers and the inlier selection agree at both SIMD levels.
TEST(ClusterModels, RayCircleEightLaneScoresEqualFour) {
  if (detected_simd_level() < SimdLevel::kAvx2) GTEST_SKIP() << "no AVX2 on this CPU";
  const Circle3d circles[] = {{Vec3d(0.1, -0.05, 0.6), Vec3d(0.2, 0.1, -1).normalized(), 0.05},
                              {Vec3d(-0.4, 0.2, 2.8), Vec3d(-0.3, 0.4, -1).normalized(), 0.2}};
  for (const Circle3d& c : circles) {
    Vec3d t1, t2;
    detail::tangent_basis(c.normal, &t1, &t2);
    detail::SplitMix64 rng(17);
    std::vector<Vec3f> pts;
    for (int i = 0; i < 1500; ++i) {
      const double ang = 2 * kPi<double> * rng.uniform(), off = 0.3 * c.radius;
      pts.push_back((c.centre + c.radius * (std::cos(ang) * t1 + std::sin(ang) * t2) +
                     off * Vec3d(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5))
                        .cast<float>());
    }
    pts.push_back(c.centre.cast<float>());
    pts.push_back(Vec3f::Zero());
    detail::RayCircleModel m;
    m.points = pts;
    m.inv_lateral2 = 1.0 / std::pow(0.05 * c.radius, 2);  // tolerances that split the points
    m.inv_axial2 = 1.0 / std::pow(0.1 * c.radius, 2);
    detail::RayCircleLaneConstants k;
    k.centre = c.centre.cast<float>();
    k.normal = c.normal.cast<float>();
    k.radius = float(c.radius);
    k.inv_lateral2 = float(m.inv_lateral2);
    k.inv_axial2 = float(m.inv_axial2);
    std::vector<std::uint32_t> idx(pts.size());
    for (std::uint32_t i = 0; i < idx.size(); ++i) idx[i] = std::uint32_t((i * 7919u) % idx.size());
    const std::uint32_t* const indices[] = {nullptr, idx.data()};
    for (const std::uint32_t* index : indices) {
      for (std::size_t n = pts.size(); n + 8 > pts.size(); --n) {
        for (std::size_t first = 0; first < n; first += 8) {
          float wide[8];
          detail::ray_circle_scores_avx2(pts, index, n, first, k, wide);
          for (std::size_t half = first; half < std::min(n, first + 8); half += detail::kPointLanes) {
            detail::PointLanes p;
            detail::load_point_lanes(pts, index, n, half, &p);
            const detail::PointLane four = m.squared_distance(c, p.x, p.y, p.z);
            for (int j = 0; j < detail::valid_lanes(n, half); ++j) {
              ASSERT_EQ(wide[half - first + std::size_t(j)], four[j]) << "point " << half + std::size_t(j) << " of " << n;
            }
          }
        }
      }
    }
    for (const double t : {1.0, 1.5, 2.0}) {
      std::vector<std::uint32_t> four, eight;
      set_simd_level(SimdLevel::kBaseline);
      const std::size_t counted_four = m.count_inliers(c, idx.data(), idx.size(), t);
      m.select_inliers(c, t, &four);
      set_simd_level(SimdLevel::kAvx512);
      EXPECT_EQ(m.count_inliers(c, idx.data(), idx.size(), t), counted_four) << t;
      m.select_inliers(c, t, &eight);
      EXPECT_EQ(four, eight) << t;
      EXPECT_GT(counted_four, 100u) << t;
      EXPECT_LT(counted_four, pts.size() - 100) << t;
    }
  }
}
#endif  // CPATCH_WIDE_KERNELS

}  // namespace
}  // namespace cpatch
