#pragma once
/// \file
/// The simulator's random numbers: std::mt19937_64 (whose output sequence the
/// C++ standard fixes) with distributions written here, because the standard
/// library's distributions (std::normal_distribution, even
/// std::uniform_real_distribution) are implementation-defined and differ
/// between libstdc++, libc++ and MSVC.
///
/// Every variate is computed with +, -, *, /, sqrt, rounding and
/// frexp/ldexp only (the logarithm and exponential the normal variates need
/// are series written below), which IEEE-754 specifies exactly, so a seed
/// gives the same numbers on every standard library. Caveat: a compiler that contracts a*b+c into one fused
/// multiply-add (GCC with -ffp-contract=fast and an FMA target, e.g.
/// -march=native) may change the last bit; builds with the same flags agree.

#include <cmath>
#include <cstdint>
#include <random>

namespace cpatch::sim {

namespace detail {
/// Natural logarithm of x > 0 (finite) with +, *, / and frexp only: x = m 2^e
/// with m in [sqrt(1/2), sqrt(2)), log m = 2 atanh(s), s = (m - 1) / (m + 1),
/// |s| <= 0.172, summed to s^25 (remainder below 1e-18 relative).
inline double portable_log(double x) {
  int e = 0;
  double m = std::frexp(x, &e);  // m in [0.5, 1)
  if (m < 0.70710678118654752440) {
    m *= 2.0;
    --e;
  }
  const double s = (m - 1.0) / (m + 1.0);
  const double s2 = s * s;
  // 1 + s^2/3 + s^4/5 + ... + s^24/25, Horner in s^2.
  double sum = 1.0 / 25.0;
  for (int k = 23; k >= 1; k -= 2) sum = sum * s2 + 1.0 / k;
  const double log_m = 2.0 * s * sum;
  // ln 2 split into a head exact in double times e (|e| < 1100) and a tail.
  constexpr double kLn2Hi = 6.93147180369123816490e-01;
  constexpr double kLn2Lo = 1.90821492927058770002e-10;
  return e * kLn2Hi + (log_m + e * kLn2Lo);
}

/// e^x for x <= 0 (finite) with +, *, / and ldexp only: x = k ln 2 + r,
/// |r| <= ln 2 / 2, e^r by its Taylor series to r^18 (remainder < 1e-20).
inline double portable_exp_nonpositive(double x) {
  if (x < -745.0) return 0.0;
  constexpr double kLn2Hi = 6.93147180369123816490e-01;
  constexpr double kLn2Lo = 1.90821492927058770002e-10;
  constexpr double kInvLn2 = 1.44269504088896338700;
  // 1 / n! for n = 0 .. 18, for Horner's rule without divisions.
  constexpr double kInvFactorial[19] = {
      1.0, 1.0, 1.0 / 2, 1.0 / 6, 1.0 / 24, 1.0 / 120, 1.0 / 720, 1.0 / 5040, 1.0 / 40320, 1.0 / 362880,
      1.0 / 3628800, 1.0 / 39916800, 1.0 / 479001600, 1.0 / 6227020800.0, 1.0 / 87178291200.0,
      1.0 / 1307674368000.0, 1.0 / 20922789888000.0, 1.0 / 355687428096000.0, 1.0 / 6402373705728000.0};
  const double kf = std::nearbyint(x * kInvLn2);
  const double r = (x - kf * kLn2Hi) - kf * kLn2Lo;
  double sum = kInvFactorial[18];
  for (int n = 17; n >= 0; --n) sum = sum * r + kInvFactorial[n];
  return std::ldexp(sum, static_cast<int>(kf));
}

/// Tables of the 128-layer ziggurat for the standard normal (Marsaglia and
/// Tsang 2000, with Doornik's 2005 layout), built once with the portable
/// functions above so they are identical everywhere.
struct ZigguratTables {
  static constexpr int kLayers = 128;
  static constexpr double kR = 3.442619855899;          // start of the tail
  static constexpr double kV = 9.91256303526217e-3;     // area of each layer
  double x[kLayers + 1];
  double f[kLayers + 1];  // the density exp(-x^2 / 2) at x[i]
  double ratio[kLayers];  // x[i + 1] / x[i]

