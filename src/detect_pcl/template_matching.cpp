// Method II: FPFH features and SAC-IA alignment against a template database.
#include "cpatch/detect/template_matching.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

#include <pcl/features/fpfh.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/ia_ransac.h>
#include <pcl/registration/icp.h>
#include <pcl/search/kdtree.h>
#include <pcl/common/transforms.h>

#include "pcl/quiet_pcl.hpp"

namespace cpatch {

namespace detail {

/// Downsampled cloud with normals (toward `viewpoint`) and FPFH features.
/// In detail, not the anonymous namespace: TemplateDatabaseImpl, which the
/// public header names, holds them.
struct DescribedTemplateView {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::PointCloud<pcl::FPFHSignature33>::Ptr features{new pcl::PointCloud<pcl::FPFHSignature33>};
  pcl::PointCloud<pcl::PointXYZ>::Ptr sample{new pcl::PointCloud<pcl::PointXYZ>};  ///< at most max_sac_points of `cloud`, evenly strided
  pcl::PointCloud<pcl::FPFHSignature33>::Ptr sample_features{new pcl::PointCloud<pcl::FPFHSignature33>};
};

}  // namespace detail

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Normals = pcl::PointCloud<pcl::Normal>;
using Features = pcl::PointCloud<pcl::FPFHSignature33>;
using Described = detail::DescribedTemplateView;

/// SAC-IA scores every hypothesis by a nearest-neighbour search per source
/// point, so its cost grows with the template's size: it sees an even
/// subsample (ICP and the validation score use every point).
void subsample(Described* d, std::size_t limit) {
  const std::size_t n = d->cloud->size();
  const std::size_t keep = std::min(n, limit);
  d->sample->clear();
  d->sample_features->clear();
  for (std::size_t k = 0; k < keep; ++k) {
    const std::size_t i = k * n / keep;
    d->sample->push_back((*d->cloud)[i]);
    d->sample_features->push_back((*d->features)[i]);
  }
}

Cloud::Ptr to_cloud(Span<const Vec3f> pts) {
  Cloud::Ptr c(new Cloud);
  c->reserve(pts.size());
  for (const Vec3f& p : pts) {
    if (p.allFinite()) c->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }
  c->width = static_cast<std::uint32_t>(c->size());
  c->height = 1;
  c->is_dense = true;
  return c;
}

Described describe(Span<const Vec3f> pts, const Vec3f& viewpoint, const TemplateMatchingOptions& o) {
  Described d;
  const Cloud::Ptr raw = to_cloud(pts);
  if (raw->empty()) return d;
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(raw);
  grid.setLeafSize(o.voxel_size, o.voxel_size, o.voxel_size);
  grid.filter(*d.cloud);
  if (d.cloud->size() < o.min_points) return d;
  auto tree = pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  Normals::Ptr normals(new Normals);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(d.cloud);
  ne.setSearchMethod(tree);
  ne.setRadiusSearch(o.normal_radius);
  ne.setViewPoint(viewpoint.x(), viewpoint.y(), viewpoint.z());
  ne.compute(*normals);
  pcl::FPFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::FPFHSignature33> fpfh;
  fpfh.setInputCloud(d.cloud);
  fpfh.setInputNormals(normals);
  fpfh.setSearchMethod(tree);
  fpfh.setRadiusSearch(o.feature_radius);
  fpfh.compute(*d.features);
  if (d.features->size() == d.cloud->size()) subsample(&d, o.max_sac_points);
  return d;
}

/// Fraction of `scene` points within `dist` of `aligned` and their RMS distance.
void score(const Cloud& aligned, const Cloud::ConstPtr& scene, double dist, double* fraction, double* rms) {
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  Cloud::Ptr copy(new Cloud(aligned));
  tree.setInputCloud(copy);
  std::vector<int> idx(1);
  std::vector<float> d2(1);
  std::size_t in = 0;
  double sum2 = 0;
  for (const auto& p : scene->points) {
    if (tree.nearestKSearch(p, 1, idx, d2) > 0 && d2[0] <= dist * dist) {
      ++in;
      sum2 += d2[0];
    }
  }
  *fraction = scene->empty() ? 0.0 : double(in) / double(scene->size());
  *rms = in ? std::sqrt(sum2 / double(in)) : 0.0;
}

RigidTransformf to_rigid(const Eigen::Matrix4f& m) {
  RigidTransformf t;
  t.rotation = m.topLeftCorner<3, 3>();
  t.translation = m.topRightCorner<3, 1>();
  return t;
}

}  // namespace

