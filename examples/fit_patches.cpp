// Fits and validates hand-sized patches at random seeds of an organized
// cloud and prints them, one line each.
//
//   fit_patches [CLOUD.pcd] [--seeds N] [--radius R]
//
// With no file it renders a built-in scene (a valve wheel on a wall, 1.2 m
// from a simulated Kinect). Intrinsics are estimated from the cloud itself.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cpatch/cloud/intrinsics_estimation.hpp"
#include "cpatch/cloud/neighbourhood.hpp"
#include "cpatch/cloud/seeds.hpp"
#include "cpatch/fit/patch_fitter.hpp"
#include "cpatch/pcl/pcd_io.hpp"
#include "cpatch/sim/sim.hpp"
#include "cpatch/validate/patch_validation.hpp"

namespace {

cpatch::OrganizedCloud built_in_scene() {
  const cpatch::sim::SceneResult s = cpatch::sim::make_valve_scene({});
  cpatch::sim::RenderOptions ro;
  ro.noise = cpatch::sim::DepthNoiseOptions::kinect();
  return cpatch::sim::render(s.scene, s.scene.T_world_sensor_default, cpatch::PinholeIntrinsics::kinect_vga(), ro)
      .cloud;
}

int usage(const char* why) {
  std::fprintf(stderr, "fit_patches: %s\nusage: fit_patches [CLOUD.pcd] [--seeds N] [--radius R]\n", why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path;
  int seeds = 20;
  double radius = 0.04;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--seeds" || a == "--radius") && i + 1 < argc) {
      char* end = nullptr;
      const double v = std::strtod(argv[++i], &end);
      if (*end != '\0' || !(v > 0)) return usage(("bad value for " + a).c_str());
      (a == "--seeds" ? seeds = static_cast<int>(v) : 0), (a == "--radius" ? radius = v : 0);
    } else if (a.rfind("--", 0) == 0 || !path.empty()) {
      return usage(("unexpected argument " + a).c_str());
    } else {
      path = a;
    }
  }

  cpatch::OrganizedCloud cloud;
  if (path.empty()) {
    cloud = built_in_scene();
  } else {
    auto read = cpatch::read_pcd(path);
    if (!read.ok()) {
      std::fprintf(stderr, "fit_patches: %s\n", read.message.c_str());
      return 1;
    }
    cloud = std::move(read.cloud);
  }
  cpatch::OrganizedView view = cpatch::OrganizedView::of(cloud);
  const auto intrinsics = cpatch::estimate_intrinsics(view);
  if (!intrinsics.ok()) {
    std::fprintf(stderr, "fit_patches: %s\n", intrinsics.message.c_str());
    return 1;
  }
  view = view.with_intrinsics(intrinsics.intrinsics);

  std::vector<std::uint32_t> all(view.size());
  for (std::uint32_t i = 0; i < all.size(); ++i) all[i] = i;
  const auto seed_pixels = cpatch::uniform_seeds(view, cpatch::Span<const std::uint32_t>(all), seeds, 1);

  const cpatch::SensorModel kinect = cpatch::DisparityRangeError::kinect();
  cpatch::ValidationOptions vo;
  vo.neighbourhood_radius = radius;
  cpatch::FitWorkspace<double> ws;
  cpatch::Neighbourhood nb;
  std::printf("%zux%zu cloud, %zu seeds, r = %.3f m\n", std::size_t(view.width()), std::size_t(view.height()),
              seed_pixels.size(), radius);
  std::printf("  pixel      points  type                   kx[1/m]  ky[1/m]  bound     residual[mm] coverage  verdict\n");
  for (const std::uint32_t seed : seed_pixels) {
    const auto st = cpatch::radius_neighbourhood(view, seed, static_cast<float>(radius), &nb);
    const int u = int(seed % view.width()), v = int(seed / view.width());
    if (st != cpatch::NeighbourhoodStatus::kOk) {
      std::printf("  (%3d,%3d)  neighbourhood: %s\n", u, v, cpatch::to_string(st));
      continue;
    }
    const auto fit = cpatch::fit_patch<double, float>(nb.points(), kinect, cpatch::FitOptions{}, ws);
    if (!fit.ok()) {
      std::printf("  (%3d,%3d)  %6zu  fit: %s (%s)\n", u, v, nb.size(), cpatch::to_string(fit.status),
                  fit.message.c_str());
      continue;
    }
    const auto val = cpatch::validate_patch(fit.patch, nb.points(), vo);
    std::printf("  (%3d,%3d)  %6zu  %-21s %8.2f %8.2f  %-8s  %8.2f     %6.2f    %s\n", u, v, nb.size(),
                cpatch::to_string(fit.patch.surface().type()), fit.patch.surface().kx(), fit.patch.surface().ky(),
                cpatch::to_string(fit.patch.bound().type()), 1000 * val.residual, val.coverage,
                cpatch::to_string(val.verdict));
  }
  return 0;
}
