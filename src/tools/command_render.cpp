// `cpatch render`: ray-casts a simulated scene into an organized PCD file and
// writes its ground truth (sensor pose, objects, valves) as JSON beside it.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_args.hpp"
#include "command_registry.hpp"
#include "cpatch/pcl/pcd_io.hpp"
#include "cpatch/sim/experiment_set.hpp"
#include "cpatch/sim/ground_truth.hpp"
#include "cpatch/sim/plant_wall.hpp"
#include "cpatch/sim/renderer.hpp"
#include "cpatch/sim/table_scene.hpp"
#include "cpatch/sim/valve_scene.hpp"

namespace cpatch::tools {
namespace {

using nlohmann::ordered_json;

struct RenderJob {
  std::string scene_name;        // valve, plant, table, experiment, plant_experiment
  int experiment_index = -1;
  std::uint64_t seed = 1;
  std::string noise_name;        // kinect, harsh, none
  std::string pcd_path, json_path;
  sim::Scene scene;
  RigidTransformd T_world_sensor;
  std::uint64_t render_seed = 1;
  std::optional<sim::ExperimentFrame> frame;
  sim::ExperimentScenes experiment_scenes = sim::ExperimentScenes::kCleanWall;  // of `frame`
};

/// Scene names of the experiment set's frames: experiment:<i> (clean walls)
/// and plant-experiment:<i> (plant walls).
constexpr const char* kCleanExperiment = "experiment:";
constexpr const char* kPlantExperiment = "plant-experiment:";

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

int parse_experiment_index(const std::string& scene, const std::string& prefix, int frames) {
  const std::string digits = scene.substr(prefix.size());
  char* end = nullptr;
  const long i = std::strtol(digits.c_str(), &end, 10);
  if (digits.empty() || *end != '\0' || i < 0 || i >= frames) {
    throw UsageError("option --scene " + prefix + "<i> needs i in [0, " + std::to_string(frames - 1) + "], got '" +
                     digits + "'");
  }
  return static_cast<int>(i);
}

/// Builds the scene named on the command line (throws UsageError for bad names).
void build_scene(RenderJob* job) {
  const std::string& s = job->scene_name;
  sim::SceneResult built;
  if (s == "valve") {
    built = sim::make_valve_scene({});
  } else if (s == "plant") {
    sim::PlantWallOptions o;
    o.seed = job->seed;
    built = sim::make_plant_wall_scene(o);
  } else if (s == "table") {
    sim::TableSceneOptions o;
    o.seed = job->seed;
    built = sim::make_table_scene(o);
  } else if (starts_with(s, kCleanExperiment) || starts_with(s, kPlantExperiment)) {
    const bool plant = starts_with(s, kPlantExperiment);
    sim::ExperimentSetOptions o;
    o.seed = job->seed;
    o.scenes = plant ? sim::ExperimentScenes::kPlantWall : sim::ExperimentScenes::kCleanWall;
    job->experiment_index = parse_experiment_index(s, plant ? kPlantExperiment : kCleanExperiment, o.frame_count());
    sim::ExperimentSetResult r = sim::make_experiment_frame(o, job->experiment_index);
    if (!r.ok()) throw std::runtime_error(r.message);
    job->frame = std::move(r.frames.front());
    job->scene = job->frame->scene;
    job->T_world_sensor = job->frame->T_world_sensor;
    job->render_seed = job->frame->render_seed;
    job->experiment_scenes = o.scenes;
    job->scene_name = plant ? "plant_experiment" : "experiment";
    return;
  } else {
    throw UsageError("option --scene expects valve, plant, table, experiment:<i> or plant-experiment:<i>, got '" + s +
                     "'");
  }
  if (!built.ok()) throw std::runtime_error(built.message);
  job->scene = std::move(built.scene);
  job->T_world_sensor = job->scene.T_world_sensor_default;
  job->render_seed = job->seed;
}

/// --out: a .pcd file, or an existing directory that gets <scene>_seed<N>.pcd.
void choose_paths(const std::string& out, RenderJob* job) {
  namespace fs = std::filesystem;
  const fs::path p(out);
  fs::path pcd;
  if (p.extension() == ".pcd") {
    const fs::path dir = p.parent_path();
    if (!dir.empty() && !fs::is_directory(dir))
      throw UsageError("option --out: directory '" + dir.string() + "' does not exist");
    pcd = p;
  } else {
    if (!fs::is_directory(p))
      throw UsageError("option --out expects an existing directory or a .pcd file, got '" + out + "'");
    std::string stem = job->scene_name;
    if (job->experiment_index >= 0) stem += "_" + std::to_string(job->experiment_index);
    pcd = p / (stem + "_seed" + std::to_string(job->seed) + ".pcd");
  }
  job->pcd_path = pcd.string();
  job->json_path = fs::path(pcd).replace_extension(".json").string();
}

std::optional<sim::DepthNoiseOptions> noise_model(const std::string& name) {
  if (name == "kinect") return sim::DepthNoiseOptions::kinect();
  if (name == "harsh") return sim::DepthNoiseOptions::harsh();
  if (name == "none") return std::nullopt;
  throw UsageError("option --noise expects kinect, harsh or none, got '" + name + "'");
}

ordered_json vec_json(const Vec3d& v) { return ordered_json::array({v.x(), v.y(), v.z()}); }

ordered_json pose_json(const RigidTransformd& T) {
  ordered_json rows = ordered_json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(ordered_json::array({T.rotation(r, 0), T.rotation(r, 1), T.rotation(r, 2)}));
  return {{"rotation", rows}, {"translation", vec_json(T.translation)}};
}

ordered_json noise_json(const std::string& name, const std::optional<sim::DepthNoiseOptions>& n) {
  if (!n) return {{"model", name}};
  return {{"model", name},
          {"focal_length_px", n->model.focal_length_px},
          {"baseline_m", n->model.baseline_m},
          {"pixel_variance_px2", n->model.pixel_variance_px2},
          {"disparity_variance_px2", n->model.disparity_variance_px2},
          {"disparity_step_px", n->disparity_step_px},
          {"random_dropout_probability", n->random_dropout_probability},
          {"grazing_start_deg", n->grazing_start_deg},
          {"grazing_end_deg", n->grazing_end_deg},
          {"flying_pixel_probability", n->flying_pixel_probability},
          {"edge_min_jump_m", n->edge_min_jump_m},
          {"depth_sigma_at_1m_m", n->depth_sigma(1.0)}};
}

ordered_json objects_json(const sim::SceneTruth& truth) {
  ordered_json a = ordered_json::array();
  for (const sim::ObjectTruth& o : truth.objects) {
    ordered_json sizes = ordered_json::object();
    for (const auto& [k, v] : o.sizes) sizes[k] = v;
    a.push_back({{"name", o.name}, {"kind", sim::to_string(o.kind)}, {"background", o.background},
                 {"label_min", o.label_min}, {"label_max", o.label_max}, {"T_world_object", pose_json(o.T_world_object)},
                 {"T_sensor_object", pose_json(o.T_sensor_object)}, {"sizes", sizes}, {"hit_pixels", o.hit_pixels},
                 {"returned_points", o.returned_points}});
  }
  return a;
}

ordered_json valves_json(const sim::SceneTruth& truth) {
  ordered_json a = ordered_json::array();
  for (const sim::ValveTruth& v : truth.valves) {
    a.push_back({{"object", v.object}, {"name", truth.objects[v.object].name}, {"ring_label", v.ring_label},
                 {"centre_world", vec_json(v.centre_world)}, {"axis_world", vec_json(v.axis_world)},
                 {"centre_sensor", vec_json(v.centre_sensor)}, {"normal_sensor", vec_json(v.normal_sensor)},
                 {"T_sensor_valve", pose_json(v.T_sensor_valve)}, {"ring_radius_m", v.ring_radius_m},
                 {"tube_radius_m", v.tube_radius_m}, {"outer_radius_m", v.outer_radius_m},
                 {"inner_radius_m", v.inner_radius_m}, {"spoke_count", v.spoke_count}, {"knob_count", v.knob_count},
                 {"distance_m", v.distance_m}, {"view_angle_deg", v.view_angle_deg},
                 {"ring_hit_pixels", v.ring_hit_pixels}, {"ring_returned_points", v.ring_returned_points}});
  }
  return a;
}

ordered_json conventions_json() {
  return {{"sensor_frame", "x right, y down, z forward (optical axis), metres"},
          {"world_frame", "z up, floor z = 0, wall y = 0 facing +y"},
          {"poses", "T_a_b maps frame b to frame a: p_a = rotation p_b + translation (rotation rows listed)"},
          {"labels", "0 no return; 1 wall, 2 floor, 3 table top, 4 table legs; foreground object k: 10 (k + 2) + part"},
          {"valve_parts", "0 ring, 1 hub, 2 spokes, 3 stem, 4 knobs"},
          {"valve_centre", "centre of the ring tube's centre circle"},
          {"normal_sensor", "unit valve axis, signed toward the sensor"},
          {"ring_radius_m", "R, radius of the ring tube's centre circle"},
          {"outer_radius_m", "R + r, valve centre to the outer part of the ring (the paper's radius)"},
          {"tube_radius_m", "r, half the ring thickness"}};
}

ordered_json truth_json(const RenderJob& job, const PinholeIntrinsics& K, const sim::RenderOptions& ro,
                        const sim::RenderResult& render) {
  const sim::SceneTruth truth = sim::ground_truth(job.scene, job.T_world_sensor, K, &render);
  ordered_json states = ordered_json::object();
  std::size_t count[6] = {0, 0, 0, 0, 0, 0};
  for (const sim::PixelState s : render.states) ++count[static_cast<int>(s)];
  for (int i = 0; i < 6; ++i) states[sim::to_string(static_cast<sim::PixelState>(i))] = count[i];
  ordered_json j;
  j["scene"] = job.scene_name;
  j["seed"] = job.seed;
  j["pcd"] = std::filesystem::path(job.pcd_path).filename().string();
  if (job.frame) {
    j["experiment"] = {{"index", job.frame->index}, {"valve", job.frame->valve}, {"view", job.frame->view},
                       {"view_angle_deg", job.frame->view_angle_deg}, {"elevation_deg", job.frame->elevation_deg},
                       {"distance_m", job.frame->distance_m},
                       {"scenes", sim::experiment_scenes_name(job.experiment_scenes)}};
  }
  j["intrinsics"] = {{"fx", K.fx}, {"fy", K.fy}, {"cx", K.cx}, {"cy", K.cy}, {"width", K.width}, {"height", K.height}};
  j["render"] = {{"render_seed", job.render_seed}, {"min_depth_m", ro.min_depth_m}, {"max_depth_m", ro.max_depth_m},
                 {"noise", noise_json(job.noise_name, ro.noise)}, {"pixel_states", states}};
  j["T_world_sensor"] = pose_json(job.T_world_sensor);
  j["conventions"] = conventions_json();
  j["objects"] = objects_json(truth);
  j["valves"] = valves_json(truth);
  return j;
}

int run_render(int argc, char** argv) {
  ArgParser args("render",
                 "render [--scene valve|plant|table|experiment:<i>|plant-experiment:<i>] [--seed N] "
                 "[--noise kinect|harsh|none] [--out DIR|FILE.pcd]");
  args.option("scene", "NAME",
              "valve, plant (plant wall), table, experiment:<i> (frame i of the paper's set) or plant-experiment:<i> "
              "(frame i of the set on plant walls)",
              "valve")
      .option("seed", "N", "seed of the scene (plant, table, experiment set) and of the sensor noise", "1")
      .option("noise", "MODEL", "kinect, harsh or none (default: harsh for plant and plant-experiment, kinect otherwise)")
      .option("out", "PATH", "an existing directory (gets <scene>_seed<N>.pcd) or a .pcd file", ".");
  if (!args.parse(argc, argv)) return 0;
  RenderJob job;
  job.scene_name = args.get("scene");
  job.seed = args.get_uint64("seed");
  const bool plant = job.scene_name == "plant" || starts_with(job.scene_name, kPlantExperiment);
  job.noise_name = args.has("noise") ? args.get("noise") : (plant ? "harsh" : "kinect");
  sim::RenderOptions ro;
  ro.noise = noise_model(job.noise_name);
  build_scene(&job);
  choose_paths(args.get("out"), &job);
  ro.seed = job.render_seed;

  const PinholeIntrinsics K = PinholeIntrinsics::kinect_vga();
  sim::Renderer renderer;
  const sim::RenderResult render = renderer.render(job.scene, job.T_world_sensor, K, ro);
  if (!render.ok()) throw std::runtime_error(std::string("render failed: ") + render.message);
  const PcdWriteResult written = write_pcd(job.pcd_path, render.cloud);
  if (!written.ok()) {
    std::fprintf(stderr, "cpatch render: %s\n", written.message.c_str());
    return 1;
  }
  std::ofstream json(job.json_path);
  json << truth_json(job, K, ro, render).dump(2) << "\n";
  if (!json.good()) {
    std::fprintf(stderr, "cpatch render: cannot write '%s'\n", job.json_path.c_str());
    return 1;
  }
  std::printf("wrote %s (%dx%d, %zu points) and %s\n", job.pcd_path.c_str(), render.cloud.width, render.cloud.height,
              render.cloud.finite_count(), job.json_path.c_str());
  return 0;
}

const RegisterCommand kRenderCommand{"render", "render a simulated scene to PCD plus ground-truth JSON", &run_render};

}  // namespace
}  // namespace cpatch::tools
