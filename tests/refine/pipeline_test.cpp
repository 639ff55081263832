// The two pipeline forms, stage reports, the registry of stages by name,
// user-defined stages and the final grasp selection.

#include <cmath>
#include <cstring>
#include <iterator>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "candidate_builders.hpp"
#include "cpatch/refine/grasp_affordance.hpp"
#include "cpatch/refine/patch_status.hpp"
#include "cpatch/refine/runtime_pipeline.hpp"
#include "cpatch/refine/stage_registry.hpp"
#include "cpatch/refine/valve_pipeline.hpp"
#include "cpatch/robot/models.hpp"

namespace cpatch {
namespace {

using testing::candidate;
using testing::ring_patch;

/// A user-defined stage: drops the patches whose centre lies less than
/// min_height_m above the object centre ("above": sensor -y, up in the image).
struct MinHeightStage {
  struct Options {
    double min_height_m = 0.0;
    bool validate(std::string* why) const {
      if (std::isfinite(min_height_m)) return true;
      if (why) *why = "MinHeightStage.min_height_m must be finite";
      return false;
    }
    template <typename V>
    void visit_fields(V& v) {
      v("min_height_m", min_height_m);
    }
  } options;

  const char* name() const { return "min_height"; }
  bool validate(std::string* why) const { return options.validate(why); }
  template <typename S>
  void apply(CandidateSet<S>& set, const RefineContext<S>& context) const {
    set.for_each_kept([&](Candidate<S>& c) {
      const double h = -double(c.patch.center().y() - context.object.centre.y());
      if (h < options.min_height_m) set.drop(c, DropReason::kCustom, h);
    });
  }
};

/// A user-defined scoring stage for one scalar only: prefers patches near a point.
struct PreferNearStage {
  Vec3d point = Vec3d::Zero();
  const char* name() const { return "prefer_near"; }
  void apply(CandidateSet<double>& set, const RefineContext<double>&) const {
    set.for_each_kept([&](Candidate<double>& c) { c.score = -(c.patch.center() - point).norm(); });
  }
};

const KinematicChain& coman_head_tilted_045() {
  static const KinematicChain robot = make_coman_like_upper_body(coman_like_head_sensor_pose(0.45));
  return robot;
}

/// A valve in front of the COMAN-like robot's right shoulder, axis toward
/// the head sensor, and candidates on its ring: 16 good ones and a few
/// that the geometric stages drop.
struct RobotValve {
  RefineContext<double> ctx;
  CandidateSet<double> set;
};

RobotValve robot_valve() {
  RobotValve v;
  const Vec3d centre = coman_like_head_sensor_pose(0.45) * Vec3d(0.50, -0.14, 0.40);
  v.ctx.object = ObjectModel<double>::circle(centre, (-centre).normalized(), 0.12);
  v.ctx.robot = &coman_head_tilted_045();
  int seed = 0;
  for (int k = 0; k < 16; ++k) v.set.candidates.push_back(candidate(ring_patch(v.ctx.object, k * kPi<double> / 8), seed++));
  v.set.candidates.push_back(candidate(ring_patch(v.ctx.object, 0.3, -40.0, -60.0), seed++));  // curvature
  v.set.candidates.push_back(candidate(ring_patch(v.ctx.object, 0.9).flipped(), seed++));       // grasp frame flips it back
  Candidate<double> bad = candidate(ring_patch(v.ctx.object, 1.3), seed++);
  bad.validation.coverage = 0.3;
  v.set.candidates.push_back(bad);
  return v;
}

bool same_double(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_identical(const CandidateSet<double>& a, const CandidateSet<double>& b) {
  ASSERT_EQ(a.candidates.size(), b.candidates.size());
  for (std::size_t i = 0; i < a.candidates.size(); ++i) {
    const Candidate<double>& x = a.candidates[i];
    const Candidate<double>& y = b.candidates[i];
    SCOPED_TRACE("candidate " + std::to_string(i));
    EXPECT_EQ(x.reason, y.reason);
    EXPECT_EQ(x.dropped_by, y.dropped_by);
    EXPECT_TRUE(same_double(x.drop_value, y.drop_value)) << x.drop_value << " vs " << y.drop_value;
    EXPECT_TRUE(same_double(x.score, y.score));
    EXPECT_EQ(x.patch.pose().rotation, y.patch.pose().rotation);
    EXPECT_EQ(x.patch.pose().translation, y.patch.pose().translation);
    EXPECT_EQ(x.patch.surface(), y.patch.surface());
    EXPECT_EQ(x.T_sensor_hand.rotation, y.T_sensor_hand.rotation);
    EXPECT_EQ(x.has_joint_solution, y.has_joint_solution);
    if (x.has_joint_solution && y.has_joint_solution) {
      EXPECT_EQ(x.q_grasp, y.q_grasp);
      EXPECT_EQ(x.q_turned, y.q_turned);
    }
  }
  ASSERT_EQ(a.reports.size(), b.reports.size());
  for (std::size_t k = 0; k < a.reports.size(); ++k) {
    EXPECT_EQ(a.reports[k].name, b.reports[k].name);
    EXPECT_EQ(a.reports[k].considered, b.reports[k].considered);
    EXPECT_EQ(a.reports[k].kept, b.reports[k].kept);
    EXPECT_EQ(a.reports[k].dropped, b.reports[k].dropped);
  }
  ASSERT_EQ(a.updated_object.has_value(), b.updated_object.has_value());
  if (a.updated_object) {
    EXPECT_TRUE(same_double(*a.updated_object->radius, *b.updated_object->radius));
  }
}

RuntimePipeline<double> runtime_valve_pipeline(std::vector<StageSpec> specs = valve_grasp_stage_specs()) {
  RuntimePipeline<double> p;
  std::string why;
  EXPECT_TRUE(build_pipeline(builtin_stage_registry<double>(), specs, &p, &why)) << why;
  return p;
}

TEST(Pipeline, BothFormsGiveIdenticalResults) {
  RobotValve a = robot_valve(), b = robot_valve();
  const GraspAffordance<double> ga = refine_grasp(ValveGraspPipeline{}, a.set, a.ctx);
  const GraspAffordance<double> gb = refine_grasp(runtime_valve_pipeline(), b.set, b.ctx);
  ASSERT_TRUE(ga.found()) << ga.message;
  ASSERT_TRUE(gb.found()) << gb.message;
  expect_identical(a.set, b.set);
  EXPECT_EQ(ga.seed, gb.seed);
  EXPECT_EQ(ga.T_sensor_hand.translation, gb.T_sensor_hand.translation);
  EXPECT_TRUE(same_double(ga.score, gb.score));
  // Every stage ran and the robot stages saw candidates.
  ASSERT_EQ(a.set.reports.size(), 7u);
  EXPECT_GT(a.set.reports[4].considered, 0);
  EXPECT_EQ(a.set.reports[5].kept, 1);
}

TEST(Pipeline, BothFormsAgreeWithOptionsSetInCodeAndByName) {
  RobotValve a = robot_valve(), b = robot_valve();
  ValveGraspPipeline p;
  p.stage<OrientationStage>().options.max_y_angle_deg = 10.0;
  p.stage<CurvatureStage>().options.hand_half_size_m = 0.04;
  p.stage<ReachabilityStage>().options.turn_deg = 30.0;
  p.stage<MinTorqueStage>().options.score = TorqueScore::kTangentialForce;
  std::vector<StageSpec> specs = valve_grasp_stage_specs();
  specs[2].parameters = {{"max_y_angle_deg", "10"}};
  specs[3].parameters = {{"hand_half_size_m", "0.04"}};
  specs[4].parameters = {{"turn_deg", "30"}};
  specs[5].parameters = {{"score", "tangential_force"}};
  const GraspAffordance<double> ga = refine_grasp(p, a.set, a.ctx);
  const GraspAffordance<double> gb = refine_grasp(runtime_valve_pipeline(specs), b.set, b.ctx);
  EXPECT_EQ(ga.status, gb.status);
  expect_identical(a.set, b.set);
}

TEST(Pipeline, ReportsAccountForEveryCandidate) {
  RobotValve v = robot_valve();
  const GraspAffordance<double> g = refine_grasp(ValveGraspPipeline{}, v.set, v.ctx);
  ASSERT_TRUE(g.found());
  int previous_kept = static_cast<int>(v.set.candidates.size());
  for (std::size_t k = 0; k < v.set.reports.size(); ++k) {
    const StageReport& r = v.set.reports[k];
    EXPECT_EQ(r.considered, previous_kept) << r.name;
    int dropped = 0;
    for (int reason = 0; reason < kDropReasonCount; ++reason) dropped += r.dropped[reason];
    EXPECT_EQ(dropped, r.dropped_total()) << r.name;
    int by_candidates = 0;
    for (const Candidate<double>& c : v.set.candidates) by_candidates += c.dropped_by == static_cast<int>(k) ? 1 : 0;
    EXPECT_EQ(by_candidates, r.dropped_total()) << r.name;
    previous_kept = r.kept;
  }
  EXPECT_EQ(v.set.reports[0].dropped_for(DropReason::kCoverageTooLow), 1);
  EXPECT_EQ(v.set.reports[3].dropped_for(DropReason::kCurvatureTooHigh), 1);
  // The flipped candidate came back in the grasp frame and survived the geometric stages.
  EXPECT_NE(v.set.candidates[17].dropped_by, 0);
  EXPECT_NE(v.set.candidates[17].dropped_by, 2);
  const std::string drops = describe_drops(v.set.reports);
  EXPECT_NE(drops.find("validation dropped 1 (coverage_too_low 1)"), std::string::npos) << drops;
  EXPECT_NE(drops.find("min_torque dropped"), std::string::npos) << drops;
}

TEST(Pipeline, TheGraspIsTheSelectedCandidate) {
  RobotValve v = robot_valve();
  const GraspAffordance<double> g = refine_grasp(ValveGraspPipeline{}, v.set, v.ctx);
  ASSERT_TRUE(g.found());
  const Candidate<double>& c = v.set.candidates[static_cast<std::size_t>(g.candidate)];
  EXPECT_TRUE(c.kept());
  EXPECT_EQ(g.seed, c.seed);
  EXPECT_EQ(g.T_sensor_hand.translation, c.T_sensor_hand.translation);
  EXPECT_DOUBLE_EQ(g.score, c.manipulability.force_ellipsoid_volume);
  EXPECT_TRUE(g.has_joint_solution);
  // The hand frame: z toward the sensor, y toward the centre, a proper rotation.
  const Mat3d& R = g.T_sensor_hand.rotation;
  EXPECT_NEAR((R.transpose() * R - Mat3d::Identity()).norm(), 0.0, 1e-12);
  EXPECT_GT(R.col(2).dot(-g.T_sensor_hand.translation), 0.0);
  EXPECT_GT(R.col(1).dot(v.ctx.object.centre - g.T_sensor_hand.translation), 0.0);
  // IK placed the tool there (tolerance: IkOptions::position_tolerance).
  EXPECT_LT((tool_pose(coman_head_tilted_045(), g.q_grasp).translation - g.T_sensor_hand.translation).norm(), 1e-4);
  // Step 14: the ring patches sit on the R = 0.12 m circle.
  ASSERT_TRUE(g.object.radius.has_value());
  EXPECT_NEAR(*g.object.radius, 0.12, 1e-12);
}

TEST(Pipeline, InvalidOptionsOrContextRunNothing) {
  RobotValve v = robot_valve();
  const CandidateSet<double> before = v.set;
  ValveGraspPipeline p;
  p.stage<OrientationStage>().options.max_z_angle_deg = -1.0;
  std::string why;
  EXPECT_FALSE(p.validate(&why));
  GraspAffordance<double> g = refine_grasp(p, v.set, v.ctx);
  EXPECT_EQ(g.status, GraspStatus::kInvalidOptions);
  EXPECT_NE(g.message.find("stage 'orientation': OrientationStageOptions.max_z_angle_deg = -1"), std::string::npos)
      << g.message;
  expect_identical(before, v.set);

  RuntimePipeline<double> rp = runtime_valve_pipeline();
  rp.stages[2].target<OrientationStage>()->options.max_z_angle_deg = -1.0;
  EXPECT_EQ(refine_grasp(rp, v.set, v.ctx).status, GraspStatus::kInvalidOptions);

  v.ctx.object.centre.x() = std::nan("");
  g = refine_grasp(ValveGraspPipeline{}, v.set, v.ctx);
  EXPECT_EQ(g.status, GraspStatus::kInvalidContext);
  EXPECT_NE(g.message.find("ObjectModel.centre"), std::string::npos);
  v.ctx = robot_valve().ctx;
  v.ctx.robot = nullptr;
  g = refine_grasp(runtime_valve_pipeline(), v.set, v.ctx);
  EXPECT_EQ(g.status, GraspStatus::kInvalidContext);
  EXPECT_NE(g.message.find("stage 'reachability'"), std::string::npos);
  expect_identical(before, v.set);

  RuntimePipeline<double> with_empty;
  with_empty.stages.resize(1);
  EXPECT_FALSE(with_empty.validate(&why));
  EXPECT_EQ(with_empty.run(v.set, v.ctx).status, PipelineStatus::kInvalidOptions);
}

TEST(Pipeline, NoCandidatesAndAllDropped) {
  RefineContext<double> ctx;
  ctx.object = testing::front_valve();
  CandidateSet<double> empty;
  GraspAffordance<double> g = refine_grasp(Pipeline<ValidationStage>{}, empty, ctx);
  EXPECT_EQ(g.status, GraspStatus::kNoCandidates);
  CandidateSet<double> set;
  for (int k = 0; k < 3; ++k) {
    Candidate<double> c = candidate(ring_patch(ctx.object, k), k);
    c.validation.residual = 0.5;
    set.candidates.push_back(c);
  }
  set.candidates[2].reason = DropReason::kFitFailed;
  set.candidates[2].dropped_by = kDroppedBeforePipeline;
  g = refine_grasp(Pipeline<ValidationStage, OrientationStage>{}, set, ctx);
  EXPECT_EQ(g.status, GraspStatus::kAllDropped);
  EXPECT_FALSE(g.found());
  EXPECT_NE(g.message.find("all 3 candidates dropped: 1 failed fits before the pipeline; validation dropped 2 "
                           "(residual_too_large 2)"),
            std::string::npos)
      << g.message;
  EXPECT_EQ(g.object.radius, ctx.object.radius);
}

TEST(Pipeline, SelectionPrefersTheScoreThenTheLowestIndex) {
  RefineContext<double> ctx;
  ctx.object = testing::front_valve();
  CandidateSet<double> set;
  for (int k = 0; k < 4; ++k) set.candidates.push_back(candidate(ring_patch(ctx.object, k), k));
  EXPECT_EQ(select_grasp(set, ctx).candidate, 0);  // all scores 0: the first
  set.candidates[2].score = 3.0;
  set.candidates[3].score = 3.0;
  EXPECT_EQ(select_grasp(set, ctx).candidate, 2);
  set.candidates[2].reason = DropReason::kCustom;
  EXPECT_EQ(select_grasp(set, ctx).candidate, 3);
}

TEST(Pipeline, AUserStageInBothForms) {
  RobotValve a = robot_valve(), b = robot_valve();
  MinHeightStage high;
  high.options.min_height_m = 0.05;
  Pipeline<ValidationStage, GraspFrameStage, MinHeightStage, PreferNearStage> p;
  p.stage<MinHeightStage>() = high;
  p.stage<PreferNearStage>().point = a.ctx.object.centre + Vec3d(0.2, -0.2, 0.0);  // up and to the right
  RuntimePipeline<double> rp;
  rp.add(ValidationStage{}).add(GraspFrameStage{}).add(high).add(p.stage<PreferNearStage>());
  const GraspAffordance<double> ga = refine_grasp(p, a.set, a.ctx);
  const GraspAffordance<double> gb = refine_grasp(rp, b.set, b.ctx);
  ASSERT_TRUE(ga.found());
  expect_identical(a.set, b.set);
  EXPECT_EQ(ga.seed, gb.seed);
  for (const Candidate<double>& c : a.set.candidates) {
    if (c.dropped_by != 2) continue;
    EXPECT_EQ(c.reason, DropReason::kCustom);
    EXPECT_LT(c.drop_value, 0.05);
  }
  EXPECT_EQ(a.set.reports[2].name, "min_height");
  EXPECT_GT(a.set.reports[2].dropped_for(DropReason::kCustom), 5);  // the lower half of the ring at least
  // The grasp is the kept patch nearest the point, and high enough.
  const Vec3d grasp_centre = ga.patch.center();
  EXPECT_GE(-(grasp_centre.y() - a.ctx.object.centre.y()), 0.05);
  for (const Candidate<double>& c : a.set.candidates) {
    if (!c.kept()) continue;
    EXPECT_LE(ga.score, 0.0);
    EXPECT_GE(ga.score, c.score);
  }
}

TEST(StageRegistry, BuildsUserStagesByName) {
  StageRegistry<double> registry = builtin_stage_registry<double>();
  registry.add<MinHeightStage>("min_height");
  registry.add<PreferNearStage>("prefer_near");
  StageSpec spec;
  std::string why;
  ASSERT_TRUE(parse_stage_spec("min_height:min_height_m=0.07", &spec, &why)) << why;
  AnyStage<double> stage;
  ASSERT_TRUE(registry.make(spec, &stage, &why)) << why;
  EXPECT_STREQ(stage.name(), "min_height");
  ASSERT_NE(stage.target<MinHeightStage>(), nullptr);
  EXPECT_DOUBLE_EQ(stage.target<MinHeightStage>()->options.min_height_m, 0.07);
  EXPECT_EQ(stage.target<OrientationStage>(), nullptr);
  // A stage without options takes none.
  EXPECT_FALSE(registry.make({"prefer_near", {{"x", "1"}}}, &stage, &why));
  EXPECT_NE(why.find("stage 'prefer_near': takes no options, got 'x'"), std::string::npos) << why;
  // The user stage's own validation runs.
  EXPECT_FALSE(registry.make({"min_height", {{"min_height_m", "inf"}}}, &stage, &why));
  EXPECT_NE(why.find("min_height_m must be finite"), std::string::npos) << why;
}

TEST(StageRegistry, ErrorsNameTheStageAndField) {
  const StageRegistry<double> registry = builtin_stage_registry<double>();
  AnyStage<double> stage;
  std::string why;
  EXPECT_FALSE(registry.make({"orientaton", {}}, &stage, &why));
  EXPECT_NE(why.find("unknown stage 'orientaton' (known: curvature, grasp_frame, min_torque, object_update, "
                     "orientation, reachability, validation)"),
            std::string::npos)
      << why;
  EXPECT_FALSE(registry.make({"orientation", {{"max_z_angle", "30"}}}, &stage, &why));
  EXPECT_NE(why.find("stage 'orientation': unknown option 'max_z_angle' (known: max_z_angle_deg, max_y_angle_deg, "
                     "centre_direction, max_ring_offset, max_ring_offset_sigmas)"),
            std::string::npos)
      << why;
  EXPECT_FALSE(registry.make({"orientation", {{"max_z_angle_deg", "30x"}}}, &stage, &why));
  EXPECT_NE(why.find("max_z_angle_deg = '30x', expected a number"), std::string::npos) << why;
  EXPECT_FALSE(registry.make({"orientation", {{"max_z_angle_deg", "400"}}}, &stage, &why));
  EXPECT_NE(why.find("stage 'orientation': OrientationStageOptions.max_z_angle_deg = 400"), std::string::npos) << why;
  EXPECT_FALSE(registry.make({"orientation", {{"centre_direction", "sideways"}}}, &stage, &why));
  EXPECT_NE(why.find("centre_direction = 'sideways', expected one of in_plane, direct"), std::string::npos) << why;
  EXPECT_FALSE(registry.make({"reachability", {{"intermediate_poses", "2.5"}}}, &stage, &why));
  EXPECT_NE(why.find("expected an integer"), std::string::npos) << why;
  EXPECT_FALSE(registry.make({"curvature", {{"require_convex", "yes"}}}, &stage, &why));
  EXPECT_NE(why.find("expected true or false"), std::string::npos) << why;
  RuntimePipeline<double> p;
  p.add(ValidationStage{});
  EXPECT_FALSE(build_pipeline(registry, {{"validation", {}}, {"nope", {}}}, &p, &why));
  EXPECT_EQ(p.size(), 1u);  // unchanged on failure
}

TEST(StageRegistry, ParsesSpecs) {
  StageSpec spec;
  std::string why;
  ASSERT_TRUE(parse_stage_spec("curvature", &spec, &why));
  EXPECT_EQ(spec.name, "curvature");
  EXPECT_TRUE(spec.parameters.empty());
  ASSERT_TRUE(parse_stage_spec("orientation:max_z_angle_deg=30,centre_direction=direct", &spec, &why));
  ASSERT_EQ(spec.parameters.size(), 2u);
  EXPECT_EQ(spec.parameters[1], std::make_pair(std::string("centre_direction"), std::string("direct")));
  EXPECT_FALSE(parse_stage_spec(":x=1", &spec, &why));
  EXPECT_NE(why.find("no stage name"), std::string::npos);
  EXPECT_FALSE(parse_stage_spec("orientation:max_z_angle_deg", &spec, &why));
  EXPECT_NE(why.find("expected key=value, got 'max_z_angle_deg'"), std::string::npos);
  EXPECT_FALSE(parse_stage_spec("orientation:", &spec, &why));
}

TEST(OptionFields, ListAndAssignRoundTrip) {
  MinTorqueStageOptions o;
  o.score = TorqueScore::kTangentialForce;
  o.part = JacobianPart::kFull;
  o.min_inverse_condition = 0.123456789012345;
  o.guard_turned = false;
  const StageParameters listed = list_fields(o);
  ASSERT_EQ(listed.size(), 4u);
  EXPECT_EQ(listed[0].second, "tangential_force");
  EXPECT_EQ(listed[1].second, "full");
  MinTorqueStageOptions back;
  std::string why;
  ASSERT_TRUE(assign_fields(back, listed, &why)) << why;
  EXPECT_EQ(back.score, o.score);
  EXPECT_EQ(back.part, o.part);
  EXPECT_EQ(back.min_inverse_condition, o.min_inverse_condition);  // %.17g round-trips exactly
  EXPECT_EQ(back.guard_turned, o.guard_turned);
}

TEST(AnyStage, CopiesAreIndependent) {
  AnyStage<double> a = OrientationStage{};
  AnyStage<double> b = a;
  b.target<OrientationStage>()->options.max_z_angle_deg = 5.0;
  EXPECT_DOUBLE_EQ(a.target<OrientationStage>()->options.max_z_angle_deg, 25.0);
  AnyStage<double> empty;
  EXPECT_TRUE(empty.empty());
  a = empty;
  EXPECT_TRUE(a.empty());
}

TEST(Pipeline, FloatCandidatesGiveTheDoubleVerdicts) {
  RefineContext<double> ctx;
  ctx.object = testing::front_valve();
  CandidateSet<double> set;
  for (int k = 0; k < 12; ++k) {
    Patchd p = ring_patch(ctx.object, k * 0.5, k % 3 == 0 ? -30.0 : -1.0, -50.0);
    if (k % 4 == 1) p = p.flipped();
    set.candidates.push_back(candidate(p, k));
  }
  CandidateSet<float> setf;
  for (const Candidate<double>& c : set.candidates) {
    Candidate<float> f;
    f.seed = c.seed;
    f.patch = c.patch.cast<float>();
    f.fit.status = c.fit.status;
    f.validation.verdict = c.validation.verdict;
    f.validation.residual = float(c.validation.residual);
    f.validation.coverage = float(c.validation.coverage);
    f.validation.points = c.validation.points;
    setf.candidates.push_back(f);
  }
  RefineContext<float> ctxf;
  ctxf.object = ctx.object.cast<float>();
  Pipeline<ValidationStage, GraspFrameStage, OrientationStage, CurvatureStage, ObjectUpdateStage> p;
  ASSERT_TRUE(p.run(set, ctx).ok());
  ASSERT_TRUE(p.run(setf, ctxf).ok());
  for (std::size_t i = 0; i < set.candidates.size(); ++i) {
    EXPECT_EQ(set.candidates[i].reason, setf.candidates[i].reason) << i;
    EXPECT_LT((set.candidates[i].patch.normal() - setf.candidates[i].patch.normal().cast<double>()).norm(), 1e-6);
  }
  ASSERT_TRUE(setf.updated_object.has_value());
  EXPECT_NEAR(double(*setf.updated_object->radius), *set.updated_object->radius, 1e-6);
}

TEST(PatchStatus, EveryDropReasonMapsToItsFamily) {
  using S = PatchStatus;
  const std::pair<DropReason, S> family[] = {
      {DropReason::kNone, S::kAccepted},
      {DropReason::kFitFailed, S::kRejectedFit},
      {DropReason::kNotValidated, S::kRejectedFit},
      {DropReason::kResidualTooLarge, S::kRejectedFit},
      {DropReason::kCoverageTooLow, S::kRejectedFit},
      {DropReason::kNoCentreDirection, S::kRejectedOrientation},
      {DropReason::kNormalAngle, S::kRejectedOrientation},
      {DropReason::kCentreAngle, S::kRejectedOrientation},
      {DropReason::kOffRing, S::kRejectedOrientation},
      {DropReason::kCurvatureTooHigh, S::kRejectedCurvature},
      {DropReason::kNotConvex, S::kRejectedCurvature},
      {DropReason::kGraspUnreachable, S::kUnreachable},
      {DropReason::kTurnUnreachable, S::kUnreachable},
      {DropReason::kNoJointSolution, S::kUnreachable},
      {DropReason::kNearSingular, S::kUnreachable},
      {DropReason::kNotSelected, S::kAccepted},
      {DropReason::kCustom, S::kRejectedFit},  // its stage is unknown
  };
  static_assert(std::size(family) == kDropReasonCount, "a DropReason without a family");
  for (const auto& [reason, status] : family) {
    EXPECT_EQ(patch_status(reason), status) << to_string(reason);
    EXPECT_EQ(patch_status(reason, true), S::kSelected) << to_string(reason);
  }
  EXPECT_STREQ(to_string(S::kRejectedCurvature), "rejected_curvature");
}

}  // namespace
}  // namespace cpatch
