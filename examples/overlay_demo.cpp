// Renders a simulated valve in front of the COMAN-like robot's head sensor,
// fits hand-sized patches on the ring, runs the valve refinement, and draws
// what happened: a PNG overlay (patches coloured by status, the chosen grasp
// frame, the valve circle, a legend) and a PLY scene for MeshLab or
// CloudCompare (the cloud, the patch meshes, the grasp-frame gizmo).
//
//   overlay_demo [--out PREFIX] [--seed N]
//
// writes PREFIX.png (the overlay on a shaded grey depth image),
// PREFIX_depth.png (the depth image alone, viridis) and PREFIX.ply.
//
// The valve circle comes from the simulator's ground truth, standing in for
// a detector; seeds are spread over the ring's pixels, with a few more on
// the wall so the picture shows rejections as well.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cpatch/cloud/neighbourhood.hpp"
#include "cpatch/cloud/seeds.hpp"
#include "cpatch/refine/refine.hpp"
#include "cpatch/robot/models.hpp"
#include "cpatch/sim/sim.hpp"
#include "cpatch/viz/cloud_images.hpp"
#include "cpatch/viz/overlay.hpp"
#include "cpatch/viz/ply.hpp"
#include "cpatch/viz/png.hpp"

namespace {

using namespace cpatch;

constexpr double kHandHalfSize = 0.04;  // r: the r-ball radius and the hand's half-size [m]

struct Frame {
  sim::RenderResult render;
  sim::ValveTruth truth;
  RigidTransformd T_sensor_base;
};

/// The valve 0.5 m ahead of the pelvis, tilted 30 degrees up toward the head sensor.
bool render_frame(std::uint64_t seed, Frame* f, std::string* why) {
  sim::ValveSceneOptions so;
  so.valve.ring_radius_m = 0.12;
  so.valve.tube_radius_m = 0.02;
  so.valve.stem_length_m = 0.15;
  so.tilt_deg = 30.0;
  so.tilt_azimuth_deg = 90.0;
  const sim::SceneResult scene = sim::make_valve_scene(so);
  if (!scene.ok()) return *why = scene.message, false;
  Mat3d R_world_base;  // pelvis: x forward (toward the wall, -y), y left (+x), z up
  R_world_base << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  const RigidTransformd T_world_base{R_world_base,
                                     scene.scene.valves[0].centre_world - R_world_base * Vec3d(0.50, -0.14, 0.40)};
  f->T_sensor_base = coman_like_head_sensor_pose(0.45);
  const RigidTransformd T_world_sensor = T_world_base * f->T_sensor_base.inverse();
  sim::RenderOptions ro;
  ro.seed = seed;
  const PinholeIntrinsics K = PinholeIntrinsics::kinect_vga();
  f->render = sim::Renderer().render(scene.scene, T_world_sensor, K, ro);
  if (!f->render.ok()) return *why = f->render.message, false;
  f->truth = sim::ground_truth(scene.scene, T_world_sensor, K, &f->render).valves[0];
  return true;
}

/// Seed pixels: uniform over the ring's points, plus a few on the wall.
std::vector<std::uint32_t> pick_seeds(const OrganizedView& view, const OrganizedCloud& cloud, const sim::ValveTruth& v) {
  std::vector<std::uint32_t> ring, wall;
  for (std::uint32_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.points[i].allFinite()) continue;
    if (cloud.labels[i] == v.ring_label) ring.push_back(i);
    if (cloud.labels[i] == sim::kLabelWall) wall.push_back(i);
  }
  std::vector<std::uint32_t> seeds = uniform_seeds(view, Span<const std::uint32_t>(ring), 14, 3);
  for (const std::uint32_t s : uniform_seeds(view, Span<const std::uint32_t>(wall), 3, 5)) seeds.push_back(s);
  return seeds;
}

