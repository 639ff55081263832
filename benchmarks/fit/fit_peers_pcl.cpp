// PCL's peer of BM_Fit: the order-2 polynomial fit of one neighbourhood by
// pcl::MLSResult::computeMLSSurface, the cheapest public PCL entry point
// that fits a single neighbourhood (MovingLeastSquares::process would add a
// search tree and the whole cloud). Same 64 neighbourhoods as BM_Fit, as
// PCL's native float clouds (converted outside the timed loop, as BM_Fit's
// points are prepared outside its loop); unweighted (a unit weight function,
// no covariances), no boundary, no validation: PCA plane, one 6x6 linear
// least-squares height-field fit, principal curvatures at the query point.
// It is linear and non-iterative: a lower bound on what a fit costs, not an
// equivalent of the weighted nonlinear fit.
//
// This translation unit includes PCL, so it is built without -march=native
// even when CPATCH_NATIVE is on (see benchmarks/fit/CMakeLists.txt).
#include <benchmark/benchmark.h>

#include <functional>
#include <numeric>
#include <vector>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/surface/mls.h>

#include "support/synthetic_patch.hpp"

namespace cpatch {
namespace {

struct PclNeighbourhoods {
  std::vector<pcl::PointCloud<pcl::PointXYZ>> clouds;
  std::vector<pcl::index_t> query;  ///< the point nearest the centroid: the MLS query point
};

/// The reference neighbourhoods as PCL clouds.
PclNeighbourhoods pcl_neighbourhoods(int n) {
  PclNeighbourhoods d;
  for (const auto& s : testing::reference_neighbourhoods(n)) {
    pcl::PointCloud<pcl::PointXYZ> cloud;
    Vec3d mean = Vec3d::Zero();
    for (const Vec3d& p : s.points) {
      cloud.push_back(pcl::PointXYZ(float(p.x()), float(p.y()), float(p.z())));
      mean += p / double(n);
    }
    pcl::index_t best = 0;
    for (int j = 1; j < n; ++j) {
      if ((s.points[j] - mean).squaredNorm() < (s.points[best] - mean).squaredNorm()) best = j;
    }
    d.clouds.push_back(std::move(cloud));
    d.query.push_back(best);
  }
  return d;
}

void BM_Fit_PclMls(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const PclNeighbourhoods d = pcl_neighbourhoods(n);
  pcl::Indices indices(static_cast<std::size_t>(n));
  std::iota(indices.begin(), indices.end(), 0);
  const std::function<double(const double)> unweighted = [](const double) { return 1.0; };
  const double radius = 0.04;  // the patch radius; unused by the unit weight
  std::size_t i = 0;
  double k_sum = 0;
  for (auto _ : state) {
    pcl::MLSResult mls;
    mls.computeMLSSurface<pcl::PointXYZ>(d.clouds[i], d.query[i], indices, radius, 2, unweighted);
    const Eigen::Vector3d delta = mls.query_point - mls.mean;
    const Eigen::Vector2f k = mls.calculatePrincipalCurvatures(delta.dot(mls.u_axis), delta.dot(mls.v_axis));
    benchmark::DoNotOptimize(k);
    k_sum += std::max(std::abs(double(k[0])), std::abs(double(k[1])));
    i = (i + 1) % d.clouds.size();
  }
  // Mean larger |k| of the fits, a sanity check (the reference has ky = 20 1/m).
  state.counters["mean_abs_kmax"] = benchmark::Counter(k_sum, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_Fit_PclMls)->Arg(20)->Arg(50)->Arg(100)->Arg(200);

}  // namespace
}  // namespace cpatch
