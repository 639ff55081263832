// `cpatch valve`: the valve-turning task on one PCD frame (Method I, patches
// at Eq. 2 seeds, Steps 8-14 for the chosen arm) -> RESULT.json.
#include <cstdio>
#include <string>

#include "cli_args.hpp"
#include "cli_task_json.hpp"
#include "command_registry.hpp"
#include "cpatch/pcl/pcd_io.hpp"
#include "cpatch/task/valve_task.hpp"

namespace cpatch::tools {
namespace {

constexpr const char* kSchema =
    "RESULT.json (sensor frame, metres): {\"valves\": [{\"center\", \"normal\" (unit, toward the sensor), \"radius\",\n"
    "  \"refined_radius\" (or null), \"inliers\", \"patches\": [{\"center\", \"rotation\" (row-major), \"curvature\": [kx, ky],\n"
    "  \"bound\": {\"type\", \"size\"}, \"residual\", \"coverage\", \"status\", \"fit_failure\" (null, or why the fit\n"
    "  failed: degenerate, too_few_points, ...)}], \"grasp\": null or {\"position\", \"rotation\"\n"
    "  (columns = hand x, y, z), \"patch\", \"manipulability\"}}], \"timing_ms\": {\"total\", per step}}";

}  // namespace

namespace {

int run_valve(int argc, char** argv) {
  ArgParser args("valve", std::string("valve CLOUD.pcd --out RESULT.json [--hand-radius R] [--turn-deg PHI] "
                                      "[--robot NAME|URDF] [--base-pose x,y,z,roll,pitch,yaw] [--png OVERLAY.png] [--ply SCENE.ply] "
                                      "[--seeds N] [--approach object_axis|viewpoint] [--baseline]\n") +
                              kSchema);
  args.positional("CLOUD.pcd", "organized point cloud (sensor frame)", true);
  args.option("out", "RESULT.json", "where to write the result (required)")
      .option("png", "OVERLAY.png", "also draw the patches, circles and grasps over the depth image")
      .option("ply", "SCENE.ply", "also write the cloud, patch meshes and grasp frames as a PLY scene");
  declare_valve_task_options(args, /*with_robot=*/true);
  if (!args.parse(argc, argv)) return 0;
  if (!args.has("out")) throw UsageError("option --out RESULT.json is required");
  const ValveTaskOptions options = task_options_from_args(args);
  KinematicChain robot = task_robot_from_args(args);

  const PcdReadResult read = read_pcd(*args.positional_value(0));
  if (!read.ok()) {
    std::fprintf(stderr, "cpatch valve: %s\n", read.message.c_str());
    return 1;
  }
  ValveTask task(std::move(robot), options);
  ValveTaskResult result;
  task.run(read.cloud, &result);
  if (!result.ok()) {
    std::fprintf(stderr, "cpatch valve: %s: %s\n", args.positional_value(0)->c_str(), result.message.c_str());
    return 1;
  }
  std::string why;
  const bool written = write_json_file(args.get("out"), valve_result_json(result), &why) &&
                       (!args.has("png") || write_valve_overlay_png(read.cloud, result, args.get("png"), &why)) &&
                       (!args.has("ply") || write_valve_scene_ply(read.cloud, result, args.get("ply"), &why));
  if (!written) {
    std::fprintf(stderr, "cpatch valve: %s\n", why.c_str());
    return 1;
  }
  return 0;
}

const RegisterCommand kValveCommand{"valve", "find valves and one grasp per valve for an arm (paper Stages II-IV)",
                                  &run_valve};

}  // namespace
}  // namespace cpatch::tools
