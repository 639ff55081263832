#pragma once
/// \file
/// Method II (paper, Stage II): an offline template database of an object's
/// clouds seen from several viewpoints, and online alignment of a segmented
/// object cluster to each template by local features (FPFH) and
/// sample-consensus initial alignment (SAC-IA, Rusu et al. 2009), optionally
/// refined by ICP, with a validation score.
///
/// Compiled in cpatch::detect_pcl (PCL's features and registration); this
/// header includes no PCL header. The database holds its features behind a
/// shared pointer: copying a database is cheap and copies share them.
///
///     TemplateDatabase db(options);
///     for (auto& view : views) db.add_view("valve", view.points_object, view.viewpoint_object);
///     const TemplateMatch m = match_templates(db, cluster_points_sensor, options);
///     if (m.accepted) use(m.T_sensor_object);
///
/// Validation: the best template (by the smaller of its two inlier
/// fractions, then RMS) is accepted when at least min_inlier_fraction of the
/// cluster's (downsampled) points lie within max_correspondence_distance of
/// the aligned template, at least min_template_fraction of the template's
/// points lie that near the cluster (a template view shows parts the
/// cluster may not, hence the lower bound), and the RMS of the cluster-side
/// distances is within max_rms.
///
/// Cost: SAC-IA aligns an even subsample (max_sac_points) of every view;
/// ICP refines only the icp_candidates best alignments.
///
/// Thread safety: matching calls std::srand (PCL's SAC-IA draws with
/// std::rand) so that results are deterministic; do not match on several
/// threads at once.

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cpatch/core/rigid_transform.hpp"
#include "cpatch/core/span.hpp"
#include "cpatch/core/types.hpp"
#include "cpatch/detect/detect_status.hpp"

namespace cpatch {

struct TemplateMatchingOptions {
  float voxel_size = 0.005f;                   ///< templates and clusters are downsampled to this grid [m] (> 0)
  float normal_radius = 0.015f;                ///< normal estimation radius [m] (> voxel_size)
  float feature_radius = 0.035f;               ///< FPFH radius [m] (> normal_radius)
  int sac_iterations = 300;                    ///< SAC-IA hypotheses per template (>= 1)
  std::size_t max_sac_points = 200;            ///< SAC-IA aligns an even subsample of this many template points (>= 3)
  int sac_samples = 3;                         ///< correspondences per hypothesis (>= 3)
  int correspondence_randomness = 5;           ///< nearest features to draw a correspondence from (>= 1)
  float min_sample_distance = 0.02f;           ///< between a hypothesis' samples [m] (>= 0)
  float max_correspondence_distance = 0.01f;   ///< inlier distance of the score [m] (> 0)
  bool refine_icp = true;                      ///< refine the best alignments by point-to-point ICP
  int icp_candidates = 2;                      ///< how many of the best SAC-IA alignments ICP refines (>= 1)
  int icp_iterations = 30;                     ///< ICP iterations (>= 1)
  double min_inlier_fraction = 0.8;            ///< acceptance: cluster points near the aligned template, in (0, 1]
  double min_template_fraction = 0.6;          ///< acceptance: aligned template points near the cluster, in [0, 1]
  double max_rms = 0.005;                      ///< acceptance: RMS inlier distance [m] (> 0)
  std::size_t min_points = 30;                 ///< fewer points after downsampling: rejected (>= 3)
  unsigned seed = 1;                           ///< seeds std::rand for SAC-IA

