#pragma once
// What the task subcommands (valve, demo, experiment, grasp) share: the
// RESULT.json writer, sim ground truth as JSON, and the robot chosen on the
// command line (--robot NAME|URDF, --base-pose x,y,z,roll,pitch,yaw).

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_args.hpp"
#include "cpatch/robot/chain.hpp"
#include "cpatch/sim/ground_truth.hpp"
#include "cpatch/task/valve_task.hpp"

namespace cpatch::tools {

using nlohmann::ordered_json;

ordered_json vec3_json(const Vec3d& v);
/// Row-major 3x3.
ordered_json matrix_json(const Mat3d& R);
/// One patch: center, rotation, curvature, bound, residual, coverage, status,
/// fit_failure (`fit_failure`: the FitStatus name of a failed fit, nullptr
/// for a fitted patch, written as null).
ordered_json patch_json(const Patch<double>& patch, double residual, double coverage, const char* status,
                        const char* fit_failure);
/// The grasp object or null.
ordered_json grasp_json(const GraspAffordance<double>& grasp);
/// The whole RESULT.json of the valve task (the schema of `cpatch valve --help`).
ordered_json valve_result_json(const ValveTaskResult& result);
/// timing_ms: "total" first, then each step.
ordered_json timing_json(const StageTimings& timings);
/// Ground truth of a rendered sim frame: the sensor pose and each valve in the sensor frame.
ordered_json truth_json(const sim::SceneTruth& truth);

/// Writes `j` (indented) to `path`; false with the reason in `why`.
bool write_json_file(const std::string& path, const ordered_json& j, std::string* why);

/// T_sensor_base from "x,y,z,roll,pitch,yaw" (metres, radians; R = Rz(yaw) Ry(pitch) Rx(roll)).
RigidTransformd pose_from_xyzrpy(const std::vector<double>& v);

/// The arm named by --robot (coman, panda, iiwa or a URDF file) at
/// T_sensor_base (--base-pose, or the arm's default). Throws UsageError
/// for an unknown name, std::runtime_error for a URDF that fails to load.
KinematicChain robot_from_args(const std::string& robot, const std::optional<std::vector<double>>& base_pose);

/// The overlay PNG of a valve result: the grey depth image, detected
/// circles, patches coloured by status, each valve's grasp frame, a legend.
/// False with the reason in `why`.
bool write_valve_overlay_png(const OrganizedCloud& cloud, const ValveTaskResult& result, const std::string& path,
                             std::string* why);
/// The PLY scene of a valve result: the cloud, patch meshes, circles, grasp gizmos.
bool write_valve_scene_ply(const OrganizedCloud& cloud, const ValveTaskResult& result, const std::string& path,
                           std::string* why);
/// A bar chart: successes (out of `out_of`) per viewpoint, one bar per series.
struct BarSeries {
  std::string name;
  std::vector<int> values;
};
bool write_bar_chart_png(const std::vector<std::string>& groups, const std::vector<BarSeries>& series, int out_of,
                         const std::string& title, const std::string& path, std::string* why);

/// Declares --hand-radius, --turn-deg, --seeds, --baseline and (with_robot) --robot, --base-pose.
void declare_valve_task_options(ArgParser& args, bool with_robot);
/// ValveTaskOptions from those options (UsageError for bad values).
ValveTaskOptions task_options_from_args(const ArgParser& args);
/// The arm of --robot / --base-pose.
KinematicChain task_robot_from_args(const ArgParser& args);

}  // namespace cpatch::tools
