// Counts heap allocations of a warm BatchLocalizer: none per patch. With one
// thread a repeated call allocates nothing at all; with two, only the
// thread itself, the same count whatever the number of neighbourhoods.

#include <vector>

#include <gtest/gtest.h>

#include "cpatch/refine/batch_localization.hpp"
#include "support/allocation_counter.hpp"
#include "support/synthetic_patch.hpp"

namespace cpatch {
namespace {

using testing::allocations_in;

struct Input {
  std::vector<Vec3f> points;
  NeighbourhoodList neighbourhoods;
};

/// `n` neighbourhoods of 80 points on the reference patch, each its own
/// noisy sample (every fit succeeds, so none writes a message).
Input input(int n) {
  Input in;
  const SensorModel sensor = DisparityRangeError::kinect();
  for (int k = 0; k < n; ++k) {
    const testing::PatchSamples s = testing::sample_patch(testing::reference_patch(), 80, 10 + k, &sensor);
    std::vector<std::uint32_t> nb;
    for (const Vec3d& p : s.points) {
      nb.push_back(static_cast<std::uint32_t>(in.points.size()));
      in.points.push_back(p.cast<float>());
    }
    in.neighbourhoods.add(nb);
  }
  return in;
}

TEST(Allocation, AWarmSingleThreadedCallAllocatesNothing) {
  const Input in = input(30);
  BatchLocalizer<double, float> localizer;
  BatchLocalizationResult<double> r;
  BatchLocalizationOptions o;
  localizer.localize(in.points, DisparityRangeError::kinect(), in.neighbourhoods, o, &r);  // warm up
  ASSERT_EQ(r.fitted, 30);
  EXPECT_EQ(allocations_in([&] { localizer.localize(in.points, DisparityRangeError::kinect(), in.neighbourhoods, o, &r); }),
            0);
  EXPECT_EQ(r.fitted, 30);
}

TEST(Allocation, ThreadsCostTheSameForAnyNumberOfPatches) {
  const Input small = input(10), large = input(200);
  BatchLocalizer<double, float> localizer;
  BatchLocalizationResult<double> r;
  BatchLocalizationOptions o;
  o.threads = 2;
  // One warm-up call: the workers, their buffers and the output vector.
  // Which worker fits which neighbourhood depends on when the second thread
  // starts (under a loaded ctest -j2 it may fit none); the localizer grows
  // every worker for the largest neighbourhood before the threads start, so
  // a worker that has not fitted yet does not allocate in a later call.
  localizer.localize(large.points, DisparityRangeError::kinect(), large.neighbourhoods, o, &r);
  ASSERT_EQ(r.fitted, 200);
  const long a = allocations_in([&] { localizer.localize(small.points, DisparityRangeError::kinect(), small.neighbourhoods, o, &r); });
  ASSERT_EQ(r.fitted, 10);
  const long b = allocations_in([&] { localizer.localize(large.points, DisparityRangeError::kinect(), large.neighbourhoods, o, &r); });
  ASSERT_EQ(r.fitted, 200);
  EXPECT_EQ(a, b);
  EXPECT_LE(a, 4);  // the vector of one std::thread and the thread's state
  EXPECT_GT(a, 0);  // the counter works
}

}  // namespace
}  // namespace cpatch
