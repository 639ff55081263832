#pragma once
/// \file
/// Grasps on generic objects standing on a table, one per object: Method III
/// (dominant plane, objects above it), hand-sized patches at seeds on each
/// object, the refinement's validation, grasp frame, orientation and
/// curvature stages, then the patch that faces the sensor best.
///
/// The object model of each object is its centroid with the table normal
/// (toward the sensor) as its axis: GraspFrameStage then points the hand's
/// y axis toward the object's centre line, in the table plane. Orientation
/// keeps patches whose z axis is within max_z_angle_deg of the ray to the
/// sensor (no y test: a mug has no preferred side); curvature drops patches
/// that bend more tightly than the hand across its width (Step 11);
/// SensorFacingStage scores the survivors by how squarely they face the
/// sensor times their coverage, and the best is the grasp. No arm: these
/// are grasp affordances, not yet reachable poses.
///
/// \code
///   ObjectGraspTask task;                    // keep it: buffers stay warm
///   ObjectGraspResult r;
///   task.run(cloud, &r);
///   for (const ObjectGraspObject& o : r.objects) if (o.grasp.found()) use(o.grasp.T_sensor_hand);
/// \endcode

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "cpatch/cloud/neighbourhood.hpp"
#include "cpatch/cloud/organized_cloud.hpp"
#include "cpatch/detect/plane_segmentation.hpp"
#include "cpatch/refine/batch_localization.hpp"
#include "cpatch/refine/grasp_affordance.hpp"
#include "cpatch/refine/pipeline.hpp"
#include "cpatch/refine/stages/curvature_stage.hpp"
#include "cpatch/refine/stages/grasp_frame_stage.hpp"
#include "cpatch/refine/stages/orientation_stage.hpp"
#include "cpatch/refine/stages/validation_stage.hpp"
#include "cpatch/refine/patch_status.hpp"
#include "cpatch/task/stage_timing.hpp"

namespace cpatch {

/// Scores each kept candidate by cos(angle between its z axis and the ray
/// to the sensor) x its coverage, and drops all but the best (kNotSelected).
struct SensorFacingStage {
  const char* name() const { return "sensor_facing"; }

  template <typename S>
  void apply(CandidateSet<S>& set, const RefineContext<S>& context) const {
    set.for_each_kept([&](Candidate<S>& c) {
      const double a = double(angle_between<S>(c.patch.normal(), context.viewpoint - c.patch.center()));
      c.score = std::cos(a) * double(c.validation.coverage);
    });
    const Candidate<S>* best = set.best();
    set.for_each_kept([&](Candidate<S>& c) {
      if (&c != best) set.drop(c, DropReason::kNotSelected, c.score);
    });
  }
};

using ObjectGraspPipeline = Pipeline<ValidationStage, GraspFrameStage, OrientationStage, CurvatureStage, SensorFacingStage>;

struct ObjectGraspOptions {
  double hand_half_size_m = 0.03;  ///< r: patch radius and hand half-size [m], in (0, 0.5]
  int seeds_per_object = 16;       ///< uniform seeds per object, in [1, 1000]
  std::size_t min_object_points = 150;  ///< smaller objects are skipped
  int max_objects = 16;            ///< largest first, in [1, 256]
  std::uint64_t seed = 1;          ///< of the uniform seeds
  PlaneSegmentationOptions segmentation;  ///< Method III
  BatchLocalizationOptions localization;  ///< validation.neighbourhood_radius is set from r
  SensorModel sensor = DisparityRangeError::kinect();
  /// The stages; curvature.hand_half_size_m is set from hand_half_size_m at every run.
  ObjectGraspPipeline pipeline = default_pipeline();

  static ObjectGraspPipeline default_pipeline() {
    ObjectGraspPipeline p;
    p.stage<OrientationStage>().options.max_y_angle_deg = 180.0;  // any side of the object
    p.stage<OrientationStage>().options.max_z_angle_deg = 35.0;
    return p;
  }

