// Method I accuracy on simulated valve walls (valve_evaluation.hpp has the
// data sets and the matching rule). The bounds are what the detector
// achieves today, with a margin of about one frame: they guard against
// regressions; the targets (recall >= 99 %, <= 2 % false) are not
// met yet at the far end of the range, see the comments.
#include <gtest/gtest.h>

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

TEST(ValveAccuracy, ExperimentSetFiftyFrames) {
  ValveScore s;
  ClusterModelsWorkspace ws;
  ClusterModelsResult r;
  for (int i = 0; i < 50; ++i) {
    const ValveFrame f = testing::experiment_frame(i);
    ASSERT_TRUE(f.ok) << f.message;
    detect_cluster_models(OrganizedView::of(f.cloud), ClusterModelOptions{}, &ws, &r);
    ASSERT_TRUE(r.ok()) << r.message;
    testing::score_valves(f, r, &s);
  }
  EXPECT_EQ(s.valves, 50u);
  // Measured: 42 of 50 found; 7 of the 8 misses are beyond 2.5 m (depth
  // noise there is 2-2.5 cm, about a tube radius), the 8th a thick 5.5 cm
  // ring seen at 60 degrees, whose own tube hides its hole.
  EXPECT_GE(s.found, 41u) << misses(s);
  // Measured: no false detection and no duplicate on the 50 frames.
  EXPECT_LE(s.false_detections, 1u) << misses(s);
  EXPECT_LE(s.duplicates, 1u) << misses(s);
  // Measured medians: centre 3.7 mm (after the torus fit moved the circle
  // from the tube's front to its centre circle), axis 0.48 deg, R 1.3 mm.
  EXPECT_LE(ValveScore::median(s.centre_error_m), 0.005);
  EXPECT_LE(ValveScore::median(s.axis_error_deg), 0.7);
  EXPECT_LE(ValveScore::median(s.radius_error_m), 0.002);
}

TEST(ValveAccuracy, PlantWallsWithDistractors) {
  ValveScore s;
  ClusterModelsWorkspace ws;
  ClusterModelsResult r;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const ValveFrame f = testing::plant_wall_frame(seed);
    ASSERT_TRUE(f.ok) << f.message;
    detect_cluster_models(OrganizedView::of(f.cloud), ClusterModelOptions{}, &ws, &r);
    ASSERT_TRUE(r.ok()) << r.message;
    testing::score_valves(f, r, &s);
  }
  EXPECT_EQ(s.valves, 20u);
  // Measured: 19 of 20 found (the miss: a ring cut by a bar, whose arc
  // gave an off-centre circle, counted as a duplicate); of 23 detections 2
  // are false (two arcs on one pipe run: the weak spot against the 2 %
  // target) and 2 duplicates (a second circle on a found ring).
  EXPECT_GE(s.found, 18u) << misses(s);
  EXPECT_LE(s.false_detections, 3u) << misses(s);
  EXPECT_LE(s.duplicates, 3u) << misses(s);
  // Measured medians: centre 2.9 mm, axis 0.55 deg, R 1.3 mm.
  EXPECT_LE(ValveScore::median(s.centre_error_m), 0.004);
  EXPECT_LE(ValveScore::median(s.axis_error_deg), 0.8);
  EXPECT_LE(ValveScore::median(s.radius_error_m), 0.002);
}

}  // namespace
}  // namespace cpatch
