#include "cpatch/core/patch_encoding.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "support/test_helpers.hpp"

namespace cpatch {
namespace {

using testing::describe;

/// Every surface type with every bound it can carry, at assorted poses
/// (identity, a generic one, a half turn).
template <typename S>
std::vector<Patch<S>> encodable_patches() {
  const std::vector<RigidTransform<S>> poses = {
      RigidTransform<S>::identity(),
      RigidTransform<S>::from_rotation_vector(Vec3<S>(S(0.4), S(-0.3), S(1.1)), Vec3<S>(S(0.21), S(-0.13), S(0.97))),
      RigidTransform<S>::from_rotation_vector(Vec3<S>(S(0), kPi<S>, S(0)), Vec3<S>(S(-1.5), S(2.25), S(4.0)))};
  const std::vector<Surface<S>> surfaces = {
      Surface<S>::plane(),           Surface<S>::elliptic_paraboloid(S(10.3), S(25.7)), Surface<S>::hyperbolic_paraboloid(S(-12.1), S(20.9)),
      Surface<S>::cylindric_paraboloid(S(-30.5)), Surface<S>::circular_paraboloid(S(15.25)), Surface<S>::sphere(S(1) / S(3)),
      Surface<S>::circular_cylinder(S(-25.125))};
  const std::vector<Bound<S>> bounds = {Bound<S>::circle(S(0.021)), Bound<S>::ellipse(S(0.031), S(0.017)),
                                        Bound<S>::rectangle(S(0.025), S(0.0123))};
  std::vector<Patch<S>> patches;
  for (const auto& pose : poses) {
    for (const auto& s : surfaces) {
      for (const auto& b : bounds) patches.emplace_back(s, b, pose);
    }
    patches.emplace_back(Surface<S>::plane(), Bound<S>::convex_quad(S(0.03), S(0.02), S(0.015), S(0.025), S(1.2)), pose);
  }
  return patches;
}

/// Expects b to be a within float32 rounding. Tolerances: every slot is
/// rounded once to float32 (relative 2^-24 = 6e-8), so curvatures and
/// bound sizes within 1.2e-7 relative, apex positions within 1.2e-7
/// relative to |t|; the rotation goes through so3_log, float32 rounding of
/// r (|dr| <= 6e-8 |r| <= 2e-7) and so3_exp, so its matrix entries within
/// 1e-6.
template <typename A, typename B>
void expect_same_patch(const Patch<A>& a, const Patch<B>& b) {
  SCOPED_TRACE(describe(a));
  ASSERT_EQ(a.surface().type(), b.surface().type());
  ASSERT_EQ(a.bound().type(), b.bound().type());
  const auto rel = [](double x, double y) { return std::abs(x - y) <= 1.2e-7 * std::abs(x); };
  EXPECT_TRUE(rel(double(a.surface().kx()), double(b.surface().kx())));
  EXPECT_TRUE(rel(double(a.surface().ky()), double(b.surface().ky())));
  for (int i = 0; i < a.bound().param_count(); ++i) {
    EXPECT_TRUE(rel(double(a.bound().params()[i]), double(b.bound().params()[i]))) << "bound param " << i;
  }
  const Mat3d Ra = a.pose().rotation.template cast<double>(), Rb = b.pose().rotation.template cast<double>();
  EXPECT_LE((Ra - Rb).cwiseAbs().maxCoeff(), 1e-6);
  const Vec3d ta = a.pose().translation.template cast<double>(), tb = b.pose().translation.template cast<double>();
  EXPECT_LE((ta - tb).norm(), 1.2e-7 * ta.norm());
}

template <typename S>
class PatchEncoding : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(PatchEncoding, Scalars);

TYPED_TEST(PatchEncoding, RoundTripsEveryTypeIntoFloatAndDouble) {
  using S = TypeParam;
  for (const auto& patch : encodable_patches<S>()) {
    const EncodedPatch e = encode(patch);
    ASSERT_EQ(e.size, encoded_size(patch)) << describe(patch);
    const auto d = decode_patch<double>(e.data(), e.size);
    ASSERT_TRUE(d.ok()) << describe(patch) << ": " << d.message;
    EXPECT_TRUE(d.message.empty());
    EXPECT_EQ(d.bytes, e.size);
    expect_same_patch(patch, d.patch);
    const auto f = decode_patch<float>(e.data(), e.size);
    ASSERT_TRUE(f.ok()) << describe(patch) << ": " << f.message;
    expect_same_patch(patch, f.patch);
  }
}

TYPED_TEST(PatchEncoding, RecordSizes) {
  using S = TypeParam;
  EXPECT_EQ(encoded_size(BoundType::kCircle), 44u);
  EXPECT_EQ(encoded_size(BoundType::kEllipse), 44u);
  EXPECT_EQ(encoded_size(BoundType::kRectangle), 44u);
  EXPECT_EQ(encoded_size(BoundType::kConvexQuad), 48u);
  for (const auto& patch : encodable_patches<S>()) {
    const std::size_t n = encoded_size(patch);
    std::vector<std::uint8_t> buf(n + 8, 0xAB);
    EXPECT_EQ(encode(patch, buf.data(), n - 1), 0u) << describe(patch);
    EXPECT_EQ(buf[0], 0xAB) << "nothing written when the capacity is short";
    EXPECT_EQ(encode(patch, buf.data(), n), n);
    EXPECT_EQ(buf[n], 0xAB) << "nothing written past the record";
    EXPECT_EQ(encode(patch, nullptr, 100), 0u);
  }
}

TYPED_TEST(PatchEncoding, ByteLayoutIsLittleEndian) {
  using S = TypeParam;
  // Plane, circle r = 0.5, identity rotation, apex (1, 2, -3): every value
  // exact in float32, so the bytes are known.
  const Patch<S> patch(Surface<S>::plane(), Bound<S>::circle(S(0.5)),
                       RigidTransform<S>::from_rotation_vector(Vec3<S>::Zero(), Vec3<S>(S(1), S(2), S(-3))));
  const EncodedPatch e = encode(patch);
  ASSERT_EQ(e.size, 44u);
  const std::vector<std::uint8_t> expected = {
      1, 0, 0, 0,                                   // version, plane, circle, reserved
      0, 0, 0, 0,           0, 0, 0, 0,             // kx, ky
      0x00, 0x00, 0x00, 0x3F, 0, 0, 0, 0,           // b0 = 0.5, b1 = 0
      0, 0, 0, 0,           0, 0, 0, 0, 0, 0, 0, 0,  // r = 0
      0x00, 0x00, 0x80, 0x3F,                       // tx = 1
      0x00, 0x00, 0x00, 0x40,                       // ty = 2
      0x00, 0x00, 0x40, 0xC0};                      // tz = -3
  EXPECT_EQ(std::vector<std::uint8_t>(e.begin(), e.end()), expected);
  // A quad puts d3, d4 in the curvature slots and gamma last.
  const Patch<S> quad(Surface<S>::plane(), Bound<S>::convex_quad(S(1), S(2), S(0.5), S(0.25), S(1.5)), RigidTransform<S>());
  const EncodedPatch q = encode(quad);
  ASSERT_EQ(q.size, 48u);
  EXPECT_EQ(q.bytes[2], static_cast<std::uint8_t>(BoundType::kConvexQuad));
  const auto slot = [&](int i) { return detail::load_f32_le(q.data() + 4 + 4 * i); };
  EXPECT_EQ(slot(0), 0.5f);
  EXPECT_EQ(slot(1), 0.25f);
  EXPECT_EQ(slot(2), 1.0f);
  EXPECT_EQ(slot(3), 2.0f);
  EXPECT_EQ(slot(10), 1.5f);
}

TYPED_TEST(PatchEncoding, RotationsNearAHalfTurnRoundTrip) {
  using S = TypeParam;
  const Vec3<S> axis = Vec3<S>(S(0.3), S(-0.5), S(0.8)).normalized();
  for (const double angle : {0.0, 1e-9, 1.0, 3.14159, 3.1415926, kPi<double>}) {
    const Patch<S> patch(Surface<S>::sphere(S(20)), Bound<S>::circle(S(0.02)),
                         RigidTransform<S>::from_rotation_vector(axis * S(angle), Vec3<S>(S(0), S(0), S(1))));
    const EncodedPatch e = encode(patch);
    ASSERT_GT(e.size, 0u) << angle;
    const auto d = decode_patch<S>(e.data(), e.size);
    ASSERT_TRUE(d.ok()) << angle << ": " << d.message;
    expect_same_patch(patch, d.patch);
  }
}

TYPED_TEST(PatchEncoding, EncodeRefusesValuesFloatCannotCarry) {
  using S = TypeParam;
  // An elliptic paraboloid whose curvature underflows float32 to 0 would
  // decode as an invalid type; a translation beyond float's range as Inf.
  if (sizeof(S) == 8) {
    const Patch<S> tiny(Surface<S>::elliptic_paraboloid(S(1e-50), S(2)), Bound<S>::circle(S(0.02)), {});
    EXPECT_EQ(encode(tiny).size, 0u);
    const Patch<S> far(Surface<S>::plane(), Bound<S>::circle(S(0.02)),
                       RigidTransform<S>::from_rotation_vector(Vec3<S>::Zero(), Vec3<S>(S(1e39), S(0), S(0))));
    EXPECT_EQ(encode(far).size, 0u);
  }
  // A quad angle one ulp below pi: in double it rounds to float's pi,
  // which is above pi, so the record would be invalid; in float it stays.
  const Patch<S> flat(Surface<S>::plane(), Bound<S>::convex_quad(S(1), S(1), S(1), S(1), std::nextafter(kPi<S>, S(0))), {});
  const EncodedPatch e = encode(flat);
  if (sizeof(S) == 8) {
    EXPECT_EQ(e.size, 0u);
  } else {
    ASSERT_EQ(e.size, 48u);
    EXPECT_TRUE(decode_patch<double>(e.data(), e.size).ok());
    EXPECT_TRUE(decode_patch<float>(e.data(), e.size).ok());
  }
}

// ---- Decoding untrusted bytes ---------------------------------------------

EncodedPatch sample_record(BoundType bound = BoundType::kEllipse) {
  const auto pose = RigidTransformd::from_rotation_vector(Vec3d(0.4, -0.3, 1.1), Vec3d(0.2, -0.1, 0.9));
  if (bound == BoundType::kConvexQuad) {
    return encode(Patchd(Surface<double>::plane(), Bound<double>::convex_quad(0.03, 0.02, 0.015, 0.025, 1.2), pose));
  }
  return encode(Patchd(Surface<double>::elliptic_paraboloid(10, 25), Bound<double>::ellipse(0.03, 0.02), pose));
}

TEST(PatchDecoding, TruncatedInput) {
  for (const BoundType bt : {BoundType::kEllipse, BoundType::kConvexQuad}) {
    const EncodedPatch e = sample_record(bt);
    for (std::size_t n = 0; n < e.size; ++n) {
      const auto d = decode_patch<double>(e.data(), n);
      EXPECT_EQ(d.status, DecodeStatus::kTruncated) << n;
      EXPECT_FALSE(d.message.empty());
    }
    EXPECT_TRUE(decode_patch<double>(e.data(), e.size).ok());
  }
  EXPECT_EQ(decode_patch<double>(nullptr, 0).status, DecodeStatus::kTruncated);
  EXPECT_EQ(decode_patch<float>(nullptr, 44).status, DecodeStatus::kTruncated);
}

TEST(PatchDecoding, TrailingBytesAreLeftForTheNextRecord) {
  const EncodedPatch a = sample_record(BoundType::kConvexQuad), b = sample_record(BoundType::kEllipse);
  std::vector<std::uint8_t> stream(a.begin(), a.end());
  stream.insert(stream.end(), b.begin(), b.end());
  const auto first = decode_patch<double>(stream.data(), stream.size());
  ASSERT_TRUE(first.ok());
  EXPECT_EQ(first.bytes, 48u);
  const auto second = decode_patch<double>(stream.data() + first.bytes, stream.size() - first.bytes);
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(second.patch.bound().type(), BoundType::kEllipse);
}

TEST(PatchDecoding, EveryValueOfEveryHeaderByte) {
  const EncodedPatch good = sample_record();
  for (int byte = 0; byte < 4; ++byte) {
    for (int value = 0; value < 256; ++value) {
      EncodedPatch e = good;
      e.bytes[byte] = static_cast<std::uint8_t>(value);
      const auto d = decode_patch<double>(e.data(), e.size);
      const bool original = value == good.bytes[byte];
      SCOPED_TRACE(::testing::Message() << "byte " << byte << " = " << value);
      if (original) {
        EXPECT_TRUE(d.ok());
        continue;
      }
      EXPECT_EQ(d.message.empty(), d.ok());
      switch (byte) {
        case 0:
        case 3: EXPECT_EQ(d.status, DecodeStatus::kBadVersion); break;
        case 1:  // another surface type: the elliptic curvatures break its invariants
          EXPECT_EQ(d.status, value < kSurfaceTypeCount ? DecodeStatus::kInvalidValues : DecodeStatus::kBadType);
          break;
        case 2:
          if (value >= kBoundTypeCount || value == static_cast<int>(BoundType::kConvexQuad)) {
            EXPECT_EQ(d.status, DecodeStatus::kBadType);  // unknown, or a quad on a paraboloid
          } else if (value == static_cast<int>(BoundType::kCircle)) {
            EXPECT_EQ(d.status, DecodeStatus::kInvalidValues);  // b1 != 0
          } else {
            EXPECT_TRUE(d.ok());  // an ellipse record read as a rectangle is a valid rectangle
          }
          break;
      }
    }
  }
}

TEST(PatchDecoding, NonFiniteSlots) {
  for (const BoundType bt : {BoundType::kEllipse, BoundType::kConvexQuad}) {
    const EncodedPatch good = sample_record(bt);
    const int slots = static_cast<int>((good.size - 4) / 4);
    for (int i = 0; i < slots; ++i) {
      for (const float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                              -std::numeric_limits<float>::infinity(), std::numeric_limits<float>::signaling_NaN()}) {
        EncodedPatch e = good;
        detail::store_f32_le(bad, e.bytes.data() + 4 + 4 * i);
        const auto d = decode_patch<double>(e.data(), e.size);
        EXPECT_EQ(d.status, DecodeStatus::kInvalidValues) << "slot " << i;
        EXPECT_NE(d.message.find("not finite"), std::string::npos) << d.message;
      }
    }
  }
}

TEST(PatchDecoding, InvalidValues) {
  const auto with_slot = [](const EncodedPatch& base, int slot, float v) {
    EncodedPatch e = base;
    detail::store_f32_le(v, e.bytes.data() + 4 + 4 * slot);
    return e;
  };
  const auto status = [](const EncodedPatch& e) { return decode_patch<double>(e.data(), e.size).status; };
  const EncodedPatch ellipse = sample_record(BoundType::kEllipse), quad = sample_record(BoundType::kConvexQuad);
  EXPECT_EQ(status(with_slot(ellipse, 2, 0.0f)), DecodeStatus::kInvalidValues);    // rx = 0
  EXPECT_EQ(status(with_slot(ellipse, 3, -0.01f)), DecodeStatus::kInvalidValues);  // ry < 0
  EXPECT_EQ(status(with_slot(ellipse, 1, -25.0f)), DecodeStatus::kInvalidValues);  // elliptic with kx ky < 0
  EXPECT_EQ(status(with_slot(ellipse, 4, 4.0f)), DecodeStatus::kInvalidValues);    // |r| > pi
  EXPECT_EQ(status(with_slot(quad, 10, 0.0f)), DecodeStatus::kInvalidValues);      // gamma = 0
  EXPECT_EQ(status(with_slot(quad, 10, 3.2f)), DecodeStatus::kInvalidValues);      // gamma > pi
  EXPECT_EQ(status(with_slot(quad, 0, -1.0f)), DecodeStatus::kInvalidValues);      // d3 < 0
  // Type invariants: a circle's b1 must be 0, a sphere's kx = ky, a plane's k = 0.
  EncodedPatch circle = ellipse;
  circle.bytes[2] = static_cast<std::uint8_t>(BoundType::kCircle);
  EXPECT_EQ(status(circle), DecodeStatus::kInvalidValues);
  EXPECT_EQ(status(with_slot(circle, 3, 0.0f)), DecodeStatus::kOk);
  EncodedPatch sphere = ellipse;
  sphere.bytes[1] = static_cast<std::uint8_t>(SurfaceType::kSphere);
  EXPECT_EQ(status(sphere), DecodeStatus::kInvalidValues);
  EXPECT_EQ(status(with_slot(sphere, 1, 10.0f)), DecodeStatus::kOk);
  EncodedPatch plane = ellipse;
  plane.bytes[1] = static_cast<std::uint8_t>(SurfaceType::kPlane);
  EXPECT_EQ(status(plane), DecodeStatus::kInvalidValues);
  EXPECT_EQ(status(with_slot(with_slot(plane, 0, -0.0f), 1, 0.0f)), DecodeStatus::kOk);
}

TEST(PatchDecoding, RandomBytesNeverCrashAndAlwaysReportAStatus) {
  // Thousands of arbitrary buffers (and of valid records with random bytes
  // changed): every call returns one of the statuses; a kOk patch is a
  // valid patch that re-encodes to a record of its types.
  std::mt19937 rng(99);
  std::uniform_int_distribution<int> byte(0, 255), length(0, 64), count(1, 6);
  std::set<DecodeStatus> seen;
  const EncodedPatch good = sample_record();
  for (int n = 0; n < 40000; ++n) {
    std::vector<std::uint8_t> buf;
    if (n % 2 == 0) {
      buf.resize(static_cast<std::size_t>(length(rng)));
      for (auto& b : buf) b = static_cast<std::uint8_t>(byte(rng));
      if (n % 8 == 0 && buf.size() >= 4) buf[0] = 1, buf[3] = 0;  // get past the version check
      if (n % 16 == 0 && buf.size() >= 4) buf[1] %= kSurfaceTypeCount, buf[2] %= kBoundTypeCount;
    } else {
      buf.assign(good.begin(), good.end());
      for (int c = count(rng); c > 0; --c) buf[static_cast<std::size_t>(byte(rng)) % buf.size()] = static_cast<std::uint8_t>(byte(rng));
    }
    const auto d = decode_patch<double>(buf.empty() ? nullptr : buf.data(), buf.size());
    seen.insert(d.status);
    ASSERT_LE(static_cast<int>(d.status), static_cast<int>(DecodeStatus::kInvalidValues));
    if (d.ok()) {
      EXPECT_EQ(d.bytes, encoded_size(d.patch));
      const EncodedPatch again = encode(d.patch);
      ASSERT_EQ(again.size, d.bytes);
      EXPECT_EQ(again.bytes[1], buf[1]);
      EXPECT_EQ(again.bytes[2], buf[2]);
    } else {
      EXPECT_FALSE(d.message.empty());
    }
    (void)decode_patch<float>(buf.empty() ? nullptr : buf.data(), buf.size());
  }
  EXPECT_EQ(seen.size(), 5u);  // every status was reached
}

TEST(PatchDecoding, StatusNames) {
  EXPECT_STREQ(to_string(DecodeStatus::kOk), "ok");
  EXPECT_STREQ(to_string(DecodeStatus::kTruncated), "truncated");
  EXPECT_STREQ(to_string(DecodeStatus::kBadVersion), "bad_version");
  EXPECT_STREQ(to_string(DecodeStatus::kBadType), "bad_type");
  EXPECT_STREQ(to_string(DecodeStatus::kInvalidValues), "invalid_values");
}

}  // namespace
}  // namespace cpatch