  bool validate(std::string* why = nullptr) const {
    auto fail = [&](const std::string& m) {
      if (why) *why = "ObjectGraspOptions." + m;
      return false;
    };
    if (!(std::isfinite(hand_half_size_m) && hand_half_size_m > 0 && hand_half_size_m <= 0.5))
      return fail("hand_half_size_m = " + std::to_string(hand_half_size_m) + ", expected in (0, 0.5]");
    if (seeds_per_object < 1 || seeds_per_object > 1000)
      return fail("seeds_per_object = " + std::to_string(seeds_per_object) + ", expected in [1, 1000]");
    if (max_objects < 1 || max_objects > 256)
      return fail("max_objects = " + std::to_string(max_objects) + ", expected in [1, 256]");
    std::string inner;
    if (!segmentation.validate(&inner)) return fail("segmentation: " + inner);
    if (!localization.validate(&inner)) return fail("localization: " + inner);
    if (!cpatch::validate(sensor, &inner)) return fail("sensor: " + inner);
    if (!pipeline.validate(&inner)) return fail("pipeline: " + inner);
    return true;
  }
};

enum class ObjectGraspStatus { kOk, kInvalidOptions, kNotOrganized, kNoValidPoints, kNoIntrinsics, kNoPlane,
                               kDetectionFailed, kLocalizationFailed };

inline const char* to_string(ObjectGraspStatus s) {
  switch (s) {
    case ObjectGraspStatus::kOk: return "ok";
    case ObjectGraspStatus::kInvalidOptions: return "invalid_options";
    case ObjectGraspStatus::kNotOrganized: return "not_organized";
    case ObjectGraspStatus::kNoValidPoints: return "no_valid_points";
    case ObjectGraspStatus::kNoIntrinsics: return "no_intrinsics";
    case ObjectGraspStatus::kNoPlane: return "no_plane";
    case ObjectGraspStatus::kDetectionFailed: return "detection_failed";
    case ObjectGraspStatus::kLocalizationFailed: return "localization_failed";
  }
  return "unknown";
}

struct ObjectGraspPatch {
  int seed_index = -1;
  bool fitted = false;
  FitStatus fit_status = FitStatus::kConverged;  ///< why the fit failed when !fitted
  Patch<double> patch;
  double residual = std::numeric_limits<double>::quiet_NaN();
  double coverage = std::numeric_limits<double>::quiet_NaN();
  DropReason reason = DropReason::kNone;
  PatchStatus status = PatchStatus::kAccepted;
};

struct ObjectGraspObject {
  Vec3d centroid = Vec3d::Zero();  ///< of the object's points [m]
  std::size_t points = 0;
  std::vector<ObjectGraspPatch> patches;
  std::vector<StageReport> reports;
  GraspAffordance<double> grasp;
};

struct ObjectGraspResult {
  ObjectGraspStatus status = ObjectGraspStatus::kOk;
  std::string message;
  Plane3d plane{};                         ///< the table, normal toward the sensor
  std::vector<ObjectGraspObject> objects;  ///< largest first
  StageTimings timings;
  bool ok() const { return status == ObjectGraspStatus::kOk; }
};

class ObjectGraspTask {
 public:
  ObjectGraspTask();
  explicit ObjectGraspTask(ObjectGraspOptions options);
  ~ObjectGraspTask();
  ObjectGraspTask(ObjectGraspTask&&) noexcept;
  ObjectGraspTask& operator=(ObjectGraspTask&&) noexcept;
  const ObjectGraspOptions& options() const { return options_; }
  ObjectGraspOptions& options() { return options_; }

  /// The cloud's intrinsics, or estimated from the grid when it has none.
  void run(const OrganizedCloud& cloud, ObjectGraspResult* out);

 private:
  struct Buffers;  // src/task/object_grasp_task.cpp
  ObjectGraspOptions options_;
  std::unique_ptr<Buffers> buffers_;
};

}  // namespace cpatch
