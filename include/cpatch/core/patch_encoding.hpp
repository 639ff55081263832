#pragma once
/// \file
/// A compact binary record of a patch for transport (messages, logs, files).
///
/// Layout, little-endian, IEEE-754 binary32, no padding:
///
/// | bytes  | field                                                       |
/// |--------|-------------------------------------------------------------|
/// | 0      | version, kPatchEncodingVersion (1)                          |
/// | 1      | SurfaceType                                                 |
/// | 2      | BoundType                                                   |
/// | 3      | reserved, 0                                                 |
/// | 4-43   | ten float32 slots [kx, ky, b0, b1, rx, ry, rz, tx, ty, tz]  |
/// | 44-47  | quads only: float32 gamma                                   |
///
/// - kx, ky: Surface::kx(), ky() [1/m] (a sphere stores k in both, the
///   cylinders 0 and k, a plane 0 and 0);
/// - b0, b1: the bound's first two parameters [m] (circle: r and 0;
///   ellipse: rx, ry; rectangle: hx, hy);
/// - r: the rotation vector of T_sensor_patch (so3_log, |r| <= pi) [rad];
/// - t: the apex in the sensor frame [m].
///
/// A convex quad needs five bound numbers and only bounds planes, whose
/// curvature slots are free (a plane + quad patch has 11 degrees of
/// freedom, bound.hpp): its record carries d1, d2 in b0, b1, d3, d4 in kx,
/// ky, and gamma [rad] in an eleventh float after the ten, 48 bytes in all;
/// every other record is 44 bytes (encoded_size()).
///
/// Decoding never trusts the bytes: every failure (short input, unknown
/// version or type, NaN/Inf, sizes <= 0, broken type invariants) comes back
/// as a DecodeStatus with a message, never as an exception, a crash or an
/// invalid Patch.

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "cpatch/core/bound.hpp"
#include "cpatch/core/patch.hpp"
#include "cpatch/core/so3.hpp"
#include "cpatch/core/surface.hpp"