namespace detail {
struct TemplateDatabaseImpl {
  TemplateMatchingOptions options;
  std::vector<std::string> objects;
  std::vector<DescribedTemplateView> views;
};
}  // namespace detail

TemplateDatabase::TemplateDatabase(const TemplateMatchingOptions& options)
    : impl_(std::make_shared<detail::TemplateDatabaseImpl>()) {
  std::string why;
  if (!options.validate(&why)) throw std::invalid_argument("TemplateDatabase: " + why);
  impl_->options = options;
}

int TemplateDatabase::add_view(const std::string& object, Span<const Vec3f> points_object, const Vec3f& viewpoint_object,
                               std::string* why) {
  detail::QuietPcl quiet;
  Described d = describe(points_object, viewpoint_object, impl_->options);
  if (d.cloud->size() < impl_->options.min_points || d.features->size() != d.cloud->size()) {
    if (why) {
      *why = "view of '" + object + "' has " + std::to_string(d.cloud->size()) + " points after downsampling, need " +
             std::to_string(impl_->options.min_points);
    }
    return -1;
  }
  // Copy on write: views already handed out with a copy of the database stay as they were.
  if (impl_.use_count() > 1) impl_ = std::make_shared<detail::TemplateDatabaseImpl>(*impl_);
  impl_->objects.push_back(object);
  impl_->views.push_back(std::move(d));
  return static_cast<int>(impl_->views.size() - 1);
}

std::size_t TemplateDatabase::size() const { return impl_->views.size(); }
const std::string& TemplateDatabase::object(std::size_t view) const { return impl_->objects.at(view); }
std::size_t TemplateDatabase::view_points(std::size_t view) const { return impl_->views.at(view).cloud->size(); }
const TemplateMatchingOptions& TemplateDatabase::options() const { return impl_->options; }