  ZigguratTables() {
    double density = portable_exp_nonpositive(-0.5 * kR * kR);
    x[0] = kV / density;  // the base layer, tail included, as a wider box
    x[1] = kR;
    x[kLayers] = 0.0;
    for (int i = 2; i < kLayers; ++i) {
      x[i] = std::sqrt(-2.0 * portable_log(kV / x[i - 1] + density));
      density = portable_exp_nonpositive(-0.5 * x[i] * x[i]);
    }
    for (int i = 0; i < kLayers; ++i) ratio[i] = x[i + 1] / x[i];
    for (int i = 0; i <= kLayers; ++i) f[i] = portable_exp_nonpositive(-0.5 * x[i] * x[i]);
  }
  static const ZigguratTables& get() {
    static const ZigguratTables tables;
    return tables;
  }
};
}  // namespace detail

/// A seeded generator with platform-independent distributions. A value type:
/// copying it forks the stream.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  /// The raw 64-bit output of mt19937_64.
  std::uint64_t next_u64() { return engine_(); }

  /// Uniform on [0, 1): the top 53 bits, exactly representable.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform on [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [lo, hi] (inclusive). The bias of the 53-bit
  /// scaling is below 2^-40 for any range the simulator uses.
  int uniform_int(int lo, int hi) {
    const double span = static_cast<double>(hi) - static_cast<double>(lo) + 1.0;
    const int k = static_cast<int>(uniform() * span);
    return lo + (k > hi - lo ? hi - lo : k);
  }
  /// True with probability p.
  bool bernoulli(double p) { return uniform() < p; }

  /// Standard normal variate: the ziggurat (one 64-bit draw per variate
  /// 99% of the time: the top 53 bits give the abscissa, the low 7 bits,
  /// disjoint from them, the layer).
  double normal() {
    for (;;) {
      const std::uint64_t bits = engine_();
      const double u = 2.0 * (static_cast<double>(bits >> 11) * 0x1.0p-53) - 1.0;  // [-1, 1)
      double x = 0.0;
      if (try_layer(u, static_cast<int>(bits & 0x7F), &x)) return x;
    }
  }

  /// Two standard normal variates from one 64-bit draw (most of the time):
  /// each 32-bit half tries the ziggurat with a 25-bit abscissa (resolution
  /// 2^-24 of a layer's width, ~2e-7 standard deviations); a half whose try
  /// is rejected is redrawn with normal(), as the ziggurat's own loop would.
  /// Half the engine calls of two normal()s, for noise where 1e-7 sigma is
  /// no matter.
  void normal_pair(double* a, double* b) {
    const std::uint64_t bits = engine_();
    double out[2];
    for (int h = 0; h < 2; ++h) {
      const std::uint32_t half = static_cast<std::uint32_t>(bits >> (32 * h));
      const double u = 2.0 * (static_cast<double>(half >> 7) * 0x1.0p-25) - 1.0;  // [-1, 1)
      if (!try_layer(u, static_cast<int>(half & 0x7F), &out[h])) out[h] = normal();
    }
    *a = out[0];
    *b = out[1];
  }

  /// Normal variate with the given mean and standard deviation.
  double normal(double mean, double sigma) { return mean + sigma * normal(); }

 private:
  /// One ziggurat try with abscissa u in [-1, 1) in layer i: true with the
  /// variate in *x, false when rejected (the caller draws again).
  bool try_layer(double u, int i, double* x) {
    const detail::ZigguratTables& z = detail::ZigguratTables::get();
    if (std::abs(u) < z.ratio[i]) {  // inside the layer's core rectangle
      *x = u * z.x[i];
      return true;
    }
    if (i == 0) {
      *x = normal_tail(u < 0.0);
      return true;
    }
    const double v = u * z.x[i];
    // Under the density in the wedge between the layer's core and its edge.
    if (!(z.f[i + 1] + uniform() * (z.f[i] - z.f[i + 1]) < detail::portable_exp_nonpositive(-0.5 * v * v))) return false;
    *x = v;
    return true;
  }

  /// Beyond kR, Marsaglia's exponential-rejection tail sampler.
  double normal_tail(bool negative) {
    const double r = detail::ZigguratTables::kR;
    double x = 0.0, y = 0.0;
    do {
      x = detail::portable_log(1.0 - uniform()) / r;  // 1 - uniform() in (0, 1]
      y = detail::portable_log(1.0 - uniform());
    } while (-2.0 * y < x * x);
    return negative ? x - r : r - x;
  }

  std::mt19937_64 engine_;
};

}  // namespace cpatch::sim
