#pragma once
/// \file
/// A small deterministic random generator (SplitMix64) for seeds and RANSAC:
/// the same seed gives the same sequence on every platform and standard
/// library, which std::uniform_int_distribution does not promise.

#include <cstdint>

namespace cpatch::detail {

class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}

  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, n) for n >= 1 (Lemire's multiply-shift; the bias is below
  /// 2^-32 for the sizes used here, n < 2^32).
  std::uint32_t below(std::uint32_t n) {
    return static_cast<std::uint32_t>(((next() >> 32) * std::uint64_t(n)) >> 32);
  }
  /// Uniform in [0, 1).
  double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }

 private:
  std::uint64_t state_;
};

}  // namespace cpatch::detail
