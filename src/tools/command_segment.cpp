// `cpatch segment CLOUD.pcd [--labels-out LABELS.pcd] [--method M] [--json FILE]`:
// object segmentation of one organized frame.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_args.hpp"
#include "command_registry.hpp"
#include "cpatch/cloud/organized_view.hpp"
#include "cpatch/detect/segmentation_method.hpp"
#include "cpatch/pcl/label_pcd.hpp"
#include "cpatch/pcl/pcd_io.hpp"

namespace cpatch::tools {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

nlohmann::json vec_json(const Vec3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

/// Size, centroid and axis-aligned bounding box of each object.
nlohmann::json clusters_json(const OrganizedView& view, const GridClusters& objects) {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t k = 0; k < objects.size(); ++k) {
    Vec3d sum = Vec3d::Zero();
    Vec3d lo = Vec3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (std::uint32_t i : objects.cluster(k)) {
      const Vec3d p = Vec3f(view.point(i)).cast<double>();
      sum += p;
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const double n = double(objects.cluster_size(k));
    out.push_back({{"label", k + 1}, {"size", objects.cluster_size(k)}, {"centroid", vec_json(sum / n)},
                   {"bbox_min", vec_json(lo)}, {"bbox_max", vec_json(hi)}});
  }
  return out;
}

void write_json(const std::string& path, const nlohmann::json& j) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot write file");
  f << j.dump(2) << "\n";
  if (!f) throw std::runtime_error(path + ": cannot write file");
}

int run_segment(int argc, char** argv) {
  ArgParser args("segment", "segment CLOUD.pcd [--labels-out LABELS.pcd] [--method M] [--json FILE]");
  args.positional("CLOUD.pcd", "organized input cloud (x, y, z; NaN = no return)", true)
      .option("labels-out", "LABELS.pcd", "write an organized label cloud: 0 = no object, 1..K = objects")
      .option("method", "M", "one of " + segmentation_method_names(), "plane-clusters")
      .option("json", "FILE", "write the objects (size, centroid, bounding box) and timing as JSON");
  if (!args.parse(argc, argv)) return 0;
  const auto method = parse_segmentation_method(args.get("method"));
  if (!method) throw UsageError("unknown --method '" + args.get("method") + "' (expected " + segmentation_method_names() + ")");
  const std::string input = *args.positional_value(0);

  const auto t0 = Clock::now();
  PcdReadOptions read_options;
  read_options.read_colors = false;
  read_options.read_labels = false;
  const PcdReadResult cloud = read_pcd(input, read_options);
  if (!cloud.ok()) {
    std::fprintf(stderr, "cpatch segment: %s\n", cloud.message.c_str());
    return 1;
  }
  const double read_ms = ms_since(t0);
  const OrganizedView view = OrganizedView::of(cloud.cloud);
  const auto t1 = Clock::now();
  const SegmentationRun run = run_segmentation(view, *method);
  const double segment_ms = ms_since(t1);
  if (!run.ok()) {
    std::fprintf(stderr, "cpatch segment: %s: %s\n", input.c_str(), run.message.c_str());
    return 1;
  }
  if (args.has("labels-out")) {
    const auto labels = run.objects.label_image();
    const PcdWriteResult w = write_label_pcd(args.get("labels-out"), view.width(), view.height(), labels);
    if (!w.ok()) {
      std::fprintf(stderr, "cpatch segment: %s\n", w.message.c_str());
      return 1;
    }
  }
  if (args.has("json")) {
    nlohmann::json j = {{"input", input}, {"width", view.width()}, {"height", view.height()},
                        {"method", to_string(*method)}, {"clusters", clusters_json(view, run.objects)},
                        {"timing_ms", {{"read", read_ms}, {"segment", segment_ms}, {"total", ms_since(t0)}}}};
    if (run.plane) {
      j["plane"] = {{"normal", vec_json(run.plane->normal)}, {"offset", run.plane->offset}, {"inliers", run.plane_inliers}};
    }
    write_json(args.get("json"), j);
  }
  std::printf("%s: %dx%d, %zu objects (%s), %.1f ms\n", input.c_str(), view.width(), view.height(), run.objects.size(),
              to_string(*method), segment_ms);
  return 0;
}

const RegisterCommand kSegmentCommand{"segment", "segment objects of an organized PCD frame into a label cloud", &run_segment};

}  // namespace
}  // namespace cpatch::tools
