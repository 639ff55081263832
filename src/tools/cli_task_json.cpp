#include "cli_task_json.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <Eigen/Geometry>

#include "cli_args.hpp"
#include "cpatch/task/robot_choice.hpp"
#include "cpatch/viz/cloud_images.hpp"
#include "cpatch/viz/overlay.hpp"
#include "cpatch/viz/ply.hpp"
#include "cpatch/viz/png.hpp"
#include "cpatch/viz/raster.hpp"
#include "cpatch/viz/text.hpp"
#if defined(CPATCH_TOOL_HAS_URDF)
#include "cpatch/robot/urdf_loader.hpp"
#endif

namespace cpatch::tools {

namespace {
/// A finite number, or null (JSON has no NaN).
ordered_json number(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); }
}  // namespace

ordered_json vec3_json(const Vec3d& v) { return ordered_json::array({v.x(), v.y(), v.z()}); }

ordered_json matrix_json(const Mat3d& R) {
  ordered_json rows = ordered_json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(ordered_json::array({R(r, 0), R(r, 1), R(r, 2)}));
  return rows;
}

ordered_json patch_json(const Patch<double>& patch, double residual, double coverage, const char* status,
                        const char* fit_failure) {
  const Bound<double>& b = patch.bound();
  ordered_json size = ordered_json::array();
  for (int i = 0; i < Bound<double>::param_count(b.type()); ++i) size.push_back(b.params()[static_cast<std::size_t>(i)]);
  return {{"center", vec3_json(patch.center())},
          {"rotation", matrix_json(patch.pose().rotation)},
          {"curvature", ordered_json::array({patch.surface().kx(), patch.surface().ky()})},
          {"bound", {{"type", to_string(b.type())}, {"size", size}}},
          {"residual", number(residual)},
          {"coverage", number(coverage)},
          {"status", status},
          {"fit_failure", fit_failure ? ordered_json(fit_failure) : ordered_json(nullptr)}};
}

ordered_json grasp_json(const GraspAffordance<double>& g) {
  if (!g.found()) return nullptr;
  return {{"position", vec3_json(g.T_sensor_hand.translation)},
          {"rotation", matrix_json(g.T_sensor_hand.rotation)},
          {"patch", g.candidate},
          {"manipulability", number(g.manipulability.force_ellipsoid_volume)}};
}

ordered_json timing_json(const StageTimings& timings) {
  ordered_json t = ordered_json::object();
  t["total"] = timings.get("total");
  for (const auto& e : timings.entries()) {
    if (e.first != "total") t[e.first] = e.second;
  }
  return t;
}

ordered_json valve_result_json(const ValveTaskResult& result) {
  ordered_json valves = ordered_json::array();
  for (const ValveTaskValve& v : result.valves) {
    ordered_json patches = ordered_json::array();
    for (const ValveTaskPatch& p : v.patches) {
      patches.push_back(patch_json(p.patch, p.residual, p.coverage, to_string(p.status),
                                   p.fitted ? nullptr : to_string(p.fit_status)));
    }
    valves.push_back({{"center", vec3_json(v.detection.ring.centre)},
                      {"normal", vec3_json(v.detection.ring.normal)},
                      {"radius", v.detection.ring.radius},
                      {"refined_radius", v.refined_radius ? ordered_json(*v.refined_radius) : ordered_json(nullptr)},
                      {"inliers", v.detection.inliers.size()},
                      {"patches", patches},
                      {"grasp", grasp_json(v.grasp)}});
  }
  return {{"valves", valves}, {"timing_ms", timing_json(result.timings)}};
}

ordered_json truth_json(const sim::SceneTruth& truth) {
  ordered_json valves = ordered_json::array();
  for (const sim::ValveTruth& v : truth.valves) {
    valves.push_back({{"center", vec3_json(v.centre_sensor)},
                      {"normal", vec3_json(v.normal_sensor)},
                      {"ring_radius", v.ring_radius_m},
                      {"tube_radius", v.tube_radius_m},
                      {"outer_radius", v.outer_radius_m},
                      {"spokes", v.spoke_count},
                      {"distance", v.distance_m},
                      {"view_angle_deg", v.view_angle_deg},
                      {"ring_points", v.ring_returned_points}});
  }
  const RigidTransformd& T = truth.T_world_sensor;
  return {{"scene", truth.scene_name},
          {"T_world_sensor", {{"rotation", matrix_json(T.rotation)}, {"translation", vec3_json(T.translation)}}},
          {"valves", valves}};
}

bool write_json_file(const std::string& path, const ordered_json& j, std::string* why) {
  std::ofstream f(path);
  if (!f) {
    if (why) *why = "cannot write '" + path + "'";
    return false;
  }
  f << j.dump(2) << "\n";
  f.close();
  if (!f) {
    if (why) *why = "cannot write '" + path + "'";
    return false;
  }
  return true;
}

