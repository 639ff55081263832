// Load test: batch-fits (and validates) a million patches through
// BatchLocalizer with 1 and with N threads, in fixed-size batches that reuse
// the localizer and the result, and reports throughput and peak RSS
// (getrusage). The peak must not grow with the number of patches: the
// program also checks that the RSS after the run stays within a small margin
// of the RSS after the first batch (bounded memory), and fails otherwise.
//
// Usage: cpatch_load_fit [--patches N] [--batch B] [--threads T] [--points P]
//   defaults: 1000000 patches, batches of 4096 neighbourhoods, T = 2,
//   neighbourhoods of 120 points (a 5 cm r-ball on a Kinect frame at 1 m).

#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "cpatch/refine/batch_localization.hpp"
#include "support/synthetic_patch.hpp"

namespace {

using namespace cpatch;

long peak_rss_kib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;  // KiB on Linux
}

long current_rss_kib() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  }
  return -1;
}

/// A pool of distinct noisy patches (various curvatures, tilts, distances)
/// stored once; batches reference them by index lists, as a frame's r-balls
/// reference the grid.
struct Pool {
  std::vector<Vec3f> points;
  std::vector<std::vector<std::uint32_t>> neighbourhoods;
};

Pool make_pool(int patches, int points_per_patch) {
  Pool pool;
  const SensorModel sensor = DisparityRangeError::kinect();
  for (int k = 0; k < patches; ++k) {
    const double kx = -10.0 + 20.0 * (k % 17) / 16.0, ky = 2.0 + 25.0 * (k % 7) / 6.0;  // ky != 0: a canonical paraboloid
    const Mat3d R = so3_exp(Vec3d(0.3 * std::sin(k), 0.3 * std::cos(1.7 * k), 0.1 * k)) * Mat3d(Vec3d(-1, 1, -1).asDiagonal());
    const Patchd patch(Surface<double>::paraboloid(std::min(kx, ky), std::max(kx, ky)), Bound<double>::ellipse(0.05, 0.04),
                       RigidTransformd{R, Vec3d(0.2 * std::sin(0.3 * k), 0.15 * std::cos(0.2 * k), 0.8 + 0.01 * (k % 80))});
    const auto s = testing::sample_patch(patch, points_per_patch, 7000 + static_cast<std::uint64_t>(k), &sensor);
    std::vector<std::uint32_t> idx;
    for (const Vec3d& p : s.points) {
      idx.push_back(static_cast<std::uint32_t>(pool.points.size()));
      pool.points.push_back(p.cast<float>());
    }
    pool.neighbourhoods.push_back(std::move(idx));
  }
  return pool;
}

struct RunStats {
  double seconds = 0;
  long fitted = 0, accepted = 0;
  long rss_after_first_batch = 0, rss_end = 0;
};

RunStats run(const Pool& pool, long patches, int batch, int threads) {
  BatchLocalizer<double, float> localizer;
  BatchLocalizationResult<double> result;
  NeighbourhoodList list;
  BatchLocalizationOptions o;
  o.threads = threads;
  o.validation.neighbourhood_radius = 0.05;
  const SensorModel sensor = DisparityRangeError::kinect();
  RunStats st;
  const auto t0 = std::chrono::steady_clock::now();
  long done = 0, next = 0;
  while (done < patches) {
    const int n = static_cast<int>(std::min<long>(batch, patches - done));
    list.clear();
    for (int i = 0; i < n; ++i, ++next) list.add(pool.neighbourhoods[static_cast<std::size_t>(next) % pool.neighbourhoods.size()]);
    localizer.localize(pool.points, sensor, list, o, &result);
    if (!result.ok()) {
      std::fprintf(stderr, "load: batch failed: %s\n", result.message.c_str());
      std::exit(1);
    }
    st.fitted += result.fitted;
    st.accepted += result.accepted;
    if (done == 0) st.rss_after_first_batch = current_rss_kib();
    done += n;
  }
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  st.rss_end = current_rss_kib();
  return st;
}

}  // namespace

int main(int argc, char** argv) {
  long patches = 1000000;
  int batch = 4096, threads = 2, points = 120;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    const long v = std::atol(argv[i + 1]);
    if (a == "--patches" && v > 0) patches = v;
    else if (a == "--batch" && v > 0) batch = static_cast<int>(v);
    else if (a == "--threads" && v > 0 && v <= 256) threads = static_cast<int>(v);
    else if (a == "--points" && v >= 10) points = static_cast<int>(v);
    else {
      std::fprintf(stderr, "cpatch_load_fit: bad option %s %s (see the source's header)\n", argv[i], argv[i + 1]);
      return 2;
    }
  }
  const Pool pool = make_pool(1024, points);
  std::printf("load: %ld patches of %d points, batches of %d, pool of %zu neighbourhoods (%zu points)\n", patches, points,
              batch, pool.neighbourhoods.size(), pool.points.size());
  std::printf("load: RSS after building the pool %ld KiB\n", current_rss_kib());
  double one_thread_rate = 0;
  bool bounded = true;
  for (int t : {1, threads}) {
    if (t == threads && t == 1 && one_thread_rate > 0) break;
    const RunStats s = run(pool, patches, batch, t);
    const double rate = double(patches) / s.seconds;
    if (t == 1) one_thread_rate = rate;
    std::printf("load: threads %d: %.2f s, %.0f patches/s (%.2f us/patch), fitted %ld, accepted %ld, speed-up %.2fx\n", t,
                s.seconds, rate, 1e6 / rate, s.fitted, s.accepted, rate / one_thread_rate);
    std::printf("load: threads %d: RSS after the first batch %ld KiB, at the end %ld KiB, peak so far %ld KiB\n", t,
                s.rss_after_first_batch, s.rss_end, peak_rss_kib());
    // Bounded memory: nothing may grow with the patch count (1 MiB slack
    // for allocator noise, e.g. failure messages of a few fits).
    if (s.rss_end > s.rss_after_first_batch + 1024) bounded = false;
  }
  std::printf("load: peak RSS %ld KiB; memory %s\n", peak_rss_kib(), bounded ? "bounded" : "GREW with the patch count");
  return bounded ? 0 : 1;
}
