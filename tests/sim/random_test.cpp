#include "cpatch/sim/random.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

namespace cpatch::sim {
namespace {

TEST(Random, EngineIsTheStandardMt19937_64) {
  // The standard fixes the 10000th output of a default-seeded mt19937_64.
  Rng rng(5489u);
  std::uint64_t v = 0;
  for (int i = 0; i < 10000; ++i) v = rng.next_u64();
  EXPECT_EQ(v, 9981545732273789042ull);
}

TEST(Random, UniformIsInUnitIntervalAndExactFromBits) {
  Rng a(3), b(3);
  for (int i = 0; i < 1000; ++i) {
    const double u = a.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    EXPECT_EQ(u, static_cast<double>(b.next_u64() >> 11) * 0x1.0p-53);  // the documented mapping, bit for bit
  }
}

TEST(Random, UniformIntCoversTheClosedRangeEvenly) {
  Rng rng(11);
  std::vector<int> count(5, 0);
  const int n = 50000;
  for (int i = 0; i < n; ++i) {
    const int k = rng.uniform_int(3, 7);
    ASSERT_GE(k, 3);
    ASSERT_LE(k, 7);
    ++count[k - 3];
  }
  // Each cell ~ Binomial(n, 1/5): sd = sqrt(n 0.2 0.8) = 89; 5 sd = 447.
  for (const int c : count) EXPECT_NEAR(c, n / 5, 450);
}

TEST(Random, PortableLogAndExpMatchTheLibraryToRounding) {
  // Inside the functions' ranges the series are accurate to a few ulps.
  for (const double x : {1e-300, 1e-20, 0.001, 0.1, 0.5, 0.70710678, 0.7071068, 0.999999, 1.0, 1.5, 2.0, 10.0, 1e10}) {
    EXPECT_NEAR(detail::portable_log(x), std::log(x), 4e-16 * std::max(1.0, std::abs(std::log(x)))) << x;
  }
  for (const double x : {0.0, -1e-12, -0.3, -0.5, -1.0, -3.0, -10.0, -50.0, -700.0}) {
    EXPECT_NEAR(detail::portable_exp_nonpositive(x), std::exp(x), 4e-16 * std::exp(x)) << x;
  }
  EXPECT_EQ(detail::portable_exp_nonpositive(-800.0), 0.0);
}

TEST(Random, NormalHasStandardMomentsAndTails) {
  Rng rng(2024);
  const int n = 400000;
  double s1 = 0, s2 = 0, s4 = 0;
  int beyond2 = 0, beyond3 = 0, beyond_r = 0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.normal();
    s1 += x, s2 += x * x, s4 += x * x * x * x;
    beyond2 += std::abs(x) > 2.0;
    beyond3 += std::abs(x) > 3.0;
    beyond_r += std::abs(x) > detail::ZigguratTables::kR;  // the tail sampler's region
  }
  const double mean = s1 / n, var = s2 / n - mean * mean, kurt = s4 / n;
  // Standard errors at n = 4e5: mean 0.0016, variance 0.0022, 4th moment 0.015.
  EXPECT_NEAR(mean, 0.0, 0.008);
  EXPECT_NEAR(var, 1.0, 0.011);
  EXPECT_NEAR(kurt, 3.0, 0.08);
  // P(|x| > 2) = 0.0455 (sd of the count 132), P(|x| > 3) = 0.0027 (sd 33),
  // P(|x| > 3.4426) = 5.76e-4 (sd 15): 5 sd bounds.
  EXPECT_NEAR(beyond2, 0.0455 * n, 660);
  EXPECT_NEAR(beyond3, 0.0026998 * n, 165);
  EXPECT_NEAR(beyond_r, 5.76e-4 * n, 75);
}

TEST(Random, NormalMatchesTheCdfEverywhere) {
  // Kolmogorov-Smirnov against Phi: at n = 1e5 the 99.9% critical value of
  // sup |F_n - Phi| is 1.95 / sqrt(n) = 0.0062.
  Rng rng(77);
  const int n = 100000;
  std::vector<double> x(n);
  for (double& v : x) v = rng.normal();
  std::sort(x.begin(), x.end());
  double d = 0.0;
  for (int i = 0; i < n; ++i) {
    const double phi = 0.5 * std::erfc(-x[i] / std::sqrt(2.0));
    d = std::max({d, std::abs(phi - double(i) / n), std::abs(phi - double(i + 1) / n)});
  }
  EXPECT_LT(d, 0.0062);
}

TEST(Random, NormalPairsAreIndependentStandardNormals) {
  // Same bounds as above for the moments (n = 2e5 pairs, 4e5 variates) and
  // the KS distance of each member; the correlation of the two members has
  // standard error 1 / sqrt(2e5) = 0.0022.
  Rng rng(99);
  const int n = 200000;
  std::vector<double> a(n), b(n);
  double s1 = 0, s2 = 0, sab = 0;
  for (int i = 0; i < n; ++i) {
    rng.normal_pair(&a[i], &b[i]);
    s1 += a[i] + b[i];
    s2 += a[i] * a[i] + b[i] * b[i];
    sab += a[i] * b[i];
  }
  EXPECT_NEAR(s1 / (2 * n), 0.0, 0.008);
  EXPECT_NEAR(s2 / (2 * n), 1.0, 0.011);
  EXPECT_NEAR(sab / n, 0.0, 0.011);
  for (std::vector<double>* v : {&a, &b}) {
    std::sort(v->begin(), v->end());
    double d = 0.0;
    for (int i = 0; i < n; ++i) {
      const double phi = 0.5 * std::erfc(-(*v)[i] / std::sqrt(2.0));
      d = std::max({d, std::abs(phi - double(i) / n), std::abs(phi - double(i + 1) / n)});
    }
    EXPECT_LT(d, 1.95 / std::sqrt(double(n)));  // KS 99.9%
  }
  EXPECT_GT(std::max(-a.front(), a.back()), 3.5);  // the tails are reached (through the fallback)
}

TEST(Random, SameSeedSameStreamDifferentSeedDifferentStream) {
  Rng a(9), b(9), c(10);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const double x = a.normal(), y = b.normal(), z = c.normal();
    EXPECT_EQ(x, y);
    differs = differs || x != z;
  }
  EXPECT_TRUE(differs);
}

TEST(Random, GoldenValuesPinThePlatformIndependentStream) {
  // This implementation's output for seed 1, recorded once (GCC 12, x86-64,
  // -O0 and -O2 agree bit for bit). The uniforms are exact; the normals are
  // compared to 1e-13: an FMA-contracting build (-march=native, see
  // random.hpp) differs by ~10 ulps through the ziggurat tables, while any
  // change of algorithm, table or stream order moves them by far more.
  Rng u(1);
  EXPECT_EQ(u.uniform(), 0.13387664401253263);
  EXPECT_EQ(u.uniform(), 0.13640703636619722);
  Rng g(1);
  const double golden[4] = {-0.70724420613577776, -0.97784164557392939, -0.2092168540594834, -2.3556202577262502};
  for (const double v : golden) EXPECT_NEAR(g.normal(), v, 1e-13);
  // A draw from the tail sampler (|x| > 3.44) at index 382.
  Rng t(1);
  double x = 0.0;
  for (int i = 0; i <= 382; ++i) x = t.normal();
  EXPECT_NEAR(x, 3.5900795904890757, 1e-13);
}

}  // namespace
}  // namespace cpatch::sim
