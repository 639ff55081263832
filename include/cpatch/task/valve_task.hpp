#pragma once
/// \file
/// The valve-turning task end to end on one organized frame (the paper's
/// Stages II-IV): Method I finds the valve rings, seeds are spread over each
/// ring by Eq. 2, a hand-sized patch is fitted and validated at each seed
/// (batch localization), and the refinement pipeline (ValveGraspPipeline,
/// Steps 8-14) turns them into one grasp per valve for the given arm.
///
/// `baseline = true` runs the paper's baseline instead: no patches; hand
/// poses on the detected circle itself, z along the detected normal, y
/// toward the detected centre, palm on the ring's centre circle, then the
/// same reachability and minimum-torque stages pick one. Its accuracy is
/// the detection's.
///
/// \code
///   ValveTaskOptions o;                       // defaults: the paper's settings
///   o.hand_half_size_m = 0.04;
///   ValveTask task(make_coman_like_upper_body(T_sensor_base), o);
///   ValveTaskResult r;
///   task.run(cloud, intrinsics, &r);          // keep `task`: its buffers stay warm
///   for (const ValveTaskValve& v : r.valves) if (v.grasp.found()) use(v.grasp.T_sensor_hand);
/// \endcode
///
/// The stages are the refine module's; the task only chains them, picks the
/// seeds, sets the patch radius and turn angle into the stage options and
/// times every step. Thread safety: one ValveTask per calling thread.
///
/// ValveTask::run is compiled once in cpatch::task (src/task/), so that a
/// program using the task does not instantiate the whole pipeline itself.

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "cpatch/cloud/neighbourhood.hpp"
#include "cpatch/cloud/organized_cloud.hpp"
#include "cpatch/detect/cluster_models.hpp"
#include "cpatch/refine/batch_localization.hpp"
#include "cpatch/refine/grasp_affordance.hpp"
#include "cpatch/refine/valve_pipeline.hpp"
#include "cpatch/robot/chain.hpp"
#include "cpatch/refine/patch_status.hpp"
#include "cpatch/task/stage_timing.hpp"

namespace cpatch {

enum class SeedPlacement : int {
  /// The ring split into n_s equal sectors about the detected axis; in each,
  /// the ring inlier nearest the sector's middle angle (even coverage,
  /// deterministic).
  kSectors = 0,
  /// n_s ring inliers uniformly at random (the paper's wording), from `seed`.
  kUniform = 1,
};

/// ValveGraspPipeline with the valve task's settings: the palm goes on the
/// front of the detected ring's tube at each patch's angle around the axis
/// (GraspOrigin::kRingFront), and Step 14 measures the radius at the tube's
/// axis under the chosen patch (RadiusDistance::kTubeAxis). On the plant-wall
/// experiment the ring front gave 38/50 standard and 38/50 strict grasps,
/// the tube under the patch (kTubeFront) 36 and 36, the patch centre 37 and
/// 34.
inline ValveGraspPipeline valve_task_pipeline() {
  ValveGraspPipeline p;
  p.stage<GraspFrameStage>().options.origin = GraspOrigin::kRingFront;
  p.stage<ObjectUpdateStage>().options.distance = RadiusDistance::kTubeAxis;
  return p;
}

/// Method I as the valve task runs it: rings only. The task reads only the
/// valves, and the plane, sphere and cylinder models of the other clusters
/// (ClusterModelOptions::fit_other_models) would be about a fifth of
/// Method I's time on a plant wall.
inline ClusterModelOptions valve_detection_options() {
  ClusterModelOptions o;
  o.fit_other_models = false;
  return o;
}

struct ValveTaskOptions {
  double hand_half_size_m = 0.04;  ///< r: patch (r-ball) radius and the hand's half-size [m], in (0, 0.5]
  double turn_deg = -20.0;         ///< the turn the arm must follow (Step 12) [deg], in [-360, 360]
  double seed_oversampling = 1.2;  ///< p_s of Eq. 2, in (0, 10]
  int seeds_per_ring = 0;          ///< > 0 overrides Eq. 2, in [0, 1000]
  SeedPlacement seed_placement = SeedPlacement::kSectors;
  std::uint64_t seed = 1;          ///< for kUniform
  /// Seed only where the arm can go: before any patch is fitted, the hand
  /// pose a patch in the middle of each sector would give (Steps 8 and 12,
  /// the pipeline's own GraspFrameStage and ReachabilityStage) is tested,
  /// and the n_s seeds are shared among the reachable sectors, several per
  /// sector when few are reachable. A patch the arm cannot reach is dropped
  /// by Step 12 anyway; spending the seeds where it can gives the
  /// validation (Step 9) more chances there, which counts at range, where
  /// noise fails many honest patches. When no sector or every sector is
  /// reachable the seeds are placed as without it.
  bool seed_reachable_sectors = true;
  bool baseline = false;           ///< the paper's baseline (see the file comment)
  int max_valves = 8;              ///< valves refined per frame (the most inliers first), in [1, 64]
  ClusterModelOptions detection = valve_detection_options();  ///< Method I
  BatchLocalizationOptions localization;  ///< Steps 7 and 9 (validation.neighbourhood_radius is set from r)
  /// Per-point covariances of the fit, and the noise Step 9's residual limit
  /// grows with (ValidationStageOptions::max_residual_sigmas).
  SensorModel sensor = DisparityRangeError::kinect();
  /// What the hand's z axis follows (Steps 8 and 10): the valve's detected
  /// axis, so that the hand meets the wheel face-on as a turn needs, or the
  /// sensor as in the paper (right only when the sensor looks at the valve
  /// nearly along its axis).
  Approach approach = Approach::kAlongObjectAxis;
  /// Steps 8-14. curvature.hand_half_size_m and reachability.turn_deg are
  /// overwritten from hand_half_size_m and turn_deg at every run.
  ValveGraspPipeline pipeline = valve_task_pipeline();

