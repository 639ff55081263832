// Uses the header-only core (fit a patch) and the compiled PCL component
// (write and read back a PCD file) from an installed cpatch.
#include <cstdio>
#include <vector>

#include <cpatch/fit/patch_fitter.hpp>
#include <cpatch/pcl/pcd_io.hpp>

int main() {
  std::vector<cpatch::Vec3d> points;
  for (int i = -4; i <= 4; ++i) {
    for (int j = -4; j <= 4; ++j) {
      const double x = 0.005 * i, y = 0.005 * j;
      points.emplace_back(x, y, 1.0 - (8.0 * x * x + 20.0 * y * y) / 2);  // a bowl facing the sensor
    }
  }
  cpatch::FitWorkspace<double> ws;
  const auto fit = cpatch::fit_patch<double, double>(cpatch::Span<const cpatch::Vec3d>(points),
                                                      cpatch::Span<const cpatch::Mat3d>(), cpatch::FitOptions{}, ws);
  if (!fit.ok()) {
    std::fprintf(stderr, "fit failed: %s\n", fit.message.c_str());
    return 1;
  }
  cpatch::OrganizedCloud cloud(9, 9);
  for (std::size_t i = 0; i < points.size(); ++i) cloud.points[i] = points[i].cast<float>();
  const char* path = "consumer_cloud.pcd";
  if (!cpatch::write_pcd(path, cloud).ok()) return 1;
  const auto back = cpatch::read_pcd(path);
  if (!back.ok() || back.cloud.width != 9) return 1;
  std::printf("consumer ok: %s kx=%.3f ky=%.3f\n", cpatch::to_string(fit.patch.surface().type()),
              fit.patch.surface().kx(), fit.patch.surface().ky());
  return 0;
}
