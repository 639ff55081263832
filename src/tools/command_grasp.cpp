// `cpatch grasp`: one grasp affordance per object on a table (Method III,
// patches on each object, refined by curvature and orientation toward the
// sensor) -> RESULT.json.
#include <cstdio>
#include <string>

#include "cli_args.hpp"
#include "cli_task_json.hpp"
#include "command_registry.hpp"
#include "cpatch/pcl/pcd_io.hpp"
#include "cpatch/task/object_grasp_task.hpp"
#include "cpatch/viz/cloud_images.hpp"
#include "cpatch/viz/overlay.hpp"
#include "cpatch/viz/png.hpp"

namespace cpatch::tools {
namespace {

ordered_json object_result_json(const ObjectGraspResult& r) {
  ordered_json objects = ordered_json::array();
  for (const ObjectGraspObject& o : r.objects) {
    ordered_json patches = ordered_json::array();
    for (const ObjectGraspPatch& p : o.patches) {
      patches.push_back(patch_json(p.patch, p.residual, p.coverage, to_string(p.status),
                                   p.fitted ? nullptr : to_string(p.fit_status)));
    }
    objects.push_back({{"center", vec3_json(o.centroid)}, {"points", o.points}, {"patches", patches},
                       {"grasp", grasp_json(o.grasp)}});
  }
  return {{"plane", {{"normal", vec3_json(r.plane.normal)}, {"offset", r.plane.offset}}},
          {"objects", objects},
          {"timing_ms", timing_json(r.timings)}};
}

/// Patches by status and every object's grasp frame over the grey depth image.
bool write_overlay(const OrganizedCloud& cloud, const ObjectGraspResult& r, const std::string& path, std::string* why) {
  const PinholeIntrinsics K = cloud.intrinsics.value_or(PinholeIntrinsics::kinect_vga());
  const OrganizedView view = OrganizedView::of(cloud).with_intrinsics(K);
  viz::DepthImageOptions grey;
  grey.colour_map = viz::ColourMap::kGrey;
  viz::ImageResult image = viz::depth_image(view, grey);
  if (!image.ok()) return *why = "overlay: " + image.message, false;
  viz::OverlayScene scene;
  int found = 0;
  for (const ObjectGraspObject& o : r.objects) {
    for (std::size_t k = 0; k < o.patches.size(); ++k) {
      if (o.patches[k].fitted) scene.patches.push_back({o.patches[k].patch, o.patches[k].status, static_cast<int>(k)});
    }
    found += o.grasp.found() ? 1 : 0;
  }
  scene.title = std::to_string(r.objects.size()) + " objects, " + std::to_string(found) + " grasps";
  viz::OverlayOptions opts;
  opts.labels = false;
  if (!viz::draw_overlay(image.image, K, scene, opts, why)) return false;
  for (const ObjectGraspObject& o : r.objects) {
    if (!o.grasp.found()) continue;
    viz::OverlayScene g;
    g.T_sensor_grasp = o.grasp.T_sensor_hand;
    viz::OverlayOptions go;
    go.legend = false;
    go.grasp_axis_length_m = 0.05;
    if (!viz::draw_overlay(image.image, K, g, go, why)) return false;
  }
  return viz::write_png(image.image, path, why);
}

int run_grasp(int argc, char** argv) {
  ArgParser args("grasp",
                 "grasp CLOUD.pcd --out RESULT.json [--png OVERLAY.png] [--hand-radius R] [--seeds N]\n"
                 "RESULT.json (sensor frame, metres): {\"plane\": {\"normal\", \"offset\"}, \"objects\": [{\"center\", \"points\",\n"
                 "  \"patches\": [as in cpatch valve], \"grasp\": null or {\"position\", \"rotation\", \"patch\", \"manipulability\" (null)}}],\n"
                 "  \"timing_ms\": {\"total\", per step}}");
  args.positional("CLOUD.pcd", "organized point cloud of objects on a table", true);
  args.option("out", "RESULT.json", "where to write the result (required)")
      .option("png", "OVERLAY.png", "also draw the patches and grasp frames over the depth image")
      .option("hand-radius", "R", "hand half-size = patch radius r [m], in [0.005, 0.5]", "0.03")
      .option("seeds", "N", "seeds per object, in [1, 1000]", "16");
  if (!args.parse(argc, argv)) return 0;
  if (!args.has("out")) throw UsageError("option --out RESULT.json is required");
  ObjectGraspOptions o;
  o.hand_half_size_m = args.get_double("hand-radius", 0.005, 0.5);
  o.seeds_per_object = args.get_int("seeds", 1, 1000);
  const PcdReadResult read = read_pcd(*args.positional_value(0));
  if (!read.ok()) {
    std::fprintf(stderr, "cpatch grasp: %s\n", read.message.c_str());
    return 1;
  }
  ObjectGraspTask task(o);
  ObjectGraspResult result;
  task.run(read.cloud, &result);
  if (!result.ok()) {
    std::fprintf(stderr, "cpatch grasp: %s: %s\n", args.positional_value(0)->c_str(), result.message.c_str());
    return 1;
  }
  std::string why;
  if (!write_json_file(args.get("out"), object_result_json(result), &why) ||
      (args.has("png") && !write_overlay(read.cloud, result, args.get("png"), &why))) {
    std::fprintf(stderr, "cpatch grasp: %s\n", why.c_str());
    return 1;
  }
  return 0;
}

const RegisterCommand kGraspCommand{"grasp", "one grasp per object on a table (Method III, patches, refinement)",
                                  &run_grasp};

}  // namespace
}  // namespace cpatch::tools
