// Every refinement stage on hand-built candidates: what it keeps, what it
// drops and why, and its options' validation.

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "candidate_builders.hpp"
#include "cpatch/refine/pipeline.hpp"
#include "cpatch/refine/stages/curvature_stage.hpp"
#include "cpatch/refine/stages/grasp_frame_stage.hpp"
#include "cpatch/refine/stages/min_torque_stage.hpp"
#include "cpatch/refine/stages/object_update_stage.hpp"
#include "cpatch/refine/stages/orientation_stage.hpp"
#include "cpatch/refine/stages/reachability_stage.hpp"
#include "cpatch/refine/stages/validation_stage.hpp"
#include "cpatch/refine/tube_under_patch.hpp"
#include "cpatch/robot/models.hpp"

namespace cpatch {
namespace {

using testing::candidate;
using testing::front_valve;
using testing::ring_patch;
using testing::set_of;
using testing::tube_patch;

constexpr double kDeg = kPi<double> / 180.0;

RefineContext<double> valve_context(double radius = 0.12) {
  RefineContext<double> ctx;
  ctx.object = front_valve(radius);
  return ctx;
}

/// Runs one stage as a one-stage pipeline (so drops carry stage index 0
/// and a report is filled); expects the run to pass its checks.
template <typename Stage>
void run_one(const Stage& stage, CandidateSet<double>& set, const RefineContext<double>& ctx) {
  const PipelineRun run = Pipeline<Stage>{std::tuple<Stage>{stage}}.run(set, ctx);
  ASSERT_TRUE(run.ok()) << run.message;
}

template <typename Options>
std::string why_invalid(const Options& o) {
  std::string why;
  EXPECT_FALSE(o.validate(&why));
  return why;
}

/// Every point of `a` sampled over its bound lies on `b`'s surface (same
/// geometry in another frame). Tolerance 1e-12 m: exact rotations by
/// column sign changes, round-off only.
void expect_same_geometry(const Patchd& a, const Patchd& b) {
  for (int i = -3; i <= 3; ++i) {
    for (int j = -3; j <= 3; ++j) {
      const Vec3d p = a.point_at(0.01 * i, 0.006 * j);
      const Vec3d q = b.to_local(p);
      EXPECT_NEAR(q.z(), b.surface().height(q.x(), q.y()), 1e-12);
      EXPECT_EQ(a.bound_contains(p), b.bound_contains(p)) << i << " " << j;
    }
  }
}

// ---- validation (Step 9) ---------------------------------------------------

TEST(ValidationStage, DropsByResidualCoverageAndFitStatus) {
  const RefineContext<double> ctx = valve_context();
  CandidateSet<double> set = set_of({ring_patch(ctx.object, 0), ring_patch(ctx.object, 1), ring_patch(ctx.object, 2),
                                     ring_patch(ctx.object, 3), ring_patch(ctx.object, 4)});
  set.candidates[1].validation.residual = 0.015;
  set.candidates[2].validation.coverage = 0.5;
  set.candidates[3].fit.status = FitStatus::kTooFewPoints;
  set.candidates[4].validation.points = 0;
  set.candidates[4].validation.verdict = PatchVerdict::kNoPoints;
  run_one(ValidationStage{}, set, ctx);
  EXPECT_TRUE(set.candidates[0].kept());
  EXPECT_EQ(set.candidates[1].reason, DropReason::kResidualTooLarge);
  EXPECT_DOUBLE_EQ(set.candidates[1].drop_value, 0.015);
  EXPECT_EQ(set.candidates[2].reason, DropReason::kCoverageTooLow);
  EXPECT_DOUBLE_EQ(set.candidates[2].drop_value, 0.5);
  EXPECT_EQ(set.candidates[3].reason, DropReason::kFitFailed);
  EXPECT_EQ(set.candidates[4].reason, DropReason::kNotValidated);
  for (int i = 1; i < 5; ++i) EXPECT_EQ(set.candidates[i].dropped_by, 0);
  ASSERT_EQ(set.reports.size(), 1u);
  const StageReport& r = set.reports[0];
  EXPECT_EQ(r.name, "validation");
  EXPECT_EQ(r.considered, 5);
  EXPECT_EQ(r.kept, 1);
  EXPECT_EQ(r.dropped_for(DropReason::kResidualTooLarge), 1);
  EXPECT_EQ(r.dropped_for(DropReason::kCoverageTooLow), 1);
  EXPECT_EQ(r.dropped_for(DropReason::kFitFailed), 1);
  EXPECT_EQ(r.dropped_for(DropReason::kNotValidated), 1);
}

TEST(ValidationStage, IgnoresTheVerdictsCurvatureTest) {
  // The verdict says curvature_too_high, the numbers pass: Step 9 keeps it.
  const RefineContext<double> ctx = valve_context();
  CandidateSet<double> set = set_of({ring_patch(ctx.object, 0)});
  set.candidates[0].validation.verdict = PatchVerdict::kCurvatureTooHigh;
  run_one(ValidationStage{}, set, ctx);
  EXPECT_TRUE(set.candidates[0].kept());
}

TEST(ValidationStage, LeavesDroppedCandidatesAlone) {
  const RefineContext<double> ctx = valve_context();
  CandidateSet<double> set = set_of({ring_patch(ctx.object, 0)});
  set.candidates[0].reason = DropReason::kCustom;
  set.candidates[0].dropped_by = 7;
  set.candidates[0].validation.residual = 1.0;
  run_one(ValidationStage{}, set, ctx);
  EXPECT_EQ(set.candidates[0].reason, DropReason::kCustom);
  EXPECT_EQ(set.candidates[0].dropped_by, 7);
  EXPECT_EQ(set.reports[0].considered, 0);
}

/// valve_context() moved to `depth` metres in front of the sensor.
RefineContext<double> valve_context_at(double depth) {
  RefineContext<double> ctx = valve_context();
  ctx.object.centre.z() = depth;
  return ctx;
}

TEST(ValidationStage, ResidualLimitGrowsWithTheSensorNoise) {
  // Kinect disparity noise: ~4 mm at 1 m, ~3.6 cm at 3 m along the ray; the
  // patches face the sensor, so that is the noise along their normals.
  const DisparityRangeError kinect = DisparityRangeError::kinect();
  ASSERT_GT(2.5 * kinect.depth_sigma(3.0), 0.08);
  ASSERT_LT(2.5 * kinect.depth_sigma(1.0), 0.01);
  RefineContext<double> far = valve_context_at(3.0);
  far.sensor = kinect;
  CandidateSet<double> set = set_of({ring_patch(far.object, 0), ring_patch(far.object, 1)});
  set.candidates[0].validation.residual = 0.03;
  set.candidates[1].validation.residual = 0.1;
  CandidateSet<double> fixed = set;
  run_one(ValidationStage{}, set, far);
  EXPECT_TRUE(set.candidates[0].kept());
  EXPECT_EQ(set.candidates[1].reason, DropReason::kResidualTooLarge);

  ValidationStage off;
  off.options.max_residual_sigmas = 0;  // the fixed 1 cm limit
  run_one(off, fixed, far);
  EXPECT_EQ(fixed.candidates[0].reason, DropReason::kResidualTooLarge);

  RefineContext<double> near = valve_context_at(1.0);
  near.sensor = kinect;
  CandidateSet<double> close = set_of({ring_patch(near.object, 0)});
  close.candidates[0].validation.residual = 0.015;  // above both 1 cm and 2.5 sigma at 1 m
  run_one(ValidationStage{}, close, near);
  EXPECT_EQ(close.candidates[0].reason, DropReason::kResidualTooLarge);

  RefineContext<double> no_sensor = valve_context_at(3.0);
  CandidateSet<double> plain = set_of({ring_patch(no_sensor.object, 0)});
  plain.candidates[0].validation.residual = 0.03;
  run_one(ValidationStage{}, plain, no_sensor);
  EXPECT_EQ(plain.candidates[0].reason, DropReason::kResidualTooLarge);
}

TEST(ValidationStage, OptionsNameTheField) {
  ValidationStageOptions o;
  o.max_residual = 0.0;
  EXPECT_NE(why_invalid(o).find("ValidationStageOptions.max_residual = 0"), std::string::npos);
  o = {};
  o.min_coverage = 1.5;
  EXPECT_NE(why_invalid(o).find("min_coverage"), std::string::npos);
  o.min_coverage = std::nan("");
  EXPECT_NE(why_invalid(o).find("min_coverage"), std::string::npos);
  EXPECT_TRUE(ValidationStageOptions{}.validate());
}

// ---- grasp frame (Step 8) --------------------------------------------------

TEST(GraspFrameStage, FlipsAPatchFacingAwayAndKeepsItsGeometry) {
  const RefineContext<double> ctx = valve_context();
  const Patchd grasp = ring_patch(ctx.object, 0.3, -4.0, -50.0);
  const Patchd away = grasp.flipped();  // z away from the sensor, curvatures +4, +50
  ASSERT_LT(away.normal().dot(ctx.viewpoint - away.center()), 0.0);
  CandidateSet<double> set = set_of({away});
  run_one(GraspFrameStage{}, set, ctx);
  const Candidate<double>& c = set.candidates[0];
  ASSERT_TRUE(c.kept());
  EXPECT_GT(c.patch.normal().dot(ctx.viewpoint - c.patch.center()), 0.0);
  EXPECT_GT(c.patch.pose().rotation.col(1).dot(ctx.object.centre - c.patch.center()), 0.0);
  EXPECT_DOUBLE_EQ(c.patch.surface().kx(), -4.0);  // signs flipped back
  EXPECT_DOUBLE_EQ(c.patch.surface().ky(), -50.0);
  EXPECT_LE(std::abs(c.patch.surface().kx()), std::abs(c.patch.surface().ky()));
  expect_same_geometry(away, c.patch);
  EXPECT_TRUE(c.T_sensor_hand.rotation.isApprox(c.patch.pose().rotation, 0.0));
}

TEST(GraspFrameStage, HalfTurnsAPatchWhoseYPointsAway) {
  const RefineContext<double> ctx = valve_context();
  const Patchd toward = ring_patch(ctx.object, 2.0, -3.0, -40.0);
  const Patchd away(toward.surface(), toward.bound(),
                    {toward.pose().rotation * Vec3d(-1, -1, 1).asDiagonal(), toward.center()});
  CandidateSet<double> set = set_of({away});
  run_one(GraspFrameStage{}, set, ctx);
  const Candidate<double>& c = set.candidates[0];
  // Exactly the frame of `toward`: the half turn is a sign change of two columns.
  EXPECT_TRUE(c.patch.pose().rotation.isApprox(toward.pose().rotation, 1e-15));
  EXPECT_EQ(c.patch.surface(), toward.surface());
  expect_same_geometry(away, c.patch);
}

TEST(GraspFrameStage, HalfTurnOfAQuadBoundKeepsTheRegion) {
  const RefineContext<double> ctx = valve_context();
  const Patchd toward = ring_patch(ctx.object, 1.0, 0.0, 0.0);
  const Patchd away(Surface<double>::plane(), Bound<double>::convex_quad(0.03, 0.01, 0.02, 0.015, 1.2),
                    {toward.pose().rotation * Vec3d(-1, -1, 1).asDiagonal(), toward.center()});
  CandidateSet<double> set = set_of({away});
  run_one(GraspFrameStage{}, set, ctx);
  expect_same_geometry(away, set.candidates[0].patch);
}

TEST(GraspFrameStage, AlignsSymmetricPatchesExactly) {
  const RefineContext<double> ctx = valve_context();
  const Patchd ring = ring_patch(ctx.object, 0.7);
  // A circular paraboloid with a circle bound, spun 70 degrees about its normal.
  const Mat3d R = ring.pose().rotation * Eigen::AngleAxisd(70 * kDeg, Vec3d::UnitZ()).toRotationMatrix();
  const Patchd sym(Surface<double>::circular_paraboloid(-20.0), Bound<double>::circle(0.03), {R, ring.center()});
  CandidateSet<double> set = set_of({sym, sym});
  GraspFrameStage aligned, not_aligned;
  not_aligned.options.align_symmetric = false;
  CandidateSet<double> set2 = set;
  run_one(aligned, set, ctx);
  run_one(not_aligned, set2, ctx);
  const Vec3d d = vector_to_centre(ctx.object, ring.center(), CentreDirection::kInPlane).normalized();
  // Tolerance: the frame is built from d itself; round-off only.
  EXPECT_LT(angle_between<double>(set.candidates[0].patch.pose().rotation.col(1), d), 1e-12);
  EXPECT_NEAR(angle_between<double>(set2.candidates[0].patch.pose().rotation.col(1), d), 70 * kDeg, 1e-9);
}

TEST(GraspFrameStage, KeepsTheTightDirectionOnYEvenWhenItRunsAroundTheRing) {
  // A spoke-like patch: its tight curvature runs around the ring (y
  // tangential). No quarter turn: y stays the tight direction, 90 degrees
  // from the centre, and Step 10 drops it.
  const RefineContext<double> ctx = valve_context();
  const Patchd ring = ring_patch(ctx.object, 0.0, -2.0, -60.0);
  const Mat3d R = ring.pose().rotation * Eigen::AngleAxisd(90 * kDeg, Vec3d::UnitZ()).toRotationMatrix();
  CandidateSet<double> set = set_of({Patchd(ring.surface(), ring.bound(), {R, ring.center()})});
  ASSERT_TRUE((Pipeline<GraspFrameStage, OrientationStage>{}.run(set, ctx).ok()));
  const Candidate<double>& c = set.candidates[0];
  EXPECT_DOUBLE_EQ(c.patch.surface().kx(), -2.0);
  EXPECT_DOUBLE_EQ(c.patch.surface().ky(), -60.0);
  EXPECT_EQ(c.reason, DropReason::kCentreAngle);
  EXPECT_NEAR(c.drop_value, 90.0, 1e-9);
  EXPECT_EQ(c.dropped_by, 1);
}

TEST(GraspFrameStage, DropsAPatchOnTheAxis) {
  const RefineContext<double> ctx = valve_context();
  const Patchd hub(Surface<double>::plane(), Bound<double>::ellipse(0.02, 0.01),
                   {testing::frame_zy(*ctx.object.axis, Vec3d::UnitX()), ctx.object.centre + 0.03 * *ctx.object.axis});
  CandidateSet<double> set = set_of({hub});
  run_one(GraspFrameStage{}, set, ctx);
  EXPECT_EQ(set.candidates[0].reason, DropReason::kNoCentreDirection);
}

TEST(GraspFrameStage, AlongTheObjectAxisTheHandFacesTheValve) {
  RefineContext<double> ctx = valve_context();
  ctx.approach = Approach::kAlongObjectAxis;
  const Patchd p = tube_patch(ctx.object, 0.7, 40 * kDeg);  // normal 40 degrees off the axis
  CandidateSet<double> set = set_of({p});
  run_one(GraspFrameStage{}, set, ctx);
  const Candidate<double>& c = set.candidates[0];
  ASSERT_TRUE(c.kept()) << to_string(c.reason);
  expect_same_geometry(p, c.patch);
  EXPECT_NEAR(angle_between<double>(c.patch.normal(), p.normal()), 0.0, 1e-12);  // the patch itself is unchanged
  const Mat3d& R = c.T_sensor_grasp.rotation;
  EXPECT_LT((R.col(2) - *ctx.object.axis).norm(), 1e-12);
  const Vec3d to_centre = vector_to_centre(ctx.object, p.center(), CentreDirection::kInPlane).normalized();
  EXPECT_LT((R.col(1) - to_centre).norm(), 1e-12);
  EXPECT_LT((R.transpose() * R - Mat3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  EXPECT_LT((c.T_sensor_grasp.translation - p.center()).norm(), 1e-15);
  EXPECT_LT((c.T_sensor_hand.translation - p.center()).norm(), 1e-15);
}

TEST(GraspFrameStage, OriginOnTheTubeFrontFromThePatchOrTheRing) {
  // A patch 40 degrees around a 2 cm tube, on a ring 4 mm wider than the
  // model says: the tube's front line from the patch is 4 mm outside the
  // model's; the patch centre is neither.
  RefineContext<double> ctx = valve_context(0.12);
  ctx.approach = Approach::kAlongObjectAxis;
  const Vec3d a = *ctx.object.axis;
  const double theta = 0.7;
  const Vec3d radial = std::cos(theta) * a.unitOrthogonal() + std::sin(theta) * a.cross(a.unitOrthogonal());
  ObjectModel<double> wider = ctx.object;
  wider.radius = 0.124;
  const Patchd p = tube_patch(wider, theta, 40 * kDeg, 0.02);
  const Vec3d patch_front = ctx.object.centre + 0.124 * radial + 0.02 * a;
  const Vec3d model_front = ctx.object.centre + 0.12 * radial + 0.02 * a;
  auto origin = [&](GraspOrigin o, const RefineContext<double>& c) {
    GraspFrameStage stage;
    stage.options.origin = o;
    CandidateSet<double> set = set_of({p});
    run_one(stage, set, c);
    EXPECT_TRUE(set.candidates[0].kept());
    EXPECT_LT((set.candidates[0].T_sensor_hand.translation - set.candidates[0].T_sensor_grasp.translation).norm(), 1e-15);
    return set.candidates[0].T_sensor_grasp.translation;
  };
  EXPECT_LT((origin(GraspOrigin::kPatchCentre, ctx) - p.center()).norm(), 1e-15);
  EXPECT_LT((origin(GraspOrigin::kTubeFront, ctx) - patch_front).norm(), 1e-12);
  // Without the tube radius the ring model is incomplete: the patch's line.
  EXPECT_LT((origin(GraspOrigin::kRingFront, ctx) - patch_front).norm(), 1e-12);
  RefineContext<double> ring = ctx;
  ring.object.tube_radius = 0.02;
  EXPECT_LT((origin(GraspOrigin::kTubeFront, ring) - patch_front).norm(), 1e-12);
  EXPECT_LT((origin(GraspOrigin::kRingFront, ring) - model_front).norm(), 1e-12);
}

TEST(TubeUnderPatch, FromTheObjectsTubeRadiusOrThePatchsCurvature) {
  ObjectModel<double> object = testing::front_valve(0.12);
  const Patchd curved = tube_patch(object, 0.4, 30 * kDeg, 0.02);
  const Patchd flat = ring_patch(object, 0.4, 0.0, 0.0, 0.02);  // a plane on the front line
  const Vec3d a = *object.axis;
  const Vec3d radial = std::cos(0.4) * a.unitOrthogonal() + std::sin(0.4) * a.cross(a.unitOrthogonal());
  const Vec3d on_circle = object.centre + 0.12 * radial;
  auto t = tube_under_patch(curved, object);
  ASSERT_TRUE(t.has_value());
  EXPECT_LT((t->centre - on_circle).norm(), 1e-12);
  EXPECT_NEAR(t->radius, 0.02, 1e-12);
  EXPECT_FALSE(tube_under_patch(flat, object).has_value());
  object.tube_radius = 0.02;  // e.g. Method I's torus fit: a flat patch now has a tube
  t = tube_under_patch(flat, object);
  ASSERT_TRUE(t.has_value());
  EXPECT_LT((t->centre - on_circle).norm(), 1e-12);
  object.tube_radius = 0.015;  // the object's radius wins over the patch's curvature
  EXPECT_NEAR(tube_under_patch(curved, object)->radius, 0.015, 1e-15);
}

TEST(GraspFrameStage, FromTheViewpointTheGraspFrameIsThePatch) {
  const RefineContext<double> ctx = valve_context();
  CandidateSet<double> set = set_of({tube_patch(ctx.object, 0.7, 40 * kDeg)});
  run_one(GraspFrameStage{}, set, ctx);
  const Candidate<double>& c = set.candidates[0];
  ASSERT_TRUE(c.kept());
  EXPECT_LT((c.T_sensor_grasp.rotation - c.patch.pose().rotation).norm(), 1e-15);
  EXPECT_LT((c.T_sensor_grasp.translation - c.patch.center()).norm(), 1e-15);
}

TEST(GraspFrameStage, OptionsNameTheField) {
  GraspFrameStageOptions o;
  o.centre_direction = static_cast<CentreDirection>(5);
  EXPECT_NE(why_invalid(o).find("GraspFrameStageOptions.centre_direction"), std::string::npos);
  o = {};
  o.origin = static_cast<GraspOrigin>(3);
  EXPECT_NE(why_invalid(o).find("GraspFrameStageOptions.origin = 3, expected patch_centre, tube_front or ring_front"),
            std::string::npos);
}

// ---- orientation (Step 10) -------------------------------------------------

/// A ring patch whose z is the ray to the sensor turned by `tilt_deg` about its x axis.
Patchd tilted_patch(const ObjectModel<double>& object, double tilt_deg) {
  const Patchd ring = ring_patch(object, 1.0);
  const Vec3d d = vector_to_centre(object, ring.center(), CentreDirection::kInPlane);
  const Mat3d R = testing::frame_zy(-ring.center(), d) * Eigen::AngleAxisd(tilt_deg * kDeg, Vec3d::UnitX()).toRotationMatrix();
  return Patchd(ring.surface(), ring.bound(), {R, ring.center()});
}

/// A ring patch (z along the axis, y in-plane toward the centre) spun by `spin_deg` about z.
Patchd spun_patch(const ObjectModel<double>& object, double spin_deg) {
  const Patchd ring = ring_patch(object, 1.0);
  const Mat3d R = ring.pose().rotation * Eigen::AngleAxisd(spin_deg * kDeg, Vec3d::UnitZ()).toRotationMatrix();
  return Patchd(ring.surface(), ring.bound(), {R, ring.center()});
}

TEST(OrientationStage, DropsByTheAngleToTheSensorRay) {
  const RefineContext<double> ctx = valve_context();
  CandidateSet<double> set = set_of({tilted_patch(ctx.object, 10), tilted_patch(ctx.object, 30)});
  OrientationStage stage;
  stage.options.max_y_angle_deg = 180;  // isolate the z test
  run_one(stage, set, ctx);
  EXPECT_TRUE(set.candidates[0].kept());
  EXPECT_EQ(set.candidates[1].reason, DropReason::kNormalAngle);
  EXPECT_NEAR(set.candidates[1].drop_value, 30.0, 1e-9);  // the tilt about x is the whole angle
}

TEST(OrientationStage, DropsByTheAngleToTheCentre) {
  const RefineContext<double> ctx = valve_context();
  CandidateSet<double> set = set_of({spun_patch(ctx.object, 20), spun_patch(ctx.object, -24.9),
                                     spun_patch(ctx.object, 26), spun_patch(ctx.object, 180)});
  run_one(OrientationStage{}, set, ctx);
  EXPECT_TRUE(set.candidates[0].kept());
  EXPECT_TRUE(set.candidates[1].kept());
  EXPECT_EQ(set.candidates[2].reason, DropReason::kCentreAngle);
  EXPECT_NEAR(set.candidates[2].drop_value, 26.0, 1e-9);  // y and the direction both lie in the ring plane
  EXPECT_EQ(set.candidates[3].reason, DropReason::kCentreAngle);
  EXPECT_NEAR(set.candidates[3].drop_value, 180.0, 1e-9);
}

TEST(OrientationStage, InPlaneAndDirectCentreDirections) {
  // y exactly in-plane toward the centre, the patch 2 cm in front of the
  // ring plane at R = 12 cm: the direct vector is atan(2/12) = 9.46 deg off.
  const RefineContext<double> ctx = valve_context();
  const Patchd p = ring_patch(ctx.object, 0.5, 0.0, -50.0, 0.02);
  OrientationStage in_plane, direct;
  in_plane.options.max_y_angle_deg = direct.options.max_y_angle_deg = 5.0;
  in_plane.options.max_z_angle_deg = direct.options.max_z_angle_deg = 90.0;
  direct.options.centre_direction = CentreDirection::kDirect;
  CandidateSet<double> a = set_of({p}), b = set_of({p});
  run_one(in_plane, a, ctx);
  run_one(direct, b, ctx);
  EXPECT_TRUE(a.candidates[0].kept());
  EXPECT_EQ(b.candidates[0].reason, DropReason::kCentreAngle);
  EXPECT_NEAR(b.candidates[0].drop_value, std::atan2(0.02, 0.12) / kDeg, 1e-9);
}

TEST(OrientationStage, AlongTheObjectAxisThePatchMustRunAlongTheRing) {
  // The sensor sees this valve 60 degrees off its axis. Anywhere around the
  // tube a torus patch lies in the ring's cross-section and is kept; from
  // the viewpoint (the paper's test) the front-line patch is 60 degrees off.
  RefineContext<double> ctx = valve_context();
  ctx.viewpoint = ctx.object.centre + 1.0 * Vec3d(std::sin(60 * kDeg), 0.0, -std::cos(60 * kDeg));
  ctx.approach = Approach::kAlongObjectAxis;
  const Vec3d a = *ctx.object.axis;
  const double theta = 0.3;
  const Vec3d radial = std::cos(theta) * a.unitOrthogonal() + std::sin(theta) * a.cross(a.unitOrthogonal());
  const Vec3d tangent = a.cross(radial);
  // Twisted 30 degrees about the tube's radial direction: its normal leaves the cross-section.
  const Patchd front = tube_patch(ctx.object, theta, 0.0);
  const Mat3d twist = Eigen::AngleAxisd(30 * kDeg, radial).toRotationMatrix();
  const Patchd twisted(front.surface(), front.bound(),
                       {twist * front.pose().rotation, front.center()});
  // On a spoke: flat along the spoke (radial), bending around it (tangent).
  const Patchd spoke(Surface<double>::paraboloid(0.0, -80.0), Bound<double>::ellipse(0.03, 0.01),
                     {testing::frame_zy(a, tangent), Vec3d(ctx.object.centre + 0.06 * radial + 0.01 * a)});
  // A tube 3 cm inside the ring (1.5 tube radii off it).
  const Patchd inside(front.surface(), front.bound(), {front.pose().rotation, Vec3d(front.center() - 0.03 * radial)});
  CandidateSet<double> set = set_of({front, tube_patch(ctx.object, theta, 50 * kDeg),
                                     tube_patch(ctx.object, theta, -60 * kDeg), twisted, spoke, inside});
  run_one(GraspFrameStage{}, set, ctx);
  run_one(OrientationStage{}, set, ctx);
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(set.candidates[k].kept()) << k << " " << to_string(set.candidates[k].reason);
  EXPECT_EQ(set.candidates[3].reason, DropReason::kNormalAngle);
  EXPECT_NEAR(set.candidates[3].drop_value, 30.0, 1e-9);
  EXPECT_EQ(set.candidates[4].reason, DropReason::kCentreAngle);
  EXPECT_NEAR(set.candidates[4].drop_value, 90.0, 1e-6);
  EXPECT_EQ(set.candidates[5].reason, DropReason::kOffRing);
  EXPECT_NEAR(set.candidates[5].drop_value, 1.5, 1e-9);

  // A flat patch has no tighter direction: its y is not judged, its tube is
  // (with the object's tube radius): on the ring it is kept, on the spoke not.
  RefineContext<double> ring = ctx;
  ring.object.tube_radius = 0.02;
  auto flat = [](const Patchd& p) { return Patchd(Surface<double>::plane(), p.bound(), p.pose()); };
  CandidateSet<double> flats = set_of({flat(spoke), flat(front)});
  run_one(GraspFrameStage{}, flats, ring);
  run_one(OrientationStage{}, flats, ring);
  EXPECT_EQ(flats.candidates[0].reason, DropReason::kOffRing);
  EXPECT_TRUE(flats.candidates[1].kept()) << to_string(flats.candidates[1].reason);

  RefineContext<double> paper = ctx;
  paper.approach = Approach::kFromViewpoint;
  CandidateSet<double> seen = set_of({front});
  run_one(GraspFrameStage{}, seen, paper);
  run_one(OrientationStage{}, seen, paper);
  EXPECT_EQ(seen.candidates[0].reason, DropReason::kNormalAngle);
}

TEST(OrientationStage, RingTestAllowsForTheSensorNoise) {
  // A tube 3 cm inside a ring (tube radius 2 cm): 1.5 tube radii off. The
  // limit is 1 tube radius plus 1 sigma of depth noise: 1.2 at 1 m (kept
  // out), 2.8 at 3 m (let in: a far patch's depth is that uncertain).
  const DisparityRangeError kinect = DisparityRangeError::kinect();
  for (const double depth : {1.0, 3.0}) {
    RefineContext<double> ctx = valve_context_at(depth);
    ctx.approach = Approach::kAlongObjectAxis;
    ctx.sensor = kinect;
    const Vec3d a = *ctx.object.axis;
    const Vec3d radial = a.unitOrthogonal();
    const Patchd front = tube_patch(ctx.object, 0.0, 0.0);
    CandidateSet<double> set = set_of({Patchd(front.surface(), front.bound(),
                                              {front.pose().rotation, Vec3d(front.center() - 0.03 * radial)})});
    run_one(OrientationStage{}, set, ctx);
    const double limit = 1.0 + kinect.depth_sigma(depth - 0.02) / 0.02;
    if (limit < 1.5) {
      EXPECT_EQ(set.candidates[0].reason, DropReason::kOffRing) << depth;
    } else {
      EXPECT_TRUE(set.candidates[0].kept()) << depth << " " << to_string(set.candidates[0].reason);
    }
    EXPECT_EQ(depth < 2.0, limit < 1.5);
  }
}

TEST(OrientationStage, OptionsNameTheField) {
  OrientationStageOptions o;
  o.max_z_angle_deg = 200;
  EXPECT_NE(why_invalid(o).find("OrientationStageOptions.max_z_angle_deg = 200"), std::string::npos);
  o = {};
  o.max_y_angle_deg = std::nan("");
  EXPECT_NE(why_invalid(o).find("max_y_angle_deg"), std::string::npos);
  o = {};
  o.centre_direction = static_cast<CentreDirection>(-1);
  EXPECT_NE(why_invalid(o).find("centre_direction"), std::string::npos);
  o = {};
  o.max_ring_offset = -0.5;
  EXPECT_NE(why_invalid(o).find("OrientationStageOptions.max_ring_offset = -0.5, expected in [0, 100]"),
            std::string::npos);
}

// ---- curvature (Step 11) ---------------------------------------------------

TEST(CurvatureStage, DropsWhenTheGentlerCurvatureReachesTheHands) {
  const RefineContext<double> ctx = valve_context();
  // r = 0.05 m: limit 1/r = 20 1/m, on |kx| with either sign; "at least" drops 20 itself.
  CandidateSet<double> set =
      set_of({ring_patch(ctx.object, 0, 0.0, -50), ring_patch(ctx.object, 1, -19.99, -50),
              ring_patch(ctx.object, 2, -20.0, -50), ring_patch(ctx.object, 3, 30.0, -50),
              ring_patch(ctx.object, 4, 25.0, 40.0)});
  CurvatureStage stage;
  stage.options.hand_half_size_m = 0.05;
  run_one(stage, set, ctx);
  EXPECT_TRUE(set.candidates[0].kept());
  EXPECT_TRUE(set.candidates[1].kept());
  EXPECT_EQ(set.candidates[2].reason, DropReason::kCurvatureTooHigh);
  EXPECT_DOUBLE_EQ(set.candidates[2].drop_value, 20.0);
  EXPECT_EQ(set.candidates[3].reason, DropReason::kCurvatureTooHigh);
  EXPECT_DOUBLE_EQ(set.candidates[3].drop_value, 30.0);
  EXPECT_EQ(set.candidates[4].reason, DropReason::kCurvatureTooHigh);
}

TEST(CurvatureStage, FactorScalesTheLimit) {
  const RefineContext<double> ctx = valve_context();
  CandidateSet<double> set = set_of({ring_patch(ctx.object, 0, -25.0, -50)});
  CurvatureStage stage;
  stage.options.hand_half_size_m = 0.05;
  stage.options.curvature_factor = 1.5;  // limit 30
  run_one(stage, set, ctx);
  EXPECT_TRUE(set.candidates[0].kept());
}

TEST(CurvatureStage, RequireConvexDropsFlatAndConcavePatches) {
  const RefineContext<double> ctx = valve_context();
  CandidateSet<double> set = set_of({ring_patch(ctx.object, 0, 0.0, -40), ring_patch(ctx.object, 1, 0.0, 40),
                                     ring_patch(ctx.object, 2, 0.0, 0.0)});
  CurvatureStage stage;
  stage.options.require_convex = true;
  CandidateSet<double> plain = set;
  run_one(stage, set, ctx);
  EXPECT_TRUE(set.candidates[0].kept());
  EXPECT_EQ(set.candidates[1].reason, DropReason::kNotConvex);
  EXPECT_DOUBLE_EQ(set.candidates[1].drop_value, 40.0);
  EXPECT_EQ(set.candidates[2].reason, DropReason::kNotConvex);
  run_one(CurvatureStage{}, plain, ctx);  // off by default, as in the paper
  EXPECT_EQ(plain.kept_count(), 3);
}

TEST(CurvatureStage, OptionsNameTheField) {
  CurvatureStageOptions o;
  o.hand_half_size_m = 0.0;
  EXPECT_NE(why_invalid(o).find("CurvatureStageOptions.hand_half_size_m = 0"), std::string::npos);
  o = {};
  o.curvature_factor = -1;
  EXPECT_NE(why_invalid(o).find("curvature_factor"), std::string::npos);
}

// ---- reachability (Step 12) ------------------------------------------------

const KinematicChain& coman() {
  static const KinematicChain robot = make_coman_like_upper_body(coman_like_head_sensor_pose());
  return robot;
}

/// A context for the COMAN-like body seen from its head sensor, and a patch
/// at the hand pose of `q` on the ring of an object of radius `ring_radius`
/// (its centre along the hand's y, its axis the hand's z).
struct RobotScene {
  RefineContext<double> ctx;
  Patchd patch;
};

RobotScene scene_at(const JointVector& q, double ring_radius = 0.12) {
  RobotScene s;
  const RigidTransformd T = tool_pose(coman(), q);
  s.patch = Patchd(Surface<double>::cylindric_paraboloid(-50.0), Bound<double>::rectangle(0.03, 0.02), T);
  s.ctx.object = ObjectModel<double>::circle(T.translation + ring_radius * T.rotation.col(1), T.rotation.col(2),
                                             ring_radius);
  s.ctx.robot = &coman();
  return s;
}

/// The arm forward, the elbow bent: well inside the workspace.
JointVector reachable_q() {
  JointVector q = coman().mid_configuration();
  q[3] = -1.2;  // shoulder pitch
  q[6] = -1.0;  // elbow
  return q;
}

TEST(ReachabilityStage, KeepsAReachableGraspAndStoresTheSolutions) {
  const RobotScene s = scene_at(reachable_q());
  CandidateSet<double> set = set_of({s.patch});
  run_one(ReachabilityStage{}, set, s.ctx);
  const Candidate<double>& c = set.candidates[0];
  ASSERT_TRUE(c.kept()) << to_string(c.reason) << " " << c.drop_value;
  ASSERT_TRUE(c.has_joint_solution);
  EXPECT_TRUE(coman().within_limits(c.q_grasp));
  EXPECT_TRUE(coman().within_limits(c.q_turned));
  // IK tolerances: 1e-4 m and 1e-3 rad (2e-3 on one axis leaves room for round-off).
  const RigidTransformd grasp = tool_pose(coman(), c.q_grasp);
  EXPECT_LT((grasp.translation - s.patch.center()).norm(), 1e-4);
  const RigidTransformd turned =
      detail::turn_about(s.ctx.object.centre, *s.ctx.object.axis, -20 * kDeg) * s.patch.pose();
  const RigidTransformd reached = tool_pose(coman(), c.q_turned);
  EXPECT_LT((reached.translation - turned.translation).norm(), 1e-4);
  EXPECT_LT(angle_between<double>(reached.rotation.col(1), turned.rotation.col(1)), 2e-3);
}

TEST(ReachabilityStage, HandOffsetMovesTheIkTarget) {
  const RobotScene s = scene_at(reachable_q());
  ReachabilityStage stage;
  stage.options.T_grasp_hand = {Eigen::AngleAxisd(0.2, Vec3d::UnitZ()).toRotationMatrix(), Vec3d(0.0, -0.01, 0.02)};
  stage.options.turn_deg = 0.0;
  CandidateSet<double> set = set_of({s.patch});
  run_one(stage, set, s.ctx);
  const Candidate<double>& c = set.candidates[0];
  ASSERT_TRUE(c.kept()) << to_string(c.reason);
  const RigidTransformd expected = s.patch.pose() * stage.options.T_grasp_hand;
  EXPECT_LT((c.T_sensor_hand.translation - expected.translation).norm(), 1e-12);
  EXPECT_LT((tool_pose(coman(), c.q_grasp).translation - expected.translation).norm(), 1e-4);
}

TEST(ReachabilityStage, DropsFarGraspsAndImpossibleTurns) {
  const RobotScene s = scene_at(reachable_q(), 1.5);  // a 1.5 m wheel: a 20 degree turn moves the hand 0.52 m
  const Patchd far(s.patch.surface(), s.patch.bound(), {s.patch.pose().rotation, Vec3d(0.0, 0.0, 3.0)});
  CandidateSet<double> set = set_of({s.patch, far});
  ReachabilityStage stage;
  stage.options.intermediate_poses = 3;
  run_one(stage, set, s.ctx);
  EXPECT_EQ(set.candidates[0].reason, DropReason::kTurnUnreachable);
  // The last angle reached is a multiple of the 5 degree step, short of the full turn.
  const double reached = set.candidates[0].drop_value;
  EXPECT_NEAR(std::remainder(reached, 5.0), 0.0, 1e-12);
  EXPECT_GT(reached, -20.0);
  EXPECT_EQ(set.candidates[1].reason, DropReason::kGraspUnreachable);
  EXPECT_GT(set.candidates[1].drop_value, 1.0);  // the position error [m]
  EXPECT_FALSE(set.candidates[1].has_joint_solution);
}

TEST(ReachabilityStage, ContextNeedsARobotAndAnAxis) {
  RefineContext<double> ctx = valve_context();
  CandidateSet<double> set = set_of({ring_patch(ctx.object, 0)});
  PipelineRun run = Pipeline<ReachabilityStage>{}.run(set, ctx);
  EXPECT_EQ(run.status, PipelineStatus::kInvalidContext);
  EXPECT_NE(run.message.find("stage 'reachability': needs RefineContext.robot"), std::string::npos);
  const KinematicChain robot = make_coman_like_upper_body();
  ctx.robot = &robot;
  ctx.object.axis.reset();
  run = Pipeline<ReachabilityStage>{}.run(set, ctx);
  EXPECT_EQ(run.status, PipelineStatus::kInvalidContext);
  EXPECT_NE(run.message.find("ObjectModel.axis"), std::string::npos);
  EXPECT_TRUE(set.reports.empty());  // nothing ran
  EXPECT_TRUE(set.candidates[0].kept());
}

TEST(ReachabilityStage, OptionsNameTheField) {
  ReachabilityStageOptions o;
  o.turn_deg = std::nan("");
  EXPECT_NE(why_invalid(o).find("ReachabilityStageOptions.turn_deg"), std::string::npos);
  o = {};
  o.intermediate_poses = -1;
  EXPECT_NE(why_invalid(o).find("intermediate_poses = -1"), std::string::npos);
  o = {};
  o.T_grasp_hand.rotation(0, 0) = 2.0;
  EXPECT_NE(why_invalid(o).find("T_grasp_hand"), std::string::npos);
  o = {};
  o.ik.max_iterations = 0;
  EXPECT_NE(why_invalid(o).find("ReachabilityStageOptions.ik: IkOptions.max_iterations = 0"), std::string::npos);
}

// ---- minimum torque effort (Step 13) ---------------------------------------

/// A 3-DoF arm (yaw, pitch, pitch; links of 0.3 m): stretched along x at
/// q = 0, a singularity of its translational Jacobian.
KinematicChain three_link_arm() {
  std::vector<Joint> joints = {
      Joint::revolute("yaw", {}, Vec3d::UnitZ(), -3, 3),
      Joint::revolute("pitch1", {Mat3d::Identity(), Vec3d(0, 0, 0.1)}, Vec3d::UnitY(), -3, 3),
      Joint::revolute("pitch2", {Mat3d::Identity(), Vec3d(0.3, 0, 0)}, Vec3d::UnitY(), -3, 3),
      Joint::fixed("tool", {Mat3d::Identity(), Vec3d(0.3, 0, 0)}),
  };
  return KinematicChain("base", std::move(joints));
}

CandidateSet<double> solved_set(const KinematicChain& arm, std::initializer_list<JointVector> qs) {
  CandidateSet<double> set;
  int seed = 0;
  for (const JointVector& q : qs) {
    Candidate<double> c = candidate(Patchd(Surface<double>::plane(), Bound<double>::circle(0.02), tool_pose(arm, q)), seed++);
    c.has_joint_solution = true;
    c.q_grasp = c.q_turned = q;
    set.candidates.push_back(c);
  }
  return set;
}

JointVector q3(double a, double b, double c) {
  JointVector q(3);
  q << a, b, c;
  return q;
}

TEST(MinTorqueStage, SelectsTheLargestForceEllipsoid) {
  const KinematicChain arm = three_link_arm();
  RefineContext<double> ctx = valve_context();
  ctx.robot = &arm;
  CandidateSet<double> set = solved_set(arm, {q3(0, -0.3, 1.2), q3(0.2, -0.6, 1.6), q3(-0.1, -0.2, 0.9)});
  double best = 0.0;
  int best_seed = -1;
  for (const Candidate<double>& c : set.candidates) {
    const double v = manipulability(geometric_jacobian(arm, c.q_grasp)).force_ellipsoid_volume;
    if (v > best) best = v, best_seed = c.seed;
  }
  run_one(MinTorqueStage{}, set, ctx);
  ASSERT_EQ(set.kept_count(), 1);
  EXPECT_TRUE(set.candidates[best_seed].kept());
  EXPECT_DOUBLE_EQ(set.candidates[best_seed].score, best);
  for (const Candidate<double>& c : set.candidates) {
    if (c.seed == best_seed) continue;
    EXPECT_EQ(c.reason, DropReason::kNotSelected);
    EXPECT_LT(c.drop_value, best);
    EXPECT_DOUBLE_EQ(c.drop_value, c.manipulability.force_ellipsoid_volume);
  }
}

TEST(MinTorqueStage, GuardKeepsTheSingularPoseFromWinning) {
  const KinematicChain arm = three_link_arm();
  RefineContext<double> ctx = valve_context();
  ctx.robot = &arm;
  // Nearly stretched: a huge volume and a tiny inverse condition.
  const CandidateSet<double> base = solved_set(arm, {q3(0, -0.3, 1.2), q3(0, 0.0, 1e-4)});
  CandidateSet<double> guarded = base, unguarded = base;
  run_one(MinTorqueStage{}, guarded, ctx);
  EXPECT_EQ(guarded.candidates[1].reason, DropReason::kNearSingular);
  EXPECT_LT(guarded.candidates[1].drop_value, 0.1);
  EXPECT_TRUE(guarded.candidates[0].kept());
  MinTorqueStage off;
  off.options.min_inverse_condition = 0.0;
  run_one(off, unguarded, ctx);
  EXPECT_TRUE(unguarded.candidates[1].kept());  // Step 13 taken literally picks the singular pose
  EXPECT_GT(unguarded.candidates[1].score, 100 * guarded.candidates[0].score);
}

TEST(MinTorqueStage, GuardChecksTheTurnedConfiguration) {
  const KinematicChain arm = three_link_arm();
  RefineContext<double> ctx = valve_context();
  ctx.robot = &arm;
  CandidateSet<double> set = solved_set(arm, {q3(0, -0.3, 1.2), q3(0, -0.3, 1.0)});
  set.candidates[1].q_turned = q3(0, 0.0, 1e-4);
  CandidateSet<double> unchecked = set;
  run_one(MinTorqueStage{}, set, ctx);
  EXPECT_EQ(set.candidates[1].reason, DropReason::kNearSingular);
  MinTorqueStage grasp_only;
  grasp_only.options.guard_turned = false;
  run_one(grasp_only, unchecked, ctx);
  EXPECT_NE(unchecked.candidates[1].reason, DropReason::kNearSingular);
}

TEST(MinTorqueStage, TangentialForceScore) {
  const KinematicChain arm = three_link_arm();
  RefineContext<double> ctx = valve_context();
  ctx.robot = &arm;
  CandidateSet<double> set = solved_set(arm, {q3(0, -0.3, 1.2), q3(0.3, -0.5, 1.4)});
  MinTorqueStage stage;
  stage.options.score = TorqueScore::kTangentialForce;
  run_one(stage, set, ctx);
  for (const Candidate<double>& c : set.candidates) {
    const Vec3d t = ctx.object.axis->cross(c.T_sensor_hand.translation - ctx.object.centre).normalized();
    const double ratio = force_transmission_ratio(geometric_jacobian(arm, c.q_grasp), t);
    EXPECT_DOUBLE_EQ(c.kept() ? c.score : c.drop_value, ratio);
  }
  EXPECT_EQ(set.kept_count(), 1);
}

TEST(MinTorqueStage, NeedsJointSolutionsAndARobot) {
  const KinematicChain arm = three_link_arm();
  RefineContext<double> ctx = valve_context();
  CandidateSet<double> set = solved_set(arm, {q3(0, -0.3, 1.2)});
  EXPECT_EQ(Pipeline<MinTorqueStage>{}.run(set, ctx).status, PipelineStatus::kInvalidContext);
  ctx.robot = &arm;
  set.candidates[0].has_joint_solution = false;
  run_one(MinTorqueStage{}, set, ctx);
  EXPECT_EQ(set.candidates[0].reason, DropReason::kNoJointSolution);
}

TEST(MinTorqueStage, OptionsNameTheField) {
  MinTorqueStageOptions o;
  o.min_inverse_condition = 1.5;
  EXPECT_NE(why_invalid(o).find("MinTorqueStageOptions.min_inverse_condition = 1.5"), std::string::npos);
  o = {};
  o.part = static_cast<JacobianPart>(3);
  EXPECT_NE(why_invalid(o).find("part"), std::string::npos);
  o = {};
  o.score = static_cast<TorqueScore>(2);
  EXPECT_NE(why_invalid(o).find("score"), std::string::npos);
}

// ---- object update (Step 14) -----------------------------------------------

TEST(ObjectUpdateStage, RadiusFromTheBestCandidate) {
  const RefineContext<double> ctx = valve_context(0.15);  // a detector's (wrong) radius
  ObjectModel<double> truth = ctx.object;
  truth.radius = 0.118;
  CandidateSet<double> set = set_of({ring_patch(truth, 0.4, 0, -50, 0.02), ring_patch(truth, 2.0, 0, -50, 0.02)});
  set.candidates[0].score = 1.0;
  set.candidates[1].score = 2.0;
  set.candidates[1].patch = ring_patch(ObjectModel<double>::circle(truth.centre, *truth.axis, 0.110), 2.0, 0, -50, 0.02);
  CandidateSet<double> euclid = set;
  run_one(ObjectUpdateStage{}, set, ctx);
  ASSERT_TRUE(set.updated_object.has_value());
  EXPECT_NEAR(*set.updated_object->radius, 0.110, 1e-12);  // the in-plane distance of the best
  EXPECT_EQ(set.updated_object->centre, ctx.object.centre);
  EXPECT_EQ(set.kept_count(), 2);  // drops nothing
  ObjectUpdateStage e;
  e.options.distance = RadiusDistance::kEuclidean;
  run_one(e, euclid, ctx);
  EXPECT_NEAR(*euclid.updated_object->radius, std::hypot(0.110, 0.02), 1e-12);
}

TEST(ObjectUpdateStage, NothingKeptNothingUpdated) {
  const RefineContext<double> ctx = valve_context();
  CandidateSet<double> set = set_of({ring_patch(ctx.object, 0)});
  set.candidates[0].reason = DropReason::kCustom;
  run_one(ObjectUpdateStage{}, set, ctx);
  EXPECT_FALSE(set.updated_object.has_value());
}

TEST(ObjectUpdateStage, WithoutAnAxisTheDistanceIsEuclidean) {
  RefineContext<double> ctx = valve_context();
  const Patchd p = ring_patch(ctx.object, 1.0, 0, -50, 0.02);
  ctx.object.axis.reset();
  CandidateSet<double> set = set_of({p});
  run_one(ObjectUpdateStage{}, set, ctx);
  EXPECT_NEAR(*set.updated_object->radius, std::hypot(0.12, 0.02), 1e-12);
}

TEST(ObjectUpdateStage, TubeAxisRadiusHoldsAnywhereAroundTheTube) {
  const RefineContext<double> ctx = valve_context(0.12);
  ObjectUpdateStage tube;
  tube.options.distance = RadiusDistance::kTubeAxis;
  for (const double phi_deg : {-50.0, -20.0, 0.0, 35.0, 60.0}) {
    CandidateSet<double> set = set_of({tube_patch(ctx.object, 1.1, phi_deg * kDeg, 0.02)});
    CandidateSet<double> apex = set;
    run_one(tube, set, ctx);
    EXPECT_NEAR(*set.updated_object->radius, 0.12, 1e-12) << phi_deg;
    run_one(ObjectUpdateStage{}, apex, ctx);  // kToAxis: the apex's own distance
    EXPECT_NEAR(*apex.updated_object->radius, 0.12 + 0.02 * std::sin(phi_deg * kDeg), 1e-12) << phi_deg;
  }
  // A flat patch has no tube under it: the apex distance.
  CandidateSet<double> flat = set_of({ring_patch(ctx.object, 0.5, 0.0, 0.0, 0.02)});
  run_one(tube, flat, ctx);
  EXPECT_NEAR(*flat.updated_object->radius, 0.12, 1e-12);
  // Unless the object knows its tube radius: then a flat patch 30 degrees
  // around the tube (what a far patch looks like) gives R too.
  RefineContext<double> ring = ctx;
  ring.object.tube_radius = 0.02;
  const Patchd side = tube_patch(ctx.object, 0.5, 30 * kDeg, 0.02);
  CandidateSet<double> far = set_of({Patchd(Surface<double>::plane(), side.bound(), side.pose())});
  run_one(tube, far, ring);
  EXPECT_NEAR(*far.updated_object->radius, 0.12, 1e-12);
}

TEST(ObjectUpdateStage, OptionsNameTheField) {
  ObjectUpdateStageOptions o;
  o.distance = static_cast<RadiusDistance>(9);
  EXPECT_NE(why_invalid(o).find("ObjectUpdateStageOptions.distance = 9"), std::string::npos);
}

// ---- object model and context ----------------------------------------------

TEST(ObjectModel, ValidateNamesTheField) {
  ObjectModel<double> o = front_valve();
  EXPECT_TRUE(o.validate());
  std::string why;
  o.axis = Vec3d(0, 0, 2);
  EXPECT_FALSE(o.validate(&why));
  EXPECT_NE(why.find("ObjectModel.axis"), std::string::npos);
  o = front_valve();
  o.radius = -1.0;
  EXPECT_FALSE(o.validate(&why));
  EXPECT_NE(why.find("ObjectModel.radius"), std::string::npos);
  o = front_valve();
  o.centre.x() = std::nan("");
  EXPECT_FALSE(o.validate(&why));
  EXPECT_NE(why.find("ObjectModel.centre"), std::string::npos);
  o = ObjectModel<double>::ring(Vec3d(0, 0, 1), Vec3d(0, 0, -1), 0.12, 0.02);
  EXPECT_TRUE(o.validate());
  o.tube_radius = 0.0;
  EXPECT_FALSE(o.validate(&why));
  EXPECT_NE(why.find("ObjectModel.tube_radius = 0.000000, expected finite and > 0"), std::string::npos) << why;
}

TEST(RefineContext, ValidateChecksViewpointAndSeed) {
  RefineContext<double> ctx = valve_context();
  const KinematicChain robot = make_coman_like_upper_body();
  ctx.robot = &robot;
  std::string why;
  EXPECT_TRUE(ctx.validate(&why));
  ctx.initial_q = JointVector::Zero(3);
  EXPECT_FALSE(ctx.validate(&why));
  EXPECT_NE(why.find("initial_q has 3 entries, expected 10"), std::string::npos);
  ctx.initial_q.resize(0);
  ctx.viewpoint.y() = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(ctx.validate(&why));
  EXPECT_NE(why.find("viewpoint"), std::string::npos);
}

TEST(RefineContext, ValidateChecksApproachAndSensor) {
  RefineContext<double> ctx = valve_context();
  ctx.approach = Approach::kAlongObjectAxis;
  std::string why;
  EXPECT_TRUE(ctx.validate(&why)) << why;
  ctx.object.axis.reset();
  EXPECT_FALSE(ctx.validate(&why));
  EXPECT_NE(why.find("approach = object_axis needs ObjectModel.axis"), std::string::npos) << why;
  ctx = valve_context();
  ctx.approach = static_cast<Approach>(7);
  EXPECT_FALSE(ctx.validate(&why));
  EXPECT_NE(why.find("RefineContext.approach = 7"), std::string::npos) << why;
  ctx = valve_context();
  ConstantRangeError bad;
  bad.sigma = -1.0;
  ctx.sensor = bad;
  EXPECT_FALSE(ctx.validate(&why));
  EXPECT_NE(why.find("RefineContext.sensor: ConstantRangeError"), std::string::npos) << why;
}

}  // namespace
}  // namespace cpatch
