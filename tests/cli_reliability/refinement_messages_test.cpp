// RefinementOptions::validate() names the value (its own translation unit:
// detect/model_refinement.hpp and fit/fit_options.hpp both define
// cpatch::RobustLoss, with different enumerators, so no file can include both).

#include <gtest/gtest.h>

#include <string>

#include "cpatch/detect/model_refinement.hpp"

namespace cpatch {
namespace {

TEST(OptionsMessages, RefinementToleranceNamesItsValue) {
  RefinementOptions o;
  o.relative_tolerance = -1;
  std::string why;
  EXPECT_FALSE(o.validate(&why));
  EXPECT_EQ(why, "RefinementOptions.relative_tolerance = -1.000000, expected >= 0");
}

}  // namespace
}  // namespace cpatch