RigidTransformd pose_from_xyzrpy(const std::vector<double>& v) {
  const Mat3d R = (Eigen::AngleAxisd(v[5], Vec3d::UnitZ()) * Eigen::AngleAxisd(v[4], Vec3d::UnitY()) *
                   Eigen::AngleAxisd(v[3], Vec3d::UnitX()))
                      .toRotationMatrix();
  return {R, Vec3d(v[0], v[1], v[2])};
}

KinematicChain robot_from_args(const std::string& robot, const std::optional<std::vector<double>>& base_pose) {
  std::optional<RigidTransformd> T = base_pose ? std::optional<RigidTransformd>(pose_from_xyzrpy(*base_pose))
                                               : default_sensor_base(robot);
  if (std::optional<KinematicChain> chain = builtin_robot(robot, T.value_or(RigidTransformd::identity()))) {
    return std::move(*chain);
  }
  namespace fs = std::filesystem;
  if (fs::path(robot).extension() != ".urdf")
    throw UsageError("option --robot expects coman, panda, iiwa or a .urdf file, got '" + robot + "'");
#if defined(CPATCH_TOOL_HAS_URDF)
  if (!fs::exists(robot)) throw std::runtime_error("robot file '" + robot + "' does not exist");
  // The URDF's root link to its last link: the first and the last <link> of a serial chain.
  std::ifstream f(robot);
  const std::string xml((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::vector<std::string> links;
  for (std::size_t p = xml.find("<link"); p != std::string::npos; p = xml.find("<link", p + 5)) {
    const std::size_t q = xml.find("name=\"", p);
    if (q == std::string::npos) break;
    const std::size_t e = xml.find('"', q + 6);
    links.push_back(xml.substr(q + 6, e - q - 6));
  }
  if (links.size() < 2) throw std::runtime_error("robot file '" + robot + "' has fewer than two links");
  UrdfChainResult r = load_urdf_chain_string(xml, links.front(), links.back());
  if (!r.ok()) throw std::runtime_error("robot file '" + robot + "': " + r.message);
  KinematicChain chain = std::move(*r.chain);
  chain.set_T_sensor_base(T.value_or(RigidTransformd::identity()));
  return chain;
#else
  throw std::runtime_error("this cpatch was built without URDF support (cpatch::robot)");
#endif
}

bool write_valve_overlay_png(const OrganizedCloud& cloud, const ValveTaskResult& result, const std::string& path,
                             std::string* why) {
  const PinholeIntrinsics K = cloud.intrinsics.value_or(PinholeIntrinsics::kinect_vga());
  const OrganizedView view = OrganizedView::of(cloud).with_intrinsics(K);
  viz::DepthImageOptions grey;
  grey.colour_map = viz::ColourMap::kGrey;
  viz::ImageResult image = viz::depth_image(view, grey);
  if (!image.ok()) return *why = "overlay: " + image.message, false;
  viz::OverlayScene scene;
  std::vector<RigidTransformd> grasps;
  int found = 0;
  for (const ValveTaskValve& v : result.valves) {
    scene.circles.push_back(v.detection.ring);
    for (std::size_t k = 0; k < v.patches.size(); ++k) {
      if (v.patches[k].fitted) scene.patches.push_back({v.patches[k].patch, v.patches[k].status, static_cast<int>(k)});
    }
    if (v.grasp.found()) grasps.push_back(v.grasp.T_sensor_hand), ++found;
  }
  if (!grasps.empty()) scene.T_sensor_grasp = grasps.front();
  scene.title = std::to_string(result.valves.size()) + " valves, " + std::to_string(found) + " grasps, " +
                std::to_string(static_cast<int>(std::lround(result.timings.get("total")))) + " ms";
  if (!viz::draw_overlay(image.image, K, scene, {}, why)) return false;
  for (std::size_t g = 1; g < grasps.size(); ++g) {  // the other valves' grasps, frames only
    viz::OverlayScene extra;
    extra.T_sensor_grasp = grasps[g];
    viz::OverlayOptions o;
    o.legend = false;
    if (!viz::draw_overlay(image.image, K, extra, o, why)) return false;
  }
  return viz::write_png(image.image, path, why);
}

bool write_valve_scene_ply(const OrganizedCloud& cloud, const ValveTaskResult& result, const std::string& path,
                           std::string* why) {
  viz::PlyScene ply;
  viz::append_cloud(ply, cloud);
  for (const ValveTaskValve& v : result.valves) {
    viz::append_circle(ply, v.detection.ring);
    for (const ValveTaskPatch& p : v.patches) {
      if (p.fitted) viz::append_patch(ply, p.patch, p.status);
    }
    if (v.grasp.found()) viz::append_frame_gizmo(ply, v.grasp.T_sensor_hand, 0.06);
  }
  return viz::write_ply(ply, path, why);
}

bool write_bar_chart_png(const std::vector<std::string>& groups, const std::vector<BarSeries>& series, int out_of,
                         const std::string& title, const std::string& path, std::string* why) {
  const int W = 640, H = 400, left = 50, right = 20, top = 40, bottom = 60;
  viz::Image img(W, H, viz::Rgb8{255, 255, 255});
  const viz::Rgb8 ink{30, 30, 30}, grid{220, 220, 220};
  const viz::Rgb8 colours[4] = {{200, 90, 60}, {60, 120, 200}, {120, 170, 80}, {160, 100, 180}};
  const int plot_h = H - top - bottom, plot_w = W - left - right;
  viz::TextStyle text;
  text.colour = ink;
  text.halo = false;
  text.scale = 2;
  viz::draw_text(img, left, 10, title, text);
  text.scale = 1;
  for (int t = 0; t <= out_of; ++t) {  // a grid line per success count
    const int v = top + plot_h - plot_h * t / std::max(out_of, 1);
    viz::fill_rect(img, left, v, W - right, v, grid);
    viz::draw_text(img, left - 20, v - 3, std::to_string(t), text);
  }
  const int ng = std::max<int>(1, static_cast<int>(groups.size())), ns = std::max<int>(1, static_cast<int>(series.size()));
  const int group_w = plot_w / ng, bar_w = std::max(4, (group_w - 16) / ns);
  for (int g = 0; g < ng && g < static_cast<int>(groups.size()); ++g) {
    const int u0 = left + g * group_w + 8;
    for (int k = 0; k < ns && k < static_cast<int>(series.size()); ++k) {
      const int value = g < static_cast<int>(series[k].values.size()) ? series[k].values[g] : 0;
      const int h = plot_h * value / std::max(out_of, 1);
      viz::fill_rect(img, u0 + k * bar_w, top + plot_h - h, u0 + (k + 1) * bar_w - 2, top + plot_h, colours[k % 4]);
    }
    viz::draw_text(img, u0, top + plot_h + 8, groups[g], text);
  }
  for (int k = 0; k < ns && k < static_cast<int>(series.size()); ++k) {  // legend
    const int u = left + k * 150, v = H - 24;
    viz::fill_rect(img, u, v, u + 12, v + 8, colours[k % 4]);
    viz::draw_text(img, u + 18, v, series[k].name, text);
  }
  return viz::write_png(img, path, why);
}

void declare_valve_task_options(ArgParser& args, bool with_robot) {
  args.option("hand-radius", "R", "hand half-size = patch radius r [m], in [0.001, 0.5]", "0.04")
      .option("turn-deg", "PHI", "turn the arm must follow [deg], negative = clockwise as seen, in [-360, 360]", "-20");
  if (with_robot) {
    args.option("robot", "NAME|URDF", "arm: coman (COMAN-like upper body), panda, iiwa, or a serial-chain .urdf file",
                "coman")
        .option("base-pose", "x,y,z,roll,pitch,yaw",
                "robot base in the sensor frame [m, rad] (default: coman's head sensor; panda/iiwa 0.9 m below)");
  }
  args.option("seeds", "N", "seeds per ring (default: Eq. 2, n = 1.2 x 2 pi R / 2 r), in [1, 1000]")
      .option("approach", "object_axis|viewpoint",
              "what the hand's z axis follows: the valve's axis (face-on) or, as in the paper, the sensor",
              "object_axis")
      .option("baseline", "", "the paper's baseline: grasp on the detected circle, no patches");
}

ValveTaskOptions task_options_from_args(const ArgParser& args) {
  ValveTaskOptions o;
  o.hand_half_size_m = args.get_double("hand-radius", 1e-3, 0.5);
  o.turn_deg = args.get_double("turn-deg", -360, 360);
  if (args.has("seeds")) o.seeds_per_ring = args.get_int("seeds", 1, 1000);
  o.baseline = args.has("baseline");
  const std::string approach = args.get("approach");
  if (approach == "viewpoint") {
    o.approach = Approach::kFromViewpoint;
  } else if (approach != "object_axis") {
    throw UsageError("unknown --approach '" + approach + "' (expected object_axis or viewpoint)");
  }
  return o;
}

KinematicChain task_robot_from_args(const ArgParser& args) {
  std::optional<std::vector<double>> pose;
  if (args.has("base-pose")) pose = args.get_doubles("base-pose", 6);
  return robot_from_args(args.get("robot"), pose);
}

}  // namespace cpatch::tools