namespace cpatch {

static_assert(std::numeric_limits<float>::is_iec559 && sizeof(float) == 4, "the patch record needs IEEE-754 binary32");

constexpr std::uint8_t kPatchEncodingVersion = 1;
constexpr std::size_t kPatchRecordHeaderSize = 4;
constexpr std::size_t kPatchRecordSize = 44;      ///< header + 10 float32
constexpr std::size_t kQuadPatchRecordSize = 48;  ///< header + 11 float32 (gamma last)
constexpr std::size_t kMaxPatchRecordSize = kQuadPatchRecordSize;

/// Bytes of the record of a patch with this bound type.
constexpr std::size_t encoded_size(BoundType bound) {
  return bound == BoundType::kConvexQuad ? kQuadPatchRecordSize : kPatchRecordSize;
}
template <typename S>
std::size_t encoded_size(const Patch<S>& patch) {
  return encoded_size(patch.bound().type());
}

namespace detail {

/// The float32 slots of a record, in layout order (gamma last, quads only).
using PatchSlots = std::array<float, 11>;

inline void store_f32_le(float v, std::uint8_t* out) {
  std::uint32_t u;
  std::memcpy(&u, &v, sizeof u);
  for (int i = 0; i < 4; ++i) out[i] = static_cast<std::uint8_t>(u >> (8 * i));
}
inline float load_f32_le(const std::uint8_t* in) {
  std::uint32_t u = 0;
  for (int i = 0; i < 4; ++i) u |= static_cast<std::uint32_t>(in[i]) << (8 * i);
  float v;
  std::memcpy(&v, &u, sizeof v);
  return v;
}

/// The slots of a patch, rounded to float32.
template <typename S>
PatchSlots patch_slots(const Patch<S>& patch) {
  const auto& b = patch.bound().params();
  const Vec3<S> r = patch.pose().rotation_vector();
  const Vec3<S>& t = patch.pose().translation;
  const bool quad = patch.bound().type() == BoundType::kConvexQuad;
  PatchSlots v{};
  v[0] = static_cast<float>(quad ? b[2] : patch.surface().kx());
  v[1] = static_cast<float>(quad ? b[3] : patch.surface().ky());
  v[2] = static_cast<float>(b[0]);
  v[3] = static_cast<float>(patch.bound().type() == BoundType::kCircle ? S(0) : b[1]);
  for (int i = 0; i < 3; ++i) {
    v[4 + i] = static_cast<float>(r[i]);
    v[7 + i] = static_cast<float>(t[i]);
  }
  v[10] = static_cast<float>(quad ? b[4] : S(0));
  return v;
}

/// Builds the patch of a record's types and slots; false and `why` when
/// they do not make a valid patch. Throws nothing but std::bad_alloc.
template <typename S>
bool patch_from_slots(SurfaceType st, BoundType bt, const PatchSlots& v, std::size_t count, Patch<S>& patch,
                      std::string& why) {
  for (std::size_t i = 0; i < count; ++i) {
    if (!std::isfinite(v[i])) {
      why = "slot " + std::to_string(i) + " is not finite";
      return false;
    }
  }
  const bool quad = bt == BoundType::kConvexQuad;
  if (bt == BoundType::kCircle && v[3] != 0.0f) {
    why = "a circle record needs b1 = 0, got " + std::to_string(v[3]);
    return false;
  }
  const Vec3<S> r = Vec3<S>(S(v[4]), S(v[5]), S(v[6])), t = Vec3<S>(S(v[7]), S(v[8]), S(v[9]));
  // |r| <= pi, with room for pi itself rounded up to float.
  if (!(r.norm() <= kPi<S> * S(1 + 1e-6))) {
    why = "rotation vector norm " + std::to_string(double(r.norm())) + " exceeds pi";
    return false;
  }
  try {
    const Surface<S> surface = quad ? Surface<S>::plane() : Surface<S>::make(st, S(v[0]), S(v[1]));
    const typename Bound<S>::Params bp =
        quad ? typename Bound<S>::Params{S(v[2]), S(v[3]), S(v[0]), S(v[1]), S(v[10])}
             : typename Bound<S>::Params{S(v[2]), S(v[3]), S(0), S(0), S(0)};
    // Sizes whose area over- or underflows float32 (e.g. a 3e38 m axis) are
    // not a patch: its area, coverage and containment tests would be inf or 0.
    const Bound<float> bf = Bound<float>::make(
        bt, quad ? Bound<float>::Params{v[2], v[3], v[0], v[1], v[10]} : Bound<float>::Params{v[2], v[3], 0, 0, 0});
    if (!(std::isfinite(bf.area()) && bf.area() > 0.0f)) {
      why = "bound area " + std::to_string(double(bf.area())) + " m^2 is outside the float32 range";
      return false;
    }
    patch = Patch<S>(surface, Bound<S>::make(bt, bp), RigidTransform<S>::from_rotation_vector(r, t));
  } catch (const std::invalid_argument& e) {
    why = e.what();
    return false;
  }
  return true;
}

}  // namespace detail

/// Writes the record of `patch` to out[0 .. encoded_size(patch)).
/// Returns the bytes written: encoded_size(patch), or 0 (nothing written)
/// when capacity is smaller, or when the patch does not survive rounding to
/// float32 (a value beyond its range, or an invariant lost, e.g. a
/// curvature that underflows to 0 or a quad angle that rounds to pi), so
/// that every record encode() writes decodes with kOk.
/// Precision: float32 rounding, so a relative 6e-8 on each slot.
template <typename S>
std::size_t encode(const Patch<S>& patch, std::uint8_t* out, std::size_t capacity) {
  const std::size_t size = encoded_size(patch);
  if (out == nullptr || capacity < size) return 0;
  const detail::PatchSlots v = detail::patch_slots(patch);
  // Validated in double, the stricter (pi rounds up in float): a record
  // that decodes in double decodes in float too.
  Patch<double> check;
  std::string why;
  if (!detail::patch_from_slots(patch.surface().type(), patch.bound().type(), v, (size - kPatchRecordHeaderSize) / 4,
                                check, why)) {
    return 0;
  }
  out[0] = kPatchEncodingVersion;
  out[1] = static_cast<std::uint8_t>(patch.surface().type());
  out[2] = static_cast<std::uint8_t>(patch.bound().type());
  out[3] = 0;
  for (std::size_t i = 0; i < (size - kPatchRecordHeaderSize) / 4; ++i) {
    detail::store_f32_le(v[i], out + kPatchRecordHeaderSize + 4 * i);
  }
  return size;
}

/// A record in a fixed buffer: bytes[0 .. size) (size 0: encoding failed).
struct EncodedPatch {
  std::array<std::uint8_t, kMaxPatchRecordSize> bytes{};
  std::size_t size = 0;

