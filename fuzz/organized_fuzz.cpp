// Fuzzes the organized-cloud stages on small random organized clouds with
// holes: r-ball neighbourhoods, uniform and saliency seeds, grid clustering,
// the dominant plane, plane segmentation (Method III) and Method I
// (detect_cluster_models). Every call must return a status; indices it
// returns must be inside the grid.
//
// Layout: grid size, intrinsics and scene parameters (a tilted plane, up to
// three bumps and a ring, in front of it), option bytes, then edits
// (pixel, value): holes, NaN/Inf, spikes, zero depth, copies of a neighbour.

#include <cstdint>
#include <vector>

#include "cpatch/cloud/neighbourhood.hpp"
#include "cpatch/cloud/organized_cloud.hpp"
#include "cpatch/cloud/organized_view.hpp"
#include "cpatch/cloud/seeds.hpp"
#include "cpatch/detect/cluster_models.hpp"
#include "cpatch/detect/dominant_plane.hpp"
#include "cpatch/detect/grid_clustering.hpp"
#include "cpatch/detect/plane_segmentation.hpp"
#include "fuzz_input.hpp"

namespace {

using cpatch::fuzz::FuzzInput;

struct Bump {
  float u, v, radius_px, height;
  bool ring;
};

cpatch::OrganizedCloud make_cloud(FuzzInput& in) {
  const int w = in.range(2, 64), h = in.range(2, 48);  // small: many inputs per second under ASan
  cpatch::PinholeIntrinsics k;
  k.width = w;
  k.height = h;
  k.fx = k.fy = 525.0 * w / 640.0 * (0.5 + in.u8() / 128.0);
  k.cx = (w - 1) / 2.0 + in.unit_range(-3, 3);
  k.cy = (h - 1) / 2.0 + in.unit_range(-3, 3);
  const float z0 = in.unit_range(0.3f, 4.0f), su = in.unit_range(-0.03f, 0.03f), sv = in.unit_range(-0.03f, 0.03f);
  std::vector<Bump> bumps(in.u8() % 4);
  for (auto& b : bumps) b = {in.unit_range(0, w), in.unit_range(0, h), in.unit_range(1, 30), in.unit_range(-0.3f, 0.3f), in.boolean()};

  cpatch::OrganizedCloud cloud(w, h);
  cloud.intrinsics = k;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      float z = z0 + su * u + sv * v;
      for (const Bump& b : bumps) {
        const float d = std::hypot(u - b.u, v - b.v) / b.radius_px;
        if (b.ring ? std::abs(d - 0.8f) < 0.2f : d < 1.0f) z -= b.ring ? b.height : b.height * (1 - d * d);
      }
      if (z > 0) cloud.at(u, v) = k.back_project(float(u), float(v), z);
    }
  }
  // Edits: the rest of the input, three bytes each.
  const std::size_t n = cloud.size();
  while (in.remaining() >= 3) {
    const std::size_t i = (static_cast<std::size_t>(in.u16())) % n;
    const std::uint8_t what = in.u8();
    cpatch::Vec3f& p = cloud.points[i];
    switch (what % 8) {
      case 0:
      case 1: p.setConstant(std::numeric_limits<float>::quiet_NaN()); break;  // hole
      case 2: p.z() = std::numeric_limits<float>::infinity(); break;
      case 3: p *= 1.0f + (what >> 3) / 8.0f; break;  // spike along the ray
      case 4: p.setZero(); break;                     // zero depth (invalid but finite)
      case 5: p = cloud.points[(i + 1) % n]; break;   // duplicate of a neighbour
      case 6: p.x() = -p.x(); break;                  // off the pixel's ray
      default: p.z() = -p.z(); break;                 // behind the camera
    }
  }
  return cloud;
}

void check_indices(const std::vector<std::uint32_t>& idx, std::size_t n) {
  for (std::uint32_t i : idx) FUZZ_CHECK(i < n);
}

