// Regression tests for the inputs the fuzz targets found crashing or breaking
// an invariant: each reads its reproducer from fuzz/corpus/<target>/crash_*
// (which every fuzz run also replays) and asserts the fixed behaviour.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "cpatch/core/patch_encoding.hpp"
#include "cpatch/fit/patch_fitter.hpp"

namespace {

std::vector<std::uint8_t> reproducer(const std::string& target, const std::string& name) {
  const std::string path = std::string(CPATCH_SOURCE_DIR) + "/fuzz/corpus/" + target + "/" + name;
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in.good()) << path;
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// patch_decode_fuzz: a plane + ellipse record with rx = FLT_MAX decoded into a
// Patch<float> whose area() was +inf. Such records are now kInvalidValues in
// float and double alike (a record that decodes in double decodes in float).
TEST(FuzzRegression, PatchRecordWithAnAreaBeyondFloatIsInvalid) {
  const auto bytes = reproducer("patch_decode_fuzz", "crash_huge_bound_area");
  ASSERT_EQ(bytes.size(), cpatch::kPatchRecordSize);
  const auto f = cpatch::decode_patch<float>(bytes.data(), bytes.size());
  const auto d = cpatch::decode_patch<double>(bytes.data(), bytes.size());
  EXPECT_EQ(f.status, cpatch::DecodeStatus::kInvalidValues) << f.message;
  EXPECT_EQ(d.status, cpatch::DecodeStatus::kInvalidValues) << d.message;
  EXPECT_NE(f.message.find("area"), std::string::npos) << f.message;
  // Areas that underflow to 0 in float are refused the same way.
  std::vector<std::uint8_t> tiny = bytes;
  const float small = 1e-30f;
  for (int slot : {2, 3}) cpatch::detail::store_f32_le(small, tiny.data() + 4 + 4 * slot);
  EXPECT_EQ(cpatch::decode_patch<float>(tiny.data(), tiny.size()).status, cpatch::DecodeStatus::kInvalidValues);
}

// patch_decode_fuzz: an elliptic paraboloid with denormal curvatures
// (kx = 1.4e-42, ky = 2.9e-39) decoded in double but not in float: the
// same-sign test was kx * ky > 0, which underflows to 0 in float. A record
// that decodes in double must decode in float (encode()'s promise).
TEST(FuzzRegression, TinyCurvaturesOfTheSameSignAreElliptic) {
  const auto bytes = reproducer("patch_decode_fuzz", "crash_denormal_curvatures");
  const auto d = cpatch::decode_patch<double>(bytes.data(), bytes.size());
  const auto f = cpatch::decode_patch<float>(bytes.data(), bytes.size());
  ASSERT_TRUE(d.ok()) << d.message;
  ASSERT_TRUE(f.ok()) << f.message;
  EXPECT_EQ(f.patch.surface().type(), cpatch::SurfaceType::kEllipticParaboloid);
  EXPECT_NO_THROW(cpatch::Surface<float>::elliptic_paraboloid(1e-23f, 1e-23f));
  EXPECT_NO_THROW(cpatch::Surface<float>::hyperbolic_paraboloid(-1e-23f, 1e-23f));
  EXPECT_THROW(cpatch::Surface<float>::elliptic_paraboloid(-1e-23f, 1e-23f), std::invalid_argument);
  // The message prints the values readably.
  try {
    cpatch::Surface<float>::elliptic_paraboloid(-1e-23f, 1e-23f);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("kx=-1e-23"), std::string::npos) << e.what();
  }
}

// fit_fuzz (crash_float_moment_overflow, found by the clang build): a float
// fit threw std::invalid_argument out of fit_patch. Points whose weighted
// plane fit is fine can still have second moments beyond FLT_MAX in the
// plane (here one point 2e19 m along x, on the plane): the boundary got an
// inf or NaN size and the Bound refused it. Every bound type now ends
// kNumericalFailure with the reason.
TEST(FuzzRegression, BoundaryMomentsThatOverflowAreANumericalFailure) {
  EXPECT_FALSE(reproducer("fit_fuzz", "crash_float_moment_overflow").empty());  // replayed by the fuzz runs
  std::vector<cpatch::Vec3f> pts;
  for (int i = 0; i < 30; ++i) {
    pts.emplace_back(1e-3f * float(i % 6) - 2.5e-3f, 1e-3f * float(i / 6) - 2e-3f, 1.0f + 1e-4f * float(i % 3));
  }
  pts.emplace_back(2e19f, 0.0f, 1.0f);
  for (const cpatch::BoundType bound : {cpatch::BoundType::kCircle, cpatch::BoundType::kEllipse,
                                        cpatch::BoundType::kRectangle, cpatch::BoundType::kConvexQuad}) {
    cpatch::FitOptions o;
    o.surface_type = cpatch::SurfaceType::kPlane;
    o.bound_type = bound;
    cpatch::FitWorkspace<float> ws;
    const auto fit = [&] {
      return cpatch::fit_patch<float, float>(cpatch::Span<const cpatch::Vec3f>(pts.data(), pts.size()),
                                             cpatch::SensorModel(cpatch::DisparityRangeError::kinect()), o, ws);
    };
    cpatch::FitResult<float> r;
    ASSERT_NO_THROW(r = fit()) << cpatch::to_string(bound);
    EXPECT_EQ(r.status, cpatch::FitStatus::kNumericalFailure) << cpatch::to_string(bound) << ": " << r.message;
    EXPECT_NE(r.message.find("the fitted patch is invalid"), std::string::npos) << r.message;
  }
}

}  // namespace
