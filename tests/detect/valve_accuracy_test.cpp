// Method I accuracy on simulated valve walls (valve_evaluation.hpp has the
// data sets and the matching rule). The bounds are what the detector
// achieves today, with a margin of about one frame: they guard against
// regressions; the recall target (>= 99 %) is not met yet (small
// thick valves whose hub fills the hole), see the comments.
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <variant>

#include "detect/valve_evaluation.hpp"

namespace cpatch {
namespace {

using testing::ValveFrame;
using testing::ValveScore;

std::string misses(const ValveScore& s) {
  std::string out;
  for (const auto& m : s.misses) out += "\n  " + m;
  return out;
}

// Runs Method I (default options) on frames first..last of `frame` and
// scores its valves; one workspace for all, as a node would use it.
template <typename MakeFrame>
ValveScore detect_and_score(int first, int last, MakeFrame frame) {
  ValveScore s;
  ClusterModelsWorkspace ws;
  ClusterModelsResult r;
  for (int i = first; i <= last; ++i) {
    const ValveFrame f = frame(i);
    EXPECT_TRUE(f.ok) << f.message;
    if (!f.ok) break;
    detect_cluster_models(OrganizedView::of(f.cloud), ClusterModelOptions{}, &ws, &r);
    EXPECT_TRUE(r.ok()) << r.message;
    if (!r.ok()) break;
    testing::score_valves(f, r, &s);
  }
  return s;
}

TEST(ValveAccuracy, ExperimentSetFiftyFrames) {
  const ValveScore s = detect_and_score(0, 49, [](int i) { return testing::experiment_frame(i); });
  EXPECT_EQ(s.valves, 50u);
  // Measured: 47 of 50 found (42 before the plane removal kept the back of
  // far rings; 46 with min_see_through 0.1, which missed a 7.4 cm ring at
  // 3.0 m showing 0.089). The misses: the thick 5.5 cm ring whose hub and
  // tube fill its hole (3 frames, 1.4-2.6 m: no see-through).
  EXPECT_GE(s.found, 46u) << misses(s);
  // Measured: no false detection and no duplicate on the 50 frames.
  EXPECT_LE(s.false_detections, 1u) << misses(s);
  EXPECT_LE(s.duplicates, 1u) << misses(s);
  // Measured medians: centre 2.5 mm (the torus fit of the tube's visible
  // half; the closed torus gave 3.7 mm on the 42 near valves and 5.6 mm on
  // all 47), axis 0.42 deg, R 0.6 mm.
  EXPECT_LE(ValveScore::median(s.centre_error_m), 0.0035);
  EXPECT_LE(ValveScore::median(s.axis_error_deg), 0.6);
  EXPECT_LE(ValveScore::median(s.radius_error_m), 0.001);
}

TEST(ValveAccuracy, ExperimentSetOnPlantWalls) {
  const ValveScore s = detect_and_score(
      0, 49, [](int i) { return testing::experiment_frame(i, sim::ExperimentScenes::kPlantWall); });
  EXPECT_EQ(s.valves, 50u);
  // Measured: 47 of 50 found (39 without the local ring searches). The
  // misses: the clean set's three (the thick 5.5 cm ring whose hub and
  // tube hide its hole).
  EXPECT_GE(s.found, 46u) << misses(s);
  // Measured: 4 false detections, no duplicate: pipe elbows (views 7, 9
  // and 13) and a 19 cm circle on the bar in front of view 0's ring.
  EXPECT_LE(s.false_detections, 5u) << misses(s);
  EXPECT_LE(s.duplicates, 1u) << misses(s);
  // Measured medians: centre 4.0 mm (3.4 mm before the local searches
  // added views at 2.5-2.9 m, 4-18 mm off), axis 0.59 deg.
  EXPECT_LE(ValveScore::median(s.centre_error_m), 0.0045);
  EXPECT_LE(ValveScore::median(s.axis_error_deg), 0.7);
}

TEST(ValveAccuracy, PlantWallsWithDistractors) {
  const ValveScore s = detect_and_score(1, 10, [](int seed) { return testing::plant_wall_frame(std::uint64_t(seed)); });
  EXPECT_EQ(s.valves, 20u);
  // Measured: 20 of 20 found (plant wall 6's ring, cut by a bar, since the
  // split-arc route: complete_split_arcs); 20 detections, none false (was
  // 2 of 23: arcs on a pipe run, now rejected by the see-through test on
  // the first guess), no duplicate.
  EXPECT_GE(s.found, 19u) << misses(s);
  EXPECT_LE(s.false_detections, 1u) << misses(s);
  EXPECT_LE(s.duplicates, 1u) << misses(s);
  // Measured medians: centre 2.1 mm, axis 0.60 deg, R 1.0 mm.
  EXPECT_LE(ValveScore::median(s.centre_error_m), 0.003);
  EXPECT_LE(ValveScore::median(s.axis_error_deg), 0.8);
  EXPECT_LE(ValveScore::median(s.radius_error_m), 0.0015);
}

// Walls 11-80, which no threshold was tuned on (the test above has walls
// 1-10), with both noise models: the false-detection rate there is what a
// user sees. Before the ring band and occlusion rules of ring_validation
// and occluded_sectors it was 9 of 144 (Kinect) and 6 of 138 (harsh); the
// 10 tuning walls had none.
TEST(ValveAccuracy, HeldOutPlantWalls) {
  for (const bool harsh : {false, true}) {
    const ValveScore s =
        detect_and_score(11, 80, [harsh](int seed) { return testing::plant_wall_frame(std::uint64_t(seed), harsh); });
    const std::string noise = harsh ? "harsh" : "kinect";
    // The figures go to the XML report (--gtest_output=xml) for the notes.
    RecordProperty(noise + "_found", int(s.found));
    RecordProperty(noise + "_detections", int(s.detections));
    RecordProperty(noise + "_false", int(s.false_detections));
    RecordProperty(noise + "_duplicates", int(s.duplicates));
    RecordProperty(noise + "_median_centre_um", int(1e6 * ValveScore::median(s.centre_error_m)));
    RecordProperty(noise + "_median_axis_millideg", int(1e3 * ValveScore::median(s.axis_error_deg)));
    RecordProperty(noise + "_median_radius_um", int(1e6 * ValveScore::median(s.radius_error_m)));
    EXPECT_EQ(s.valves, 140u) << noise;
    // Measured: Kinect 138 found, 140 detections, 2 false (elbows whose
    // stubs add coverage), no duplicate, 1 radius more than 10 % off;
    // harsh 139 found, 141 detections, 2 false, none, 2 (138 found without
    // the split-arc route, complete_split_arcs: wall 48). Without the hub
    // route of the hole test (max_hub_hole_ratio) and with
    // early_see_through_fraction 0.5, 134 and 135 found, 1 and 0 radii
    // off: of the small wheels they add, two come out 10-15 % small. Before
    // the search for a larger ring: 131 and 132 found, 4 and 2 duplicates
    // (circles through part of a wheel). The three misses left are
    // 4.6-5.1 cm rings at 1.5-1.7 m whose 1.5 cm hub hides most of the wall
    // behind the hole (walls 17 and 57: see-through 0.049 and 0.017).
    RecordProperty(noise + "_radius_off", int(s.radius_off));
    EXPECT_GE(s.found, 137u) << noise << misses(s);
    EXPECT_LE(s.false_detections, 3u) << noise << misses(s);
    EXPECT_LE(s.duplicates, 1u) << noise << misses(s);
    EXPECT_LE(s.radius_off, 3u) << noise << misses(s);
    // Measured medians: centre 2.1 / 3.0 mm, axis 0.36 / 0.56 deg, R 0.9 mm.
    EXPECT_LE(ValveScore::median(s.centre_error_m), harsh ? 0.0035 : 0.0025) << noise;
    EXPECT_LE(ValveScore::median(s.axis_error_deg), harsh ? 0.7 : 0.5) << noise;
    EXPECT_LE(ValveScore::median(s.radius_error_m), 0.0012) << noise;
  }
}

// Held-out walls where, before the search for a larger ring, a circle
// through half a partly hidden wheel and its hub passed as the valve (0.4
// to 0.8 of the wheel's radius, its centre several centimetres off), once
// or in each of the two clusters a bar cut the wheel into, and the wheel
// itself was not found. Each wheel must now be found once, at its own
// radius. (Wall 22, not listed, improved only part of the way: its 10.7 cm
// wheel went from a 7.2 cm circle to one of 8.6 cm.)
TEST(ValveAccuracy, WheelsAreFoundWholeNotByAPart) {
  const std::pair<std::uint64_t, bool> walls[] = {{48, false},  {73, false},  {73, true},
                                                   {111, false}, {111, true}, {145, false}, {145, true}};
  ClusterModelsWorkspace ws;
  ClusterModelsResult r;
  for (const auto& [seed, harsh] : walls) {
    const ValveFrame f = testing::plant_wall_frame(seed, harsh);
    ASSERT_TRUE(f.ok) << f.message;
    detect_cluster_models(OrganizedView::of(f.cloud), ClusterModelOptions{}, &ws, &r);
    ASSERT_TRUE(r.ok()) << r.message;
    ValveScore s;
    testing::score_valves(f, r, &s);
    const std::string name = f.name + (harsh ? " (harsh)" : "");
    EXPECT_EQ(s.found, s.valves) << name << misses(s);
    EXPECT_EQ(s.duplicates, 0u) << name << misses(s);
    EXPECT_EQ(s.false_detections, 0u) << name << misses(s);
    EXPECT_EQ(s.radius_off, 0u) << name << misses(s);
    // The ring models still describe their clusters: a valve each, and
    // only the cluster's own share of a ring completed across clusters.
    for (const ClusterModel& m : r.models) {
      if (m.type != ModelType::kRing) continue;
      EXPECT_LE(m.inlier_fraction, 1.0) << name;
      ASSERT_GE(m.first_valve, 0) << name;
      ASSERT_LT(std::size_t(m.first_valve), r.valves.size()) << name;
      EXPECT_EQ(std::get<Circle3d>(m.shape).centre, r.valves[std::size_t(m.first_valve)].ring.centre) << name;
    }
  }
}

// The valve task runs Method I without the other models
// (valve_detection_options): that must leave its valves exactly as they
// are. Both runs share one workspace, in alternation, so state that one
// leaves behind for the next would show too.
TEST(ValveAccuracy, OtherModelsDoNotChangeTheValves) {
  ClusterModelsWorkspace ws;
  ClusterModelsResult with, without;
  ClusterModelOptions rings_only;
  rings_only.fit_other_models = false;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const ValveFrame f = testing::plant_wall_frame(seed, seed % 2 == 0);
    ASSERT_TRUE(f.ok) << f.message;
    detect_cluster_models(OrganizedView::of(f.cloud), ClusterModelOptions{}, &ws, &with);
    detect_cluster_models(OrganizedView::of(f.cloud), rings_only, &ws, &without);
    ASSERT_TRUE(with.ok() && without.ok()) << with.message << without.message;
    ASSERT_EQ(with.valves.size(), without.valves.size()) << "plant wall " << seed;
    for (std::size_t i = 0; i < with.valves.size(); ++i) {
      const ValveDetection &a = with.valves[i], &b = without.valves[i];
      EXPECT_EQ(a.ring.centre, b.ring.centre) << "plant wall " << seed << " valve " << i;
      EXPECT_EQ(a.ring.normal, b.ring.normal) << "plant wall " << seed << " valve " << i;
      EXPECT_EQ(a.ring.radius, b.ring.radius) << "plant wall " << seed << " valve " << i;
      EXPECT_EQ(a.tube_radius, b.tube_radius) << "plant wall " << seed << " valve " << i;
      EXPECT_EQ(a.inliers, b.inliers) << "plant wall " << seed << " valve " << i;
    }
    // The rings-only run has no model for the clusters without a valve.
    for (const ClusterModel& m : without.models) EXPECT_TRUE(m.type == ModelType::kRing || m.type == ModelType::kNone);
  }
}

}  // namespace
}  // namespace cpatch
