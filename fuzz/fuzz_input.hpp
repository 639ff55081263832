#pragma once
/// \file
/// Reads typed values off a fuzzer's byte string (a small FuzzedDataProvider
/// that also builds under g++), and FUZZ_CHECK for the targets' invariants.
/// Past the end every read returns zeros, so any byte string is an input.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

/// Aborts (the fuzzer then saves the input) when an invariant breaks.
#define FUZZ_CHECK(cond)                                                                   \
  do {                                                                                     \
    if (!(cond)) {                                                                         \
      std::fprintf(stderr, "%s:%d: FUZZ_CHECK(%s) failed\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                        \
    }                                                                                      \
  } while (0)

namespace cpatch::fuzz {

class FuzzInput {
 public:
  FuzzInput(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  std::size_t remaining() const { return size_ - pos_; }
  bool empty() const { return pos_ >= size_; }

  std::uint8_t u8() { return pos_ < size_ ? data_[pos_++] : 0; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(u8() | (u8() << 8)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(u16()) | (static_cast<std::uint32_t>(u16()) << 16); }
  /// An integer in [lo, hi].
  int range(int lo, int hi) { return lo + static_cast<int>(u32() % static_cast<std::uint32_t>(hi - lo + 1)); }
  bool boolean() { return (u8() & 1) != 0; }
  /// The raw bit pattern of a float: any value, NaN and Inf included.
  float raw_float() {
    const std::uint32_t u = u32();
    float f;
    std::memcpy(&f, &u, sizeof f);
    return f;
  }
  /// A float in [lo, hi] (256 steps).
  float unit_range(float lo, float hi) { return lo + (hi - lo) * static_cast<float>(u8()) / 255.0f; }
  /// Mostly ordinary values in [lo, hi], sometimes a hostile one: NaN, +-Inf,
  /// huge, tiny, denormal, zero, or any bit pattern.
  float hostile_float(float lo, float hi) {
    const std::uint8_t sel = u8();
    if (sel < 200) return lo + (hi - lo) * static_cast<float>(u16()) / 65535.0f;
    switch (sel % 9) {
      case 0: return std::numeric_limits<float>::quiet_NaN();
      case 1: return std::numeric_limits<float>::infinity();
      case 2: return -std::numeric_limits<float>::infinity();
      case 3: return 3e38f;
      case 4: return -1e30f;
      case 5: return 1e-30f;
      case 6: return std::numeric_limits<float>::denorm_min();
      case 7: return 0.0f;
      default: return raw_float();
    }
  }
  std::string rest_as_string() {
    std::string s(reinterpret_cast<const char*>(data_ + pos_), remaining());
    pos_ = size_;
    return s;
  }
  const std::uint8_t* rest(std::size_t* n) {
    *n = remaining();
    const std::uint8_t* p = data_ + pos_;
    pos_ = size_;
    return p;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

}  // namespace cpatch::fuzz