int fail(const std::string& why) {
  std::fprintf(stderr, "overlay_demo: %s\n", why.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::string prefix = "overlay_demo";
  std::uint64_t seed = 7;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) {
      prefix = argv[++i];
    } else if (a == "--seed" && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else {
      std::fprintf(stderr, "overlay_demo: unexpected argument %s\nusage: overlay_demo [--out PREFIX] [--seed N]\n",
                   a.c_str());
      return 2;
    }
  }
  Frame f;
  std::string why;
  if (!render_frame(seed, &f, &why)) return fail(why);
  const OrganizedCloud& cloud = f.render.cloud;
  const OrganizedView view = OrganizedView::of(cloud).with_intrinsics(PinholeIntrinsics::kinect_vga());

  // Stage III: r-ball neighbourhoods and patch fits at the seeds.
  const std::vector<std::uint32_t> seeds = pick_seeds(view, cloud, f.truth);
  NeighbourhoodList neighbourhoods;
  Neighbourhood nb;
  for (const std::uint32_t s : seeds) {
    radius_neighbourhood(view, s, static_cast<float>(kHandHalfSize), &nb);
    neighbourhoods.add(nb.indices());
  }
  BatchLocalizationOptions lo;
  lo.validation.neighbourhood_radius = kHandHalfSize;
  const auto localization =
      localize_patches<double, float>(cloud.points, DisparityRangeError::kinect(), neighbourhoods, lo);
  if (!localization.ok()) return fail(localization.message);

  // Stage IV: the valve pipeline on the COMAN-like arm.
  const KinematicChain robot = make_coman_like_upper_body(f.T_sensor_base);
  RefineContext<double> ctx;
  ctx.object = ObjectModel<double>::circle(f.truth.centre_sensor, f.truth.normal_sensor, f.truth.ring_radius_m);
  ctx.robot = &robot;
  ValveGraspPipeline pipeline;
  pipeline.stage<CurvatureStage>().options.hand_half_size_m = kHandHalfSize;
  CandidateSet<double> set = make_candidates(localization);
  const GraspAffordance<double> grasp = refine_grasp(pipeline, set, ctx);

  // The pictures.
  viz::OverlayScene scene;
  scene.circles.push_back(Circle3d{f.truth.centre_sensor, f.truth.normal_sensor, f.truth.ring_radius_m});
  viz::PlyScene ply;
  viz::append_cloud(ply, cloud);
  for (std::size_t k = 0; k < set.candidates.size(); ++k) {
    const Candidate<double>& c = set.candidates[k];
    if (!localization.patches[k].fit.ok()) continue;  // no patch to draw
    const PatchStatus status = grasp.found() && static_cast<int>(k) == grasp.candidate
                                        ? PatchStatus::kSelected
                                        : patch_status(c.reason);
    scene.patches.push_back({c.patch, status, static_cast<int>(k)});
    viz::append_patch(ply, c.patch, status);
  }
  if (grasp.found()) {
    scene.T_sensor_grasp = grasp.T_sensor_hand;
    viz::append_frame_gizmo(ply, grasp.T_sensor_hand, 0.06);
  }
  viz::append_circle(ply, scene.circles[0]);
  scene.title = grasp.found() ? "grasp on patch " + std::to_string(grasp.candidate) : "no grasp: " + grasp.message;

  viz::DepthImageOptions colour;  // viridis (near yellow), by depth rank: the valve keeps its relief
  colour.equalize = true;
  const viz::ImageResult depth = viz::depth_image(view, colour);
  if (!depth.ok()) return fail(depth.message);
  if (!viz::write_png(depth.image, prefix + "_depth.png", &why)) return fail(why);
  viz::DepthImageOptions grey;
  grey.colour_map = viz::ColourMap::kGrey;
  viz::ImageResult background = viz::depth_image(view, grey);
  if (!background.ok()) return fail(background.message);
  if (!viz::draw_overlay(background.image, view.intrinsics(), scene, {}, &why)) return fail(why);
  if (!viz::write_png(background.image, prefix + ".png", &why)) return fail(why);
  if (!viz::write_ply(ply, prefix + ".ply", &why)) return fail(why);
  std::printf("%s.png %s_depth.png %s.ply: %zu patches, %s\n", prefix.c_str(), prefix.c_str(), prefix.c_str(),
              scene.patches.size(),
              grasp.found() ? "grasp found" : grasp.message.c_str());
  return 0;
}
