// Stages III and IV end to end on a simulated frame: a valve in front of the
// COMAN-like robot, seen by its head sensor with Kinect noise; seeds on the
// ring by the paper's Eq. 2, r-ball neighbourhoods by brute force, batch
// localization, the valve pipeline in both forms, one grasp.

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "cpatch/refine/refine.hpp"
#include "cpatch/robot/models.hpp"
#include "valve_fixture.hpp"

namespace cpatch {
namespace {

constexpr double kDeg = kPi<double> / 180.0;

struct Localized {
  testing::ValveFrame frame;
  BatchLocalizationResult<double> localization;
};

const Localized& localized_valve() {
  static const Localized l = [] {
    Localized out;
    testing::ValveFrameOptions o;
    out.frame = testing::make_valve_frame(o);
    BatchLocalizationOptions lo;
    lo.threads = 2;
    lo.validation.neighbourhood_radius = o.hand_half_size_m;
    BatchLocalizer<double, float> localizer;
    localizer.localize(out.frame.render.cloud.points, DisparityRangeError::kinect(), out.frame.neighbourhoods, lo,
                       &out.localization);
    return out;
  }();
  return l;
}

TEST(ValveEndToEnd, FindsAGraspOnTheRing) {
  const Localized& l = localized_valve();
  const testing::ValveFrame& f = l.frame;
  ASSERT_TRUE(f.ok);
  ASSERT_TRUE(l.localization.ok()) << l.localization.message;
  // Eq. 2 with p_s = 1.2, R = 0.12 m, r = 0.04 m: ceil(11.3) = 12 seeds, one per sector.
  EXPECT_EQ(f.seed_indices.size(), 12u);
  EXPECT_EQ(l.localization.patches.size(), 12u);
  EXPECT_GE(l.localization.fitted, 10);

  const KinematicChain robot = make_coman_like_upper_body(f.T_sensor_base);
  RefineContext<double> ctx;
  ctx.object = f.object;
  ctx.robot = &robot;
  ValveGraspPipeline pipeline;
  pipeline.stage<CurvatureStage>().options.hand_half_size_m = 0.04;
  CandidateSet<double> set = make_candidates(l.localization);
  const GraspAffordance<double> g = refine_grasp(pipeline, set, ctx);
  ASSERT_TRUE(g.found()) << g.message;

  // On the ring: the hand origin (the patch apex) within the tube's extent
  // about the centre circle, with 1 cm for the fit's apex placement.
  const sim::ValveTruth& v = f.truth;
  const Vec3d p = g.T_sensor_hand.translation;
  const double height = v.normal_sensor.dot(p - v.centre_sensor);
  const double radial = vector_to_centre(f.object, p, CentreDirection::kInPlane).norm();
  EXPECT_NEAR(radial, v.ring_radius_m, v.tube_radius_m + 0.01);
  EXPECT_NEAR(height, 0.0, v.tube_radius_m + 0.01);
  // The grasp frame: z within 30 degrees of the valve normal, y within 20 of
  // the in-plane direction to the centre.
  const Mat3d& R = g.T_sensor_hand.rotation;
  EXPECT_LT(angle_between<double>(R.col(2), v.normal_sensor), 30 * kDeg);
  EXPECT_LT(angle_between<double>(R.col(1), vector_to_centre(f.object, p, CentreDirection::kInPlane)), 20 * kDeg);
  // Reachable: the arm puts the hand there (IK tolerance 1e-4 m).
  ASSERT_TRUE(g.has_joint_solution);
  EXPECT_LT((tool_pose(robot, g.q_grasp).translation - p).norm(), 1e-4);
  EXPECT_GT(g.manipulability.inverse_condition, 0.1);
  // Step 14: the updated radius is the ring's centre circle to within 1 cm.
  ASSERT_TRUE(g.object.radius.has_value());
  EXPECT_NEAR(*g.object.radius, v.ring_radius_m, 0.01);

  // Every stage reported; the orientation and robot stages did real work.
  ASSERT_EQ(set.reports.size(), 7u);
  EXPECT_GT(set.reports[4].considered, set.reports[4].kept);  // some poses out of reach
  EXPECT_EQ(set.reports[5].kept, 1);
}

TEST(ValveEndToEnd, RuntimePipelineGivesTheSameGrasp) {
  const Localized& l = localized_valve();
  const KinematicChain robot = make_coman_like_upper_body(l.frame.T_sensor_base);
  RefineContext<double> ctx;
  ctx.object = l.frame.object;
  ctx.robot = &robot;
  ValveGraspPipeline fixed;
  fixed.stage<CurvatureStage>().options.hand_half_size_m = 0.04;
  std::vector<StageSpec> specs = valve_grasp_stage_specs();
  specs[3].parameters = {{"hand_half_size_m", "0.04"}};
  RuntimePipeline<double> runtime;
  std::string why;
  ASSERT_TRUE(build_pipeline(builtin_stage_registry<double>(), specs, &runtime, &why)) << why;
  CandidateSet<double> a = make_candidates(l.localization), b = make_candidates(l.localization);
  const GraspAffordance<double> ga = refine_grasp(fixed, a, ctx);
  const GraspAffordance<double> gb = refine_grasp(runtime, b, ctx);
  ASSERT_TRUE(ga.found() && gb.found());
  EXPECT_EQ(ga.seed, gb.seed);
  EXPECT_EQ(ga.T_sensor_hand.translation, gb.T_sensor_hand.translation);
  EXPECT_EQ(ga.T_sensor_hand.rotation, gb.T_sensor_hand.rotation);
  EXPECT_EQ(ga.q_grasp, gb.q_grasp);
  for (std::size_t i = 0; i < a.candidates.size(); ++i) {
    EXPECT_EQ(a.candidates[i].reason, b.candidates[i].reason) << i;
    EXPECT_EQ(a.candidates[i].dropped_by, b.candidates[i].dropped_by) << i;
  }
}

TEST(ValveEndToEnd, LocalizationDoesNotDependOnThreads) {
  const Localized& l = localized_valve();
  BatchLocalizationOptions lo;
  lo.validation.neighbourhood_radius = 0.04;
  lo.threads = 1;
  const auto one = localize_patches<double, float>(l.frame.render.cloud.points, DisparityRangeError::kinect(),
                                                   l.frame.neighbourhoods, lo);
  ASSERT_EQ(one.patches.size(), l.localization.patches.size());
  for (std::size_t k = 0; k < one.patches.size(); ++k) {
    EXPECT_EQ(one.patches[k].fit.status, l.localization.patches[k].fit.status);
    EXPECT_EQ(one.patches[k].fit.patch.pose().rotation, l.localization.patches[k].fit.patch.pose().rotation);
    EXPECT_EQ(one.patches[k].fit.patch.center(), l.localization.patches[k].fit.patch.center());
    EXPECT_EQ(one.patches[k].validation.residual, l.localization.patches[k].validation.residual);
  }
}

TEST(ValveEndToEnd, AValveOutOfReachGivesNoGraspWithTheReason) {
  testing::ValveFrameOptions o;
  o.valve_in_base = Vec3d(1.1, -0.14, 0.40);  // 1.1 m ahead of the pelvis: beyond the arm
  o.seeds = 8;
  const testing::ValveFrame f = testing::make_valve_frame(o);
  ASSERT_TRUE(f.ok);
  BatchLocalizationOptions lo;
  lo.validation.neighbourhood_radius = o.hand_half_size_m;
  const auto r = localize_patches<double, float>(f.render.cloud.points, DisparityRangeError::kinect(), f.neighbourhoods, lo);
  ASSERT_TRUE(r.ok());
  const KinematicChain robot = make_coman_like_upper_body(f.T_sensor_base);
  RefineContext<double> ctx;
  ctx.object = f.object;
  ctx.robot = &robot;
  ValveGraspPipeline pipeline;
  pipeline.stage<CurvatureStage>().options.hand_half_size_m = 0.04;
  CandidateSet<double> set = make_candidates(r);
  const GraspAffordance<double> g = refine_grasp(pipeline, set, ctx);
  EXPECT_EQ(g.status, GraspStatus::kAllDropped);
  EXPECT_NE(g.message.find("reachability dropped"), std::string::npos) << g.message;
  EXPECT_GT(set.reports[4].dropped_for(DropReason::kGraspUnreachable), 0);
}

}  // namespace
}  // namespace cpatch