  bool validate(std::string* why = nullptr) const {
    auto fail = [&](const std::string& m) {
      if (why) *why = "TemplateMatchingOptions." + m;
      return false;
    };
    if (!(std::isfinite(voxel_size) && voxel_size > 0)) return fail("voxel_size = " + std::to_string(voxel_size) + ", expected > 0");
    if (!(normal_radius > voxel_size)) return fail("normal_radius = " + std::to_string(normal_radius) + ", expected > voxel_size");
    if (!(feature_radius > normal_radius))
      return fail("feature_radius = " + std::to_string(feature_radius) + ", expected > normal_radius");
    if (sac_iterations < 1) return fail("sac_iterations = " + std::to_string(sac_iterations) + ", expected >= 1");
    if (max_sac_points < 3) return fail("max_sac_points = " + std::to_string(max_sac_points) + ", expected >= 3");
    if (sac_samples < 3) return fail("sac_samples = " + std::to_string(sac_samples) + ", expected >= 3");
    if (correspondence_randomness < 1)
      return fail("correspondence_randomness = " + std::to_string(correspondence_randomness) + ", expected >= 1");
    if (icp_candidates < 1) return fail("icp_candidates = " + std::to_string(icp_candidates) + ", expected >= 1");
    if (icp_iterations < 1) return fail("icp_iterations = " + std::to_string(icp_iterations) + ", expected >= 1");
    if (!(min_sample_distance >= 0)) return fail("min_sample_distance must be >= 0");
    if (!(max_correspondence_distance > 0))
      return fail("max_correspondence_distance = " + std::to_string(max_correspondence_distance) + ", expected > 0");
    if (!(min_inlier_fraction > 0 && min_inlier_fraction <= 1))
      return fail("min_inlier_fraction = " + std::to_string(min_inlier_fraction) + ", expected in (0, 1]");
    if (!(min_template_fraction >= 0 && min_template_fraction <= 1))
      return fail("min_template_fraction = " + std::to_string(min_template_fraction) + ", expected in [0, 1]");
    if (!(max_rms > 0)) return fail("max_rms = " + std::to_string(max_rms) + ", expected > 0");
    if (min_points < 3) return fail("min_points = " + std::to_string(min_points) + ", expected >= 3");
    return true;
  }
};

namespace detail {
struct TemplateDatabaseImpl;  // PCL clouds and features, in cpatch::detect_pcl
}

/// The offline part of Method II: views of objects with their features.
class TemplateDatabase {
 public:
  /// Features are computed with `options` (voxel size and radii); matching
  /// should use the same. Throws std::invalid_argument on invalid options.
  explicit TemplateDatabase(const TemplateMatchingOptions& options = {});

  /// Adds one view of `object`: its points in the object frame [m] and the
  /// sensor's position in the object frame when the view was taken (orients
  /// the normals). Returns the view's index, or -1 with the reason in `why`
  /// (too few points after downsampling, non-finite points only).
  int add_view(const std::string& object, Span<const Vec3f> points_object, const Vec3f& viewpoint_object,
               std::string* why = nullptr);

  std::size_t size() const;
  bool empty() const { return size() == 0; }
  const std::string& object(std::size_t view) const;
  /// Downsampled points of a view (object frame).
  std::size_t view_points(std::size_t view) const;
  const TemplateMatchingOptions& options() const;

  /// Internal: the PCL data (defined in cpatch::detect_pcl).
  const detail::TemplateDatabaseImpl& impl() const { return *impl_; }

 private:
  std::shared_ptr<detail::TemplateDatabaseImpl> impl_;
};

struct TemplateMatch {
  DetectStatus status = DetectStatus::kOk;
  std::string message;
  bool accepted = false;        ///< passed the validation thresholds
  int view = -1;                ///< best view's index in the database
  std::string object;           ///< its object's name
  RigidTransformf T_sensor_object = RigidTransformf::identity();  ///< maps template points into the sensor frame
  double inlier_fraction = 0;   ///< cluster points within max_correspondence_distance of the aligned template
  double rms = 0;               ///< RMS distance of those points [m]
  double template_fraction = 0; ///< aligned template points within max_correspondence_distance of the cluster
  std::size_t cluster_points = 0;  ///< after downsampling
  bool ok() const { return status == DetectStatus::kOk; }
};

/// Aligns every view of `db` to `cluster_sensor` (an object's points in the
/// sensor frame, e.g. a Method III object) and returns the best. Statuses:
/// kInvalidOptions, kNoTemplates, kNoValidPoints (fewer than min_points
/// after downsampling). A status of kOk with accepted = false means the
/// best alignment failed the validation.
TemplateMatch match_templates(const TemplateDatabase& db, Span<const Vec3f> cluster_sensor,
                              const TemplateMatchingOptions& options);

}  // namespace cpatch