void run_cloud_stages(const cpatch::OrganizedView& view, std::uint8_t opt) {
  const std::size_t n = view.size();
  std::vector<std::uint32_t> all(n);
  for (std::size_t i = 0; i < n; ++i) all[i] = static_cast<std::uint32_t>(i);
  // Out-of-range candidates must be ignored.
  all.push_back(static_cast<std::uint32_t>(n));
  all.push_back(0xffffffffu);

  const std::vector<std::uint32_t> seeds = cpatch::uniform_seeds(view, all, 1 + opt % 16, opt);
  check_indices(seeds, n);
  cpatch::Neighbourhood nb;
  for (std::uint32_t s : seeds) {
    const float r = 0.01f + 0.01f * (opt % 8);
    if (cpatch::radius_neighbourhood(view, s, r, &nb) == cpatch::NeighbourhoodStatus::kOk) {
      for (std::size_t k = 0; k < nb.size(); ++k) FUZZ_CHECK(nb.index(k) < n);
    }
  }
  cpatch::radius_neighbourhood(view, cpatch::Vec3f(0, 0, 1), 1e30f, &nb);  // a ball larger than the grid
  for (std::size_t k = 0; k < nb.size(); ++k) FUZZ_CHECK(nb.index(k) < n);

  cpatch::SaliencySeedOptions so;
  so.stride = 3 + opt % 3;
  if (opt & 0x40) so.gravity = cpatch::Vec3f(0, 1, 0);
  so.nms_radius = (opt & 0x80) ? 0.02f : 0.0f;
  const cpatch::SaliencySeeds sal = cpatch::saliency_seeds(view, all, so);
  check_indices(sal.seeds, n);
}

void run_detect_stages(const cpatch::OrganizedView& view, std::uint8_t opt) {
  const std::size_t n = view.size();
  cpatch::GridClusteringOptions go;
  go.min_size = 1 + opt % 20;
  go.connectivity = (opt & 1) ? 8 : 4;
  const cpatch::GridClusters gc = cpatch::grid_clusters(view, go);
  if (gc.ok()) {
    check_indices(gc.indices, n);
    FUZZ_CHECK(gc.labels.size() == n);
  }
  std::vector<std::uint8_t> wrong_mask(n + 1, 1);
  FUZZ_CHECK(!cpatch::grid_clusters(view, go, wrong_mask).ok());

  cpatch::DominantPlaneOptions po;
  po.min_inliers = 3 + opt % 50;
  po.sample_step = 1 + opt % 4;
  po.max_iterations = 20 + opt % 64;
  const cpatch::DominantPlaneResult plane = cpatch::find_dominant_plane(view, po);
  (void)plane;

  cpatch::PlaneSegmentationOptions so;
  so.plane = po;
  so.split_concave = (opt & 2) != 0;
  so.clusters.min_size = 1 + opt % 30;
  const cpatch::PlaneSegmentation seg = cpatch::segment_plane_objects(view, so);
  (void)seg;

  cpatch::ClusterModelOptions mo;
  mo.max_planes = opt % 3;
  mo.min_ring_points = 5 + opt % 40;
  mo.plane.max_iterations = po.max_iterations;
  mo.circle_ransac.max_iterations = 20 + opt % 64;
  const cpatch::ClusterModelsResult models = cpatch::detect_cluster_models(view, mo);
  if (models.ok()) check_indices(models.clusters.indices, n);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzInput in(data, size);
  const std::uint8_t opt = in.u8();
  const bool with_intrinsics = (in.u8() & 7) != 0;
  cpatch::OrganizedCloud cloud = make_cloud(in);
  if (!with_intrinsics) cloud.intrinsics.reset();
  const cpatch::OrganizedView view = cpatch::OrganizedView::of(cloud);
  run_cloud_stages(view, opt);
  run_detect_stages(view, opt);
  // An unorganized view of the same points (one row) must be refused, not crash.
  const cpatch::OrganizedView row = cpatch::OrganizedView::from_xyz(cloud.points.front().data(), int(cloud.size()), 1, 3);
  FUZZ_CHECK(!cpatch::grid_clusters(row).ok());
  FUZZ_CHECK(!cpatch::find_dominant_plane(row).ok());
  run_cloud_stages(row, opt);
  return 0;
}
