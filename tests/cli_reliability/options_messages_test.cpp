// The library's Options::validate() messages name the field, its value and
// what was expected (DEVELOPING.md), readable for any value: small numbers
// are not printed as 0.000000, integers not as 3.000000.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "cpatch/fit/fit_options.hpp"
#include "cpatch/sensor/pinhole_intrinsics.hpp"

namespace cpatch {
namespace {

template <typename Options>
std::string why_invalid(const Options& o) {
  std::string why;
  EXPECT_FALSE(o.validate(&why));
  return why;
}

TEST(OptionsMessages, FitOptionsPrintValuesReadably) {
  FitOptions o;
  o.min_points = 3;
  EXPECT_EQ(why_invalid(o), "FitOptions.min_points = 3, expected >= 6");
  o = FitOptions{};
  o.type_significance = -1e-9;
  EXPECT_EQ(why_invalid(o), "FitOptions.type_significance = -1e-09, expected >= 0");
  o = FitOptions{};
  o.max_points = 8;
  o.min_points = 10;
  EXPECT_EQ(why_invalid(o), "FitOptions.max_points = 8, expected >= min_points = 10");
  o = FitOptions{};
  o.viewpoint.y() = std::numeric_limits<double>::quiet_NaN();
  const std::string v = why_invalid(o);
  EXPECT_NE(v.find("FitOptions.viewpoint = (0.000000, nan, 0.000000)"), std::string::npos) << v;
  o = FitOptions{};
  o.robust_scale = std::numeric_limits<double>::infinity();
  EXPECT_EQ(why_invalid(o), "FitOptions.robust_scale = inf, expected > 0");
}

TEST(OptionsMessages, IntrinsicsNameThePrincipalPoint) {
  PinholeIntrinsics k;
  k.cy = std::numeric_limits<double>::quiet_NaN();
  const std::string why = why_invalid(k);
  EXPECT_NE(why.find("principal point"), std::string::npos) << why;
  EXPECT_NE(why.find("319.5"), std::string::npos) << why;
  EXPECT_NE(why.find("nan"), std::string::npos) << why;
}

}  // namespace
}  // namespace cpatch
