#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <tuple>

#include "cpatch/refine/patch_status.hpp"
#include "cpatch/viz/cloud_images.hpp"
#include "cpatch/viz/image.hpp"
#include "cpatch/viz/status_colours.hpp"

namespace cpatch::viz {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

TEST(Image, SizeFillAndBlend) {
  Image im(4, 3, Rgb8{10, 20, 30});
  EXPECT_EQ(im.width(), 4);
  EXPECT_EQ(im.height(), 3);
  EXPECT_EQ(im.at(3, 2), (Rgb8{10, 20, 30}));
  im.blend(1, 1, Rgb8{210, 220, 230}, 0.5f);
  EXPECT_EQ(im.at(1, 1), (Rgb8{110, 120, 130}));
  im.blend(0, 0, Rgb8{1, 2, 3}, 1.0f);
  EXPECT_EQ(im.at(0, 0), (Rgb8{1, 2, 3}));
  im.blend(-1, 0, Rgb8{}, 1.0f);  // outside: ignored
  im.blend(4, 0, Rgb8{}, 1.0f);
  im.blend(2, 2, Rgb8{}, 0.0f);
  EXPECT_EQ(im.at(2, 2), (Rgb8{10, 20, 30}));
  // data() is interleaved RGB, row-major.
  EXPECT_EQ(im.data()[3 * (1 * 4 + 1) + 2], 130);
}

TEST(Image, RejectsBadSizes) {
  EXPECT_THROW(Image(-1, 2), std::invalid_argument);
  EXPECT_THROW(Image(2, kMaxImageSide + 1), std::invalid_argument);
  EXPECT_TRUE(Image(0, 0).empty());
}

TEST(ColourMap, EndsAndClamping) {
  EXPECT_EQ(colour_map(ColourMap::kViridis, 0.0f), (Rgb8{68, 1, 84}));
  EXPECT_EQ(colour_map(ColourMap::kViridis, 1.0f), (Rgb8{253, 231, 37}));
  EXPECT_EQ(colour_map(ColourMap::kViridis, 7.0f), colour_map(ColourMap::kViridis, 1.0f));
  EXPECT_EQ(colour_map(ColourMap::kViridis, std::nanf("")), colour_map(ColourMap::kViridis, 0.0f));
  EXPECT_GT(colour_map(ColourMap::kGrey, 1.0f).r, colour_map(ColourMap::kGrey, 0.0f).r);
}

/// 10x4 cloud: a fronto-parallel strip whose depth grows with the column, z = 1 + 0.1 u; (3, 2) has no return.
OrganizedCloud strip() {
  OrganizedCloud c(10, 4);
  for (int v = 0; v < 4; ++v)
    for (int u = 0; u < 10; ++u) c.at(u, v) = Vec3f(0.01f * u, 0.01f * v, 1.0f + 0.1f * u);
  c.at(3, 2) = Vec3f(kNaN, kNaN, kNaN);
  return c;
}

TEST(DepthImage, NearIsBrightFarIsDarkInvalidIsDark) {
  const OrganizedCloud c = strip();
  DepthImageOptions o;
  o.colour_map = ColourMap::kGrey;
  o.shade = false;
  o.near_percentile = 0.0;
  o.far_percentile = 1.0;
  const ImageResult r = depth_image(OrganizedView::of(c), o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_NEAR(r.near_m, 1.0, 1e-6);
  EXPECT_NEAR(r.far_m, 1.9, 1e-6);
  EXPECT_EQ(r.image.at(0, 0), colour_map(ColourMap::kGrey, 1.0f));
  EXPECT_EQ(r.image.at(9, 1), colour_map(ColourMap::kGrey, 0.0f));
  for (int u = 1; u < 10; ++u) EXPECT_LT(r.image.at(u, 0).r, r.image.at(u - 1, 0).r) << u;
  EXPECT_EQ(r.image.at(3, 2), o.invalid_colour);
}

TEST(DepthImage, RobustRangeIgnoresOutliers) {
  OrganizedCloud c(1000, 1);
  for (int u = 0; u < 1000; ++u) c.at(u, 0) = Vec3f(0, 0, 1.0f + 0.001f * u);
  c.at(999, 0).z() = 50.0f;  // a stray far return
  const ImageResult r = depth_image(OrganizedView::of(c));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LT(r.far_m, 2.0);  // the 99.5th percentile, not the outlier
  EXPECT_GT(r.near_m, 1.0);
}

TEST(DepthImage, EqualizationSpreadsAClusterOverTheColours) {
  // 90 points within 1 cm at 1 m, 10 spread over 2-3 m: linearly the cluster gets one colour.
  OrganizedCloud c(100, 1);
  for (int u = 0; u < 90; ++u) c.at(u, 0) = Vec3f(0, 0, 1.0f + 0.0001f * u);
  for (int u = 90; u < 100; ++u) c.at(u, 0) = Vec3f(0, 0, 2.0f + 0.1f * (u - 90));
  DepthImageOptions o;
  o.colour_map = ColourMap::kGrey;
  o.shade = false;
  o.near_percentile = 0.0;
  o.far_percentile = 1.0;
  const ImageResult linear = depth_image(OrganizedView::of(c), o);
  o.equalize = true;
  const ImageResult equal = depth_image(OrganizedView::of(c), o);
  ASSERT_TRUE(linear.ok() && equal.ok());
  const int linear_spread = linear.image.at(0, 0).r - linear.image.at(89, 0).r;
  const int equal_spread = equal.image.at(0, 0).r - equal.image.at(89, 0).r;
  EXPECT_LE(linear_spread, 2);
  // Ranks 0..89 of 100 span about 0.9 of the grey ramp's 180 levels (to within the 1024-bin resolution).
  EXPECT_GT(equal_spread, 140);
  for (int u = 1; u < 100; ++u) EXPECT_LE(equal.image.at(u, 0).r, equal.image.at(u - 1, 0).r) << u;  // monotone
  EXPECT_EQ(equal.image.at(0, 0), colour_map(ColourMap::kGrey, 1.0f));
  EXPECT_EQ(equal.image.at(99, 0).r, colour_map(ColourMap::kGrey, 0.0f).r);
}

TEST(DepthImage, FixedRangeAndShading) {
  const OrganizedCloud c = strip();
  DepthImageOptions o;
  o.near_m = 0.5;
  o.far_m = 4.0;
  const ImageResult r = depth_image(OrganizedView::of(c), o);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.near_m, 0.5);
  EXPECT_EQ(r.far_m, 4.0);
  // The strip is tilted (depth grows 0.1 m per 0.01 m across): shading darkens it below the unshaded colour.
  o.shade = false;
  const ImageResult flat = depth_image(OrganizedView::of(c), o);
  EXPECT_LT(r.image.at(5, 1).g, flat.image.at(5, 1).g);
}

TEST(DepthImage, Failures) {
  EXPECT_EQ(depth_image(OrganizedView{}).status, ImageStatus::kInvalidCloud);
  OrganizedCloud nan(4, 4);  // every point NaN
  const ImageResult none = depth_image(OrganizedView::of(nan));
  EXPECT_EQ(none.status, ImageStatus::kNoValidPoints);
  EXPECT_NE(none.message.find("4x4"), std::string::npos);
  DepthImageOptions o;
  o.far_percentile = 0.001;  // below near_percentile (0.005)
  const ImageResult bad = depth_image(OrganizedView::of(strip()), o);
  EXPECT_EQ(bad.status, ImageStatus::kInvalidOptions);
  EXPECT_NE(bad.message.find("far_percentile"), std::string::npos);
  o = {};
  o.near_m = 2.0;
  o.far_m = 1.0;
  EXPECT_EQ(depth_image(OrganizedView::of(strip()), o).status, ImageStatus::kInvalidOptions);
  o = {};
  o.ambient = -0.1f;
  EXPECT_EQ(depth_image(OrganizedView::of(strip()), o).status, ImageStatus::kInvalidOptions);
  o = {};
  o.shade_step_px = 0;
  const ImageResult step = depth_image(OrganizedView::of(strip()), o);
  EXPECT_EQ(step.status, ImageStatus::kInvalidOptions);
  EXPECT_NE(step.message.find("shade_step_px = 0"), std::string::npos) << step.message;
}

TEST(ColourImage, CopiesColoursAndMarksInvalid) {
  OrganizedCloud c = strip();
  EXPECT_EQ(colour_image(c).status, ImageStatus::kNoColours);
  c.colors.resize(c.size());
  for (std::size_t i = 0; i < c.size(); ++i)
    c.colors[i] = {static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(2 * i), 7};
  const ImageResult r = colour_image(c, Rgb8{1, 1, 1});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.image.at(5, 1), (Rgb8{15, 30, 7}));
  EXPECT_EQ(r.image.at(3, 2), (Rgb8{1, 1, 1}));
  c.colors.pop_back();
  EXPECT_EQ(colour_image(c).status, ImageStatus::kInvalidCloud);
  EXPECT_EQ(colour_image(OrganizedCloud{}).status, ImageStatus::kInvalidCloud);
}

TEST(PatchStatus, NamesRoundTripAndColoursDiffer) {
  std::set<std::tuple<int, int, int>> colours;
  for (int k = 0; k < kPatchStatusCount; ++k) {
    const auto s = static_cast<PatchStatus>(k);
    PatchStatus back = PatchStatus::kAccepted;
    ASSERT_TRUE(parse_patch_status(to_string(s), &back));
    EXPECT_EQ(back, s);
    const Rgb8 c = status_colour(s);
    colours.insert({c.r, c.g, c.b});
  }
  EXPECT_EQ(colours.size(), static_cast<std::size_t>(kPatchStatusCount));
  EXPECT_STREQ(to_string(PatchStatus::kRejectedOrientation), "rejected_orientation");
  EXPECT_FALSE(parse_patch_status("rejected", nullptr));
  EXPECT_FALSE(parse_patch_status("", nullptr));
}

}  // namespace
}  // namespace cpatch::viz
