// ObjectGraspTask::run, compiled once (see include/cpatch/task/object_grasp_task.hpp).
#include "cpatch/task/object_grasp_task.hpp"

#include <algorithm>
#include <chrono>

#include "cpatch/cloud/intrinsics_estimation.hpp"
#include "cpatch/cloud/organized_view.hpp"
#include "cpatch/cloud/seeds.hpp"

namespace cpatch {

struct ObjectGraspTask::Buffers {
  void run(const OrganizedCloud& cloud, ObjectGraspResult* out) {
    const auto start = std::chrono::steady_clock::now();
    *out = ObjectGraspResult{};
    OrganizedView view;
    if (!prepare(cloud, &view, out)) return;
    {
      ScopedTimer t(&out->timings, "segmentation");
      segment_plane_objects(view, options_.segmentation, &segmentation_ws_, &segmentation_);
    }
    if (!segmentation_.ok()) {
      const DetectStatus s = segmentation_.status;
      return fail(out, s == DetectStatus::kNoPlane ? ObjectGraspStatus::kNoPlane
                       : s == DetectStatus::kNoValidPoints ? ObjectGraspStatus::kNoValidPoints
                                                           : ObjectGraspStatus::kDetectionFailed,
                  "plane segmentation: " + segmentation_.message);
    }
    out->plane = segmentation_.plane;
    for (std::size_t k = 0; k < segmentation_.size() && static_cast<int>(out->objects.size()) < options_.max_objects; ++k) {
      const Span<const std::uint32_t> idx = segmentation_.object(k);
      if (idx.size() < options_.min_object_points) continue;
      if (!grasp_object(view, cloud, idx, out)) return;
    }
    out->timings.add("total", std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }

  static void fail(ObjectGraspResult* out, ObjectGraspStatus s, std::string m) {
    out->status = s;
    out->message = std::move(m);
    out->objects.clear();
  }

  bool prepare(const OrganizedCloud& cloud, OrganizedView* view, ObjectGraspResult* out) {
    std::string why;
    if (!options_.validate(&why)) return fail(out, ObjectGraspStatus::kInvalidOptions, why), false;
    if (!cloud.validate(&why)) return fail(out, ObjectGraspStatus::kNotOrganized, why), false;
    if (cloud.width < 2 || cloud.height < 2)
      return fail(out, ObjectGraspStatus::kNotOrganized,
                  "the grasp task needs an organized cloud, got " + std::to_string(cloud.width) + "x" +
                      std::to_string(cloud.height)),
             false;
    if (cloud.finite_count() == 0) return fail(out, ObjectGraspStatus::kNoValidPoints, "the cloud has no valid points"), false;
    *view = OrganizedView::of(cloud);
    if (cloud.intrinsics) {
      *view = view->with_intrinsics(*cloud.intrinsics);
      return true;
    }
    const IntrinsicsEstimate e = estimate_intrinsics(*view);
    if (!e.ok()) return fail(out, ObjectGraspStatus::kNoIntrinsics, "cannot estimate intrinsics: " + e.message), false;
    *view = view->with_intrinsics(e.intrinsics);
    return true;
  }

  bool grasp_object(const OrganizedView& view, const OrganizedCloud& cloud, Span<const std::uint32_t> idx,
                    ObjectGraspResult* out) {
    ObjectGraspObject& o = out->objects.emplace_back();
    {
      ScopedTimer t(&out->timings, "seeds");
      for (const std::uint32_t i : idx) o.centroid += view.point(i).cast<double>();
      o.points = idx.size();
      o.centroid /= double(std::max<std::size_t>(idx.size(), 1));
      seeds_ = uniform_seeds(view, idx, static_cast<std::size_t>(options_.seeds_per_object), options_.seed);
      neighbourhoods_.clear();
      for (const std::uint32_t s : seeds_) {
        radius_neighbourhood(view, s, static_cast<float>(options_.hand_half_size_m), &nb_);
        neighbourhoods_.add(nb_.indices());
      }
    }
    {
      ScopedTimer t(&out->timings, "localization");
      BatchLocalizationOptions lo = options_.localization;
      lo.validation.neighbourhood_radius = options_.hand_half_size_m;
      localizer_.localize(Span<const Vec3f>(cloud.points), options_.sensor, neighbourhoods_, lo, &localization_);
    }
    if (!localization_.ok()) return fail(out, ObjectGraspStatus::kLocalizationFailed, localization_.message), false;
    make_candidates(localization_, &set_);
    ObjectGraspPipeline pipeline = options_.pipeline;
    pipeline.stage<CurvatureStage>().options.hand_half_size_m = options_.hand_half_size_m;
    RefineContext<double> ctx;
    ctx.object.centre = o.centroid;
    ctx.object.axis = out->plane.normal.normalized();
    {
      ScopedTimer t(&out->timings, "refinement");
      o.grasp = refine_grasp(pipeline, set_, ctx);
    }
    o.reports = set_.reports;
    o.patches.resize(set_.candidates.size());
    for (std::size_t k = 0; k < set_.candidates.size(); ++k) {
      const Candidate<double>& c = set_.candidates[k];
      ObjectGraspPatch& p = o.patches[k];
      p.seed_index = static_cast<int>(seeds_[k]);
      p.fitted = c.fit.ok();
      p.fit_status = c.fit.status;
      p.patch = p.fitted ? c.patch
                         : Patch<double>(Surface<double>::plane(), Bound<double>::circle(options_.hand_half_size_m),
                                         {Mat3d::Identity(), view.point(seeds_[k]).cast<double>()});
      if (p.fitted) {
        p.residual = double(c.validation.residual);
        p.coverage = double(c.validation.coverage);
      }
      p.reason = c.reason;
      p.status = patch_status(c.reason, o.grasp.found() && o.grasp.candidate == static_cast<int>(k));
    }
    return true;
  }

  ObjectGraspOptions options_;  ///< the task's options, copied at each run
  PlaneSegmentationWorkspace segmentation_ws_;
  PlaneSegmentation segmentation_;
  std::vector<std::uint32_t> seeds_;
  Neighbourhood nb_;
  NeighbourhoodList neighbourhoods_;
  BatchLocalizer<double, float> localizer_;
  BatchLocalizationResult<double> localization_;
  CandidateSet<double> set_;
};

ObjectGraspTask::ObjectGraspTask() : ObjectGraspTask(ObjectGraspOptions()) {}
ObjectGraspTask::ObjectGraspTask(ObjectGraspOptions options)
    : options_(std::move(options)), buffers_(std::make_unique<Buffers>()) {}
ObjectGraspTask::~ObjectGraspTask() = default;
ObjectGraspTask::ObjectGraspTask(ObjectGraspTask&&) noexcept = default;
ObjectGraspTask& ObjectGraspTask::operator=(ObjectGraspTask&&) noexcept = default;

void ObjectGraspTask::run(const OrganizedCloud& cloud, ObjectGraspResult* out) {
  buffers_->options_ = options_;
  buffers_->run(cloud, out);
}

}  // namespace cpatch
