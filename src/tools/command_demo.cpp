// `cpatch demo`: the whole valve task on a built-in simulated plant wall,
// with its outputs in one folder and a short summary against the ground truth.
#include <cstdio>
#include <filesystem>
#include <string>

#include "cli_args.hpp"
#include "cli_task_json.hpp"
#include "command_registry.hpp"
#include "cpatch/pcl/pcd_io.hpp"
#include "cpatch/sim/plant_wall.hpp"
#include "cpatch/task/valve_evaluation.hpp"
#include "cpatch/task/valve_scenario.hpp"
#include "cpatch/task/valve_task.hpp"

namespace cpatch::tools {
namespace {

/// The demo's scene: a plant wall, the sensor 1.5 m away, the robot in front of valve 0.
ValveScenario demo_scenario(std::uint64_t seed) {
  sim::PlantWallOptions po;
  po.seed = seed;
  po.sensor_distance_m = 1.5;
  const sim::SceneResult scene = sim::make_plant_wall_scene(po);
  if (!scene.ok()) throw std::runtime_error("demo scene: " + scene.message);
  sim::RenderOptions ro;
  ro.noise = sim::DepthNoiseOptions::kinect();
  ro.seed = seed;
  ValveScenario s = make_valve_scenario(scene.scene, scene.scene.T_world_sensor_default, ro, 0);
  if (!s.ok()) throw std::runtime_error("demo render: " + s.render.message);
  return s;
}

void print_summary(const ValveTaskResult& r, const ValveScenario& s, const std::string& dir) {
  const std::vector<ValveMatch> m = match_valves(r, s.truth.valves);
  int found = 0;
  for (const ValveMatch& v : m) found += v.detection >= 0 ? 1 : 0;
  std::printf("cpatch demo: plant wall, %zu valves in the scene, %zu detected (%d matched)\n", s.truth.valves.size(),
              r.valves.size(), found);
  for (std::size_t t = 0; t < m.size(); ++t) {
    const sim::ValveTruth& v = s.truth.valves[t];
    std::printf("  valve %zu: R = %.1f cm, tube %.1f cm, %.2f m away", t, 100 * v.ring_radius_m, 100 * v.tube_radius_m,
                v.distance_m);
    if (m[t].detection < 0) {
      std::printf(": not detected\n");
      continue;
    }
    const ValveTaskValve& d = r.valves[static_cast<std::size_t>(m[t].detection)];
    std::printf(": centre error %.1f mm, normal %.2f deg, radius %+.1f mm", 1000 * m[t].centre_error_m,
                m[t].normal_error_deg, 1000 * m[t].radius_error_m);
    if (m[t].refined_radius_error_m) std::printf(" (refined %+.1f mm)", 1000 * *m[t].refined_radius_error_m);
    std::printf("\n");
    int selected = 0, accepted = 0;
    for (const ValveTaskPatch& p : d.patches) {
      selected += p.status == PatchStatus::kSelected ? 1 : 0;
      accepted += p.status == PatchStatus::kAccepted ? 1 : 0;
    }
    if (!d.grasp.found()) {
      std::printf("    no grasp: %s\n", d.grasp.message.c_str());
      continue;
    }
    const Vec3d p = d.grasp.T_sensor_hand.translation;
    const GraspCheck& g = *m[t].grasp;
    std::printf("    grasp on patch %d of %zu (%d more accepted): (%.3f, %.3f, %.3f) m, %.1f mm from the ring circle, "
                "y %.1f deg, z %.1f deg off: %s\n",
                d.grasp.candidate, d.patches.size(), accepted, p.x(), p.y(), p.z(), 1000 * g.ring_distance_m,
                g.y_angle_deg, g.z_angle_deg, g.strict ? "success (strict)" : g.standard ? "success" : "failure");
  }
  std::printf("  time %.1f ms:", r.timings.get("total"));
  for (const auto& e : r.timings.entries()) {
    if (e.first != "total") std::printf(" %s %.2f", e.first.c_str(), e.second);
  }
  std::printf("\n  wrote %s/{scene.pcd, truth.json, result.json, overlay.png, scene.ply}\n", dir.c_str());
}

int run_demo(int argc, char** argv) {
  ArgParser args("demo", "demo [--out DIR] [--seed N] [--hand-radius R] [--turn-deg PHI] [--seeds N] [--baseline]");
  args.option("out", "DIR", "output folder (created)", "cpatch-demo")
      .option("seed", "N", "seed of the plant-wall scene and of the sensor noise", "1");
  declare_valve_task_options(args, /*with_robot=*/false);
  if (!args.parse(argc, argv)) return 0;
  const std::uint64_t seed = args.get_uint64("seed");
  const ValveTaskOptions options = task_options_from_args(args);
  namespace fs = std::filesystem;
  const fs::path dir(args.get("out"));
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) throw UsageError("option --out: cannot create directory '" + dir.string() + "'");

  const ValveScenario s = demo_scenario(seed);
  ValveTask task(make_coman_like_upper_body(s.T_sensor_base), options);
  ValveTaskResult result;
  task.run(s.render.cloud, &result);
  if (!result.ok()) {
    std::fprintf(stderr, "cpatch demo: %s\n", result.message.c_str());
    return 1;
  }
  std::string why;
  const PcdWriteResult pcd = write_pcd((dir / "scene.pcd").string(), s.render.cloud);
  if (!pcd.ok()) why = pcd.message;
  ordered_json truth = truth_json(s.truth);
  truth["T_sensor_base"] = {{"rotation", matrix_json(s.T_sensor_base.rotation)},
                            {"translation", vec3_json(s.T_sensor_base.translation)}};
  if (why.empty()) write_json_file((dir / "truth.json").string(), truth, &why);
  if (why.empty()) write_json_file((dir / "result.json").string(), valve_result_json(result), &why);
  if (why.empty()) write_valve_overlay_png(s.render.cloud, result, (dir / "overlay.png").string(), &why);
  if (why.empty()) write_valve_scene_ply(s.render.cloud, result, (dir / "scene.ply").string(), &why);
  if (!why.empty()) {
    std::fprintf(stderr, "cpatch demo: %s\n", why.c_str());
    return 1;
  }
  print_summary(result, s, dir.string());
  return 0;
}

const RegisterCommand kDemoCommand{"demo", "run the valve task on a built-in simulated plant wall (no arguments needed)",
                                  &run_demo};

}  // namespace
}  // namespace cpatch::tools
