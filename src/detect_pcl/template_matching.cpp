// Method II: FPFH features and SAC-IA alignment against a template database.
#include "cpatch/detect/template_matching.hpp"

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

#include "pcl/quiet_pcl.hpp"

namespace cpatch {

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Normals = pcl::PointCloud<pcl::Normal>;
using Features = pcl::PointCloud<pcl::FPFHSignature33>;

/// Downsampled cloud with normals (toward `viewpoint`) and FPFH features.
struct Described {
  Cloud::Ptr cloud{new Cloud};
  Features::Ptr features{new Features};
};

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
  std::vector<Described> views;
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
  for (std::size_t v = 0; v < impl.views.size(); ++v) {
    const Described& t = impl.views[v];
    std::srand(o.seed + static_cast<unsigned>(v));  // SAC-IA draws with std::rand
    pcl::SampleConsensusInitialAlignment<pcl::PointXYZ, pcl::PointXYZ, pcl::FPFHSignature33> sac;
    sac.setInputSource(t.cloud);
    sac.setSourceFeatures(t.features);
    sac.setInputTarget(scene.cloud);
    sac.setTargetFeatures(scene.features);
    sac.setMinSampleDistance(o.min_sample_distance);
    sac.setMaxCorrespondenceDistance(4.0 * o.max_correspondence_distance);
    sac.setMaximumIterations(o.sac_iterations);
    sac.setNumberOfSamples(o.sac_samples);
    sac.setCorrespondenceRandomness(o.correspondence_randomness);
    Cloud aligned;
    sac.align(aligned);
    Eigen::Matrix4f T = sac.getFinalTransformation();
    if (o.refine_icp) {
      pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
      icp.setInputSource(t.cloud);
      icp.setInputTarget(scene.cloud);
      icp.setMaxCorrespondenceDistance(3.0 * o.max_correspondence_distance);
      icp.setMaximumIterations(30);
      Cloud refined;
      icp.align(refined, T);
      if (icp.hasConverged()) {
        T = icp.getFinalTransformation();
        aligned.swap(refined);
      }
    }
    double fraction = 0, rms = 0;
    score(aligned, scene.cloud, o.max_correspondence_distance, &fraction, &rms);
    if (best.view < 0 || fraction > best.inlier_fraction || (fraction == best.inlier_fraction && rms < best.rms)) {
      best.view = static_cast<int>(v);
      best.object = impl.objects[v];
      best.T_sensor_object = to_rigid(T);
      best.inlier_fraction = fraction;
      best.rms = rms;
    }
  }
  best.accepted = best.inlier_fraction >= o.min_inlier_fraction && best.rms <= o.max_rms;
  return best;
}

}  // namespace cpatch