  bool validate(std::string* why = nullptr) const {
    auto fail = [&](const std::string& m) {
      if (why) *why = "ValveTaskOptions." + m;
      return false;
    };
    if (!(std::isfinite(hand_half_size_m) && hand_half_size_m > 0 && hand_half_size_m <= 0.5))
      return fail("hand_half_size_m = " + std::to_string(hand_half_size_m) + ", expected in (0, 0.5]");
    if (!(std::isfinite(turn_deg) && std::abs(turn_deg) <= 360))
      return fail("turn_deg = " + std::to_string(turn_deg) + ", expected in [-360, 360]");
    if (!(std::isfinite(seed_oversampling) && seed_oversampling > 0 && seed_oversampling <= 10))
      return fail("seed_oversampling = " + std::to_string(seed_oversampling) + ", expected in (0, 10]");
    if (seeds_per_ring < 0 || seeds_per_ring > 1000)
      return fail("seeds_per_ring = " + std::to_string(seeds_per_ring) + ", expected in [0, 1000]");
    const int sp = static_cast<int>(seed_placement);
    if (sp < 0 || sp > 1) return fail("seed_placement = " + std::to_string(sp) + ", expected sectors or uniform");
    const int ap = static_cast<int>(approach);
    if (ap < 0 || ap > 1) return fail("approach = " + std::to_string(ap) + ", expected viewpoint or object_axis");
    if (max_valves < 1 || max_valves > 64)
      return fail("max_valves = " + std::to_string(max_valves) + ", expected in [1, 64]");
    std::string inner;
    if (!detection.validate(&inner)) return fail("detection: " + inner);
    if (!localization.validate(&inner)) return fail("localization: " + inner);
    if (!cpatch::validate(sensor, &inner)) return fail("sensor: " + inner);
    if (!pipeline.validate(&inner)) return fail("pipeline: " + inner);
    return true;
  }
};

enum class ValveTaskStatus {
  kOk,               ///< the frame was processed (valves may be empty: see ValveTaskResult::valves)
  kInvalidOptions,   ///< ValveTaskOptions or the robot failed validation; message names the field
  kNotOrganized,     ///< the cloud is not a grid (height or width 1) or its arrays disagree
  kNoValidPoints,    ///< no finite point
  kNoIntrinsics,     ///< none given, none in the cloud and none could be estimated
  kDetectionFailed,  ///< Method I failed for another reason (message)
  kLocalizationFailed,  ///< the batch localization failed (message)
};

inline const char* to_string(ValveTaskStatus s) {
  switch (s) {
    case ValveTaskStatus::kOk: return "ok";
    case ValveTaskStatus::kInvalidOptions: return "invalid_options";
    case ValveTaskStatus::kNotOrganized: return "not_organized";
    case ValveTaskStatus::kNoValidPoints: return "no_valid_points";
    case ValveTaskStatus::kNoIntrinsics: return "no_intrinsics";
    case ValveTaskStatus::kDetectionFailed: return "detection_failed";
    case ValveTaskStatus::kLocalizationFailed: return "localization_failed";
  }
  return "unknown";
}

/// One patch (or, for the baseline, one hand pose on the detected circle).
struct ValveTaskPatch {
  int seed_index = -1;        ///< grid index of the seed pixel (-1 for baseline poses)
  bool fitted = false;        ///< false: the fit failed, `patch` is a placeholder at the seed point
  FitStatus fit_status = FitStatus::kConverged;  ///< why the fit failed when !fitted (baseline poses: kConverged)
  Patch<double> patch;        ///< in the grasp frame once GraspFrameStage ran, else as fitted
  double residual = std::numeric_limits<double>::quiet_NaN();  ///< RMS [m]; NaN when not fitted
  double coverage = std::numeric_limits<double>::quiet_NaN();  ///< [0, 1]; NaN when not fitted
  DropReason reason = DropReason::kNone;
  PatchStatus status = PatchStatus::kAccepted;
};

struct ValveTaskValve {
  ValveDetection detection;               ///< Method I's ring (centre circle, normal toward the sensor)
  std::vector<ValveTaskPatch> patches;    ///< in seed order
  std::vector<StageReport> reports;       ///< the refinement stages' reports
  GraspAffordance<double> grasp;          ///< status kFound or the reason there is none
  std::optional<double> refined_radius;   ///< Step 14's radius [m] (patches mode, grasp found)
  /// Per sector of the ring, whether the probe pose there was reachable
  /// (ValveTaskOptions::seed_reachable_sectors; empty when off or baseline).
  /// Sector k of n covers the angles [k, k + 1) x 2 pi / n about the detected
  /// normal a, measured from -u toward a x u with u = a.unitOrthogonal().
  std::vector<char> reachable_sectors;
};

struct ValveTaskResult {
  ValveTaskStatus status = ValveTaskStatus::kOk;
  std::string message;                 ///< empty when ok
  std::vector<ValveTaskValve> valves;  ///< the detected valves, most ring inliers first
  StageTimings timings;                ///< per step [ms] and "total"
  bool ok() const { return status == ValveTaskStatus::kOk; }
};

class ValveTask {
 public:
  /// `robot`: the arm whose tool frame is the hand, with T_sensor_base set.
  ValveTask(KinematicChain robot, ValveTaskOptions options);
  explicit ValveTask(KinematicChain robot);
  ~ValveTask();
  ValveTask(ValveTask&&) noexcept;
  ValveTask& operator=(ValveTask&&) noexcept;

  const ValveTaskOptions& options() const { return options_; }
  ValveTaskOptions& options() { return options_; }
  const KinematicChain& robot() const { return robot_; }
  /// Moves the arm's base (e.g. the robot walked, or the sensor moved).
  void set_T_sensor_base(const RigidTransformd& T_sensor_base) { robot_.set_T_sensor_base(T_sensor_base); }

  /// With the cloud's own intrinsics, or estimated from the grid when it has none.
  void run(const OrganizedCloud& cloud, ValveTaskResult* out);
  void run(const OrganizedCloud& cloud, const PinholeIntrinsics& intrinsics, ValveTaskResult* out);
  ValveTaskResult run(const OrganizedCloud& cloud);

 private:
  struct Buffers;  // workspaces kept between frames (src/task/valve_task.cpp)
  void run_impl(const OrganizedCloud& cloud, const PinholeIntrinsics* K, ValveTaskResult* out);

  KinematicChain robot_;
  ValveTaskOptions options_;
  std::unique_ptr<Buffers> buffers_;
};

}  // namespace cpatch
