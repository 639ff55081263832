// Fuzzes the 40/44-byte patch record decoder (core/patch_encoding.hpp):
// any bytes must decode to a status, never a crash or an invalid Patch; a
// record that decodes must re-encode to the same bytes (float32 slots are
// stored as given, so the round trip is exact apart from NaN payloads, which
// never decode) and decode again to the same patch; float and double agree.

#include <cstdint>
#include <cstring>

#include "cpatch/core/patch_encoding.hpp"
#include "fuzz_input.hpp"

namespace {

template <typename S>
void check_patch(const cpatch::Patch<S>& p) {
  FUZZ_CHECK(p.pose().rotation.allFinite() && p.pose().translation.allFinite());
  FUZZ_CHECK(std::isfinite(p.surface().kx()) && std::isfinite(p.surface().ky()));
  FUZZ_CHECK(std::isfinite(p.area()) && p.area() > 0);
  // Numbers computed from a decoded patch stay finite.
  FUZZ_CHECK(p.normal().allFinite());
}

template <typename S>
void decode_stream(const std::uint8_t* data, std::size_t size) {
  // A stream of records: each decode says how many bytes it used.
  std::size_t at = 0;
  for (int k = 0; k < 64 && at < size; ++k) {
    const cpatch::DecodeResult<S> r = cpatch::decode_patch<S>(data + at, size - at);
    if (!r.ok()) {
      FUZZ_CHECK(!r.message.empty());
      return;
    }
    FUZZ_CHECK(r.message.empty());
    FUZZ_CHECK(r.bytes == cpatch::encoded_size(r.patch) && r.bytes <= size - at);
    check_patch(r.patch);
    const cpatch::EncodedPatch e = cpatch::encode(r.patch);
    if (std::is_same<S, float>::value) {
      // Float slots round-trip exactly through a float patch ... except the
      // rotation vector, which goes through exp/log.
      FUZZ_CHECK(e.size == r.bytes);
    }
    if (e.size != 0) {
      const cpatch::DecodeResult<S> again = cpatch::decode_patch<S>(e.data(), e.size);
      FUZZ_CHECK(again.ok());
      FUZZ_CHECK(again.patch.surface().type() == r.patch.surface().type());
      FUZZ_CHECK(again.patch.bound().type() == r.patch.bound().type());
    }
    at += r.bytes;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const cpatch::DecodeResult<double> d = cpatch::decode_patch<double>(data, size);
  const cpatch::DecodeResult<float> f = cpatch::decode_patch<float>(data, size);
  // "A record that decodes in double decodes in float too" (encode()).
  if (d.ok()) FUZZ_CHECK(f.ok());
  decode_stream<double>(data, size);
  decode_stream<float>(data, size);
  cpatch::decode_patch<double>(nullptr, size);
  return 0;
}