  const std::uint8_t* data() const { return bytes.data(); }
  const std::uint8_t* begin() const { return bytes.data(); }
  const std::uint8_t* end() const { return bytes.data() + size; }
};

/// encode() into an EncodedPatch (44 bytes, 48 for a quad; 0 on failure).
template <typename S>
EncodedPatch encode(const Patch<S>& patch) {
  EncodedPatch e;
  e.size = encode(patch, e.bytes.data(), e.bytes.size());
  return e;
}

enum class DecodeStatus : std::uint8_t {
  kOk = 0,
  kTruncated,      ///< fewer bytes than the header or than the record's size
  kBadVersion,     ///< version byte != kPatchEncodingVersion or reserved byte != 0
  kBadType,        ///< unknown surface or bound type, or a quad on a curved surface
  kInvalidValues,  ///< NaN/Inf, sizes <= 0 or with an area beyond float32, |r| > pi, or a broken type invariant
};

inline const char* to_string(DecodeStatus s) {
  switch (s) {
    case DecodeStatus::kOk: return "ok";
    case DecodeStatus::kTruncated: return "truncated";
    case DecodeStatus::kBadVersion: return "bad_version";
    case DecodeStatus::kBadType: return "bad_type";
    case DecodeStatus::kInvalidValues: return "invalid_values";
  }
  return "unknown";
}

template <typename S>
struct DecodeResult {
  DecodeStatus status = DecodeStatus::kTruncated;
  std::string message;    ///< one line naming the problem; empty for kOk
  Patch<S> patch;         ///< the decoded patch (kOk), else a default Patch
  std::size_t bytes = 0;  ///< bytes of the record (kOk): the next record starts there

  bool ok() const { return status == DecodeStatus::kOk; }
};

namespace detail {

template <typename S>
DecodeResult<S> decode_failure(DecodeStatus status, std::string message) {
  DecodeResult<S> r;
  r.status = status;
  r.message = std::move(message);
  return r;
}

/// The header checks; kOk and the record size when they pass.
inline DecodeStatus check_header(const std::uint8_t* data, std::size_t size, std::size_t& record, std::string& why) {
  if (data == nullptr || size < kPatchRecordHeaderSize) {
    why = "patch record needs at least " + std::to_string(kPatchRecordHeaderSize) + " bytes, got " + std::to_string(size);
    return DecodeStatus::kTruncated;
  }
  if (data[0] != kPatchEncodingVersion || data[3] != 0) {
    why = data[0] != kPatchEncodingVersion ? "patch record version " + std::to_string(data[0]) + ", expected " +
                                                 std::to_string(kPatchEncodingVersion)
                                           : "patch record reserved byte " + std::to_string(data[3]) + ", expected 0";
    return DecodeStatus::kBadVersion;
  }
  if (data[1] >= kSurfaceTypeCount || data[2] >= kBoundTypeCount) {
    why = "unknown " + std::string(data[1] >= kSurfaceTypeCount ? "surface type " + std::to_string(data[1])
                                                                : "bound type " + std::to_string(data[2]));
    return DecodeStatus::kBadType;
  }
  const auto st = static_cast<SurfaceType>(data[1]);
  const auto bt = static_cast<BoundType>(data[2]);
  if (bt == BoundType::kConvexQuad && st != SurfaceType::kPlane) {
    why = std::string("a quad bound needs a plane surface, got ") + to_string(st);
    return DecodeStatus::kBadType;
  }
  record = encoded_size(bt);
  if (size < record) {
    why = std::string(to_string(bt)) + " patch record needs " + std::to_string(record) + " bytes, got " +
          std::to_string(size);
    return DecodeStatus::kTruncated;
  }
  return DecodeStatus::kOk;
}

}  // namespace detail

/// Decodes the record at data[0 .. size) (extra bytes after it are left
/// alone: DecodeResult::bytes says where it ends). Never throws (but for
/// std::bad_alloc from the message) and reads no byte past data + size, for
/// any input, null included.
template <typename S = double>
DecodeResult<S> decode_patch(const std::uint8_t* data, std::size_t size) {
  std::size_t record = 0;
  std::string why;
  const DecodeStatus header = detail::check_header(data, size, record, why);
  if (header != DecodeStatus::kOk) return detail::decode_failure<S>(header, std::move(why));
  const std::size_t count = (record - kPatchRecordHeaderSize) / 4;
  detail::PatchSlots v{};
  for (std::size_t i = 0; i < count; ++i) v[i] = detail::load_f32_le(data + kPatchRecordHeaderSize + 4 * i);
  DecodeResult<S> r;
  if (!detail::patch_from_slots(static_cast<SurfaceType>(data[1]), static_cast<BoundType>(data[2]), v, count, r.patch,
                                why)) {
    return detail::decode_failure<S>(DecodeStatus::kInvalidValues, std::move(why));
  }
  r.status = DecodeStatus::kOk;
  r.bytes = record;
  return r;
}

}  // namespace cpatch