namespace {

/// One view's alignment to the cluster and its score.
struct Alignment {
  std::size_t view = 0;
  Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
  double fraction = 0, rms = 0;  ///< cluster points near the aligned template, their RMS distance
  double template_fraction = 0;  ///< aligned template points near the cluster
};

/// Both directions of the score: a template that covers the cluster but
/// has much of its surface where the cluster has none is another object.
void score_both(const Cloud& aligned, const Described& scene, double dist, Alignment* a) {
  score(aligned, scene.cloud, dist, &a->fraction, &a->rms);
  double unused = 0;
  score(*scene.cloud, pcl::make_shared<Cloud>(aligned), dist, &a->template_fraction, &unused);
}

/// The larger of the smaller inlier fraction (cluster or template side) first, then the smaller RMS, then the lower view index (deterministic).
bool better(const Alignment& a, const Alignment& b) {
  const double fa = std::min(a.fraction, a.template_fraction), fb = std::min(b.fraction, b.template_fraction);
  if (fa != fb) return fa > fb;
  if (a.rms != b.rms) return a.rms < b.rms;
  return a.view < b.view;
}

/// SAC-IA (Rusu et al. 2009) of view `v`'s subsample to the scene, scored on all points.
Alignment sac_align(const Described& t, const Described& scene, std::size_t v, const TemplateMatchingOptions& o) {
  std::srand(o.seed + static_cast<unsigned>(v));  // SAC-IA draws with std::rand
  pcl::SampleConsensusInitialAlignment<pcl::PointXYZ, pcl::PointXYZ, pcl::FPFHSignature33> sac;
  sac.setInputSource(t.sample);
  sac.setSourceFeatures(t.sample_features);
  sac.setInputTarget(scene.cloud);
  sac.setTargetFeatures(scene.features);
  sac.setMinSampleDistance(o.min_sample_distance);
  sac.setMaxCorrespondenceDistance(4.0 * o.max_correspondence_distance);
  sac.setMaximumIterations(o.sac_iterations);
  sac.setNumberOfSamples(o.sac_samples);
  sac.setCorrespondenceRandomness(o.correspondence_randomness);
  Cloud aligned_sample;
  sac.align(aligned_sample);
  Alignment a;
  a.view = v;
  a.T = sac.getFinalTransformation();
  Cloud aligned;
  pcl::transformPointCloud(*t.cloud, aligned, a.T);
  score_both(aligned, scene, o.max_correspondence_distance, &a);
  return a;
}

/// Point-to-point ICP from the SAC-IA pose; kept only when it scores better.
void refine_icp(const Described& t, const Described& scene, const TemplateMatchingOptions& o, Alignment* a) {
  pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
  icp.setInputSource(t.cloud);
  icp.setInputTarget(scene.cloud);
  icp.setMaxCorrespondenceDistance(3.0 * o.max_correspondence_distance);
  icp.setMaximumIterations(o.icp_iterations);
  Cloud refined;
  icp.align(refined, a->T);
  if (!icp.hasConverged()) return;
  Alignment r = *a;
  r.T = icp.getFinalTransformation();
  score_both(refined, scene, o.max_correspondence_distance, &r);
  if (better(r, *a)) *a = r;
}

}  // namespace

TemplateMatch match_templates(const TemplateDatabase& db, Span<const Vec3f> cluster_sensor,
                              const TemplateMatchingOptions& o) {
  TemplateMatch best;
  std::string why;
  if (!o.validate(&why)) {
    best.status = DetectStatus::kInvalidOptions;
    best.message = why;
    return best;
  }
  if (db.empty()) {
    best.status = DetectStatus::kNoTemplates;
    best.message = "the template database is empty";
    return best;
  }
  detail::QuietPcl quiet;
  const Described scene = describe(cluster_sensor, Vec3f::Zero(), o);  // the sensor is at the origin
  best.cluster_points = scene.cloud->size();
  if (scene.cloud->size() < o.min_points || scene.features->size() != scene.cloud->size()) {
    best.status = DetectStatus::kNoValidPoints;
    best.message = "the cluster has " + std::to_string(scene.cloud->size()) + " points after downsampling, need " +
                   std::to_string(o.min_points);
    return best;
  }
  const auto& impl = db.impl();
  std::vector<Alignment> candidates;
  for (std::size_t v = 0; v < impl.views.size(); ++v) candidates.push_back(sac_align(impl.views[v], scene, v, o));
  // ICP is the costly part: only the best SAC-IA alignments are refined.
  std::sort(candidates.begin(), candidates.end(), better);
  if (o.refine_icp) {
    const std::size_t refine = std::min<std::size_t>(candidates.size(), std::size_t(o.icp_candidates));
    for (std::size_t k = 0; k < refine; ++k) refine_icp(impl.views[candidates[k].view], scene, o, &candidates[k]);
    std::sort(candidates.begin(), candidates.end(), better);
  }
  const Alignment& a = candidates.front();
  best.view = static_cast<int>(a.view);
  best.object = impl.objects[a.view];
  best.T_sensor_object = to_rigid(a.T);
  best.inlier_fraction = a.fraction;
  best.rms = a.rms;
  best.template_fraction = a.template_fraction;
  best.accepted = best.inlier_fraction >= o.min_inlier_fraction && best.template_fraction >= o.min_template_fraction &&
                  best.rms <= o.max_rms;
  return best;
}

}  // namespace cpatch
