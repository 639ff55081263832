#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "cpatch/viz/raster.hpp"
#include "cpatch/viz/text.hpp"
#include "viz_test_support.hpp"

namespace cpatch::viz {
namespace {

using test::kBlack;
using test::kRed;
using test::count_not;

TEST(DrawLine, HorizontalLineCoversItsRowOnly) {
  Image im(40, 20, kBlack);
  draw_line(im, {5.0, 10.0}, {30.0, 10.0}, {kRed, 1.0, 1.0f});
  for (int u = 5; u <= 30; ++u) EXPECT_EQ(im.at(u, 10), kRed) << u;
  // Width 1 centred on the row: the rows above and below get no coverage.
  for (int u = 0; u < 40; ++u) {
    EXPECT_EQ(im.at(u, 8), kBlack);
    EXPECT_EQ(im.at(u, 12), kBlack);
  }
  EXPECT_EQ(im.at(2, 10), kBlack);
  EXPECT_EQ(im.at(33, 10), kBlack);
}

TEST(DrawLine, DiagonalIsAntialiasedAndSymmetric) {
  Image im(21, 21, kBlack);
  draw_line(im, {0.0, 0.0}, {20.0, 20.0}, {kRed, 2.0, 1.0f});
  for (int k = 0; k <= 20; ++k) EXPECT_EQ(im.at(k, k), kRed);
  // Pixel centres 0.707 px from the centre line are partly covered, equally on both sides.
  EXPECT_GT(im.at(10, 11).r, 0);
  EXPECT_LT(im.at(10, 11).r, 255);
  EXPECT_EQ(im.at(10, 11), im.at(11, 10));
  EXPECT_EQ(im.at(10, 14), kBlack);
}

TEST(DrawLine, HugeCoordinatesAreClipped) {
  Image im(64, 48, kBlack);
  // A point just in front of a camera projects a million pixels away; only the visible part is drawn.
  draw_line(im, {-1e7, 24.0}, {1e7, 24.0}, {kRed, 1.0, 1.0f});
  for (int u = 0; u < 64; ++u) EXPECT_EQ(im.at(u, 24), kRed);
  EXPECT_EQ(count_not(im, kBlack), 64);
  Image off(64, 48, kBlack);
  draw_line(off, {-1e7, -50.0}, {1e7, -60.0}, {kRed, 3.0, 1.0f});
  EXPECT_EQ(count_not(off, kBlack), 0);
}

TEST(DrawLine, NonFiniteAndDegenerateInput) {
  Image im(10, 10, kBlack);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  draw_line(im, {nan, 1.0}, {5.0, 5.0}, {kRed, 1.0, 1.0f});
  draw_line(im, {1.0, 1.0}, {5.0, 5.0}, {kRed, 0.0, 1.0f});
  EXPECT_EQ(count_not(im, kBlack), 0);
  draw_line(im, {4.0, 4.0}, {4.0, 4.0}, {kRed, 1.0, 1.0f});  // a dot
  EXPECT_EQ(im.at(4, 4), kRed);
  Image empty;
  draw_line(empty, {0, 0}, {1, 1}, {});
}

TEST(FillPolygon, SquareCoversExactPixelCentresOnce) {
  Image im(20, 20, kBlack);
  // Pixel centres u in [3, 7], v in [2, 5] lie inside [2.5, 7.5) x [1.5, 5.5).
  fill_polygon(im, {{2.5, 1.5}, {7.5, 1.5}, {7.5, 5.5}, {2.5, 5.5}}, Rgb8{200, 100, 0}, 0.5f);
  EXPECT_EQ(count_not(im, kBlack), 5 * 4);
  for (int v = 2; v <= 5; ++v)
    for (int u = 3; u <= 7; ++u) EXPECT_EQ(im.at(u, v), (Rgb8{100, 50, 0})) << u << "," << v;  // blended once
}

TEST(FillPolygon, AdjacentPolygonsDoNotOverlap) {
  Image im(20, 20, kBlack);
  fill_polygon(im, {{2.0, 2.0}, {10.0, 2.0}, {10.0, 10.0}, {2.0, 10.0}}, kRed, 0.5f);
  fill_polygon(im, {{10.0, 2.0}, {18.0, 2.0}, {18.0, 10.0}, {10.0, 10.0}}, kRed, 0.5f);
  for (const Rgb8& p : im.pixels()) EXPECT_TRUE(p == kBlack || p.r == 128);
  EXPECT_EQ(count_not(im, kBlack), 16 * 8);
}

TEST(FillPolygon, DegenerateInput) {
  Image im(10, 10, kBlack);
  fill_polygon(im, {{1, 1}, {5, 5}}, kRed);
  fill_polygon(im, {{1, 1}, {5, 5}, {std::nan(""), 3}}, kRed);
  fill_polygon(im, {{1, 1}, {5, 5}, {9, 9}}, kRed);  // collinear: no area
  EXPECT_EQ(count_not(im, kBlack), 0);
}

TEST(FillDisc, AreaAndCentre) {
  Image im(40, 40, kBlack);
  fill_disc(im, {20.0, 20.0}, 8.0, kRed);
  EXPECT_EQ(im.at(20, 20), kRed);
  EXPECT_EQ(im.at(20, 30), kBlack);
  double area = 0;
  for (const Rgb8& p : im.pixels()) area += p.r / 255.0;
  EXPECT_NEAR(area, kPi<double> * 64.0, 3.0);  // coverage antialiasing is accurate to about a pixel per unit of perimeter / 16
}

// Coordinates beyond an int (a vertex a hair in front of the camera plane
// projects there): the pixel ranges are clamped before their int casts,
// which were undefined behaviour; what lies in the image is still drawn.
TEST(Raster, CoordinatesBeyondAnIntAreClampedNotCast) {
  Image im(32, 24, kBlack);
  fill_disc(im, {1e30, -1e30}, 5.0, kRed);
  fill_disc(im, {16.0, 12.0}, 1e300, kRed);  // covers the image
  EXPECT_EQ(count_not(im, kRed), 0);  // the second disc covers the image
  Image poly(32, 24, kBlack);
  fill_polygon(poly, {{-1e30, -1e30}, {1e30, -1e30}, {1e30, 1e30}, {-1e30, 1e30}}, kRed);
  EXPECT_EQ(count_not(poly, kRed), 0);
  Image seg(32, 24, kBlack);
  draw_polyline(seg, {{-1e30, 12.0}, {1e30, 12.0}, {1e30, 1e30}}, false, {kRed, 1.0, 1.0f});
  EXPECT_GT(count_not(seg, kBlack), 0);
  Image wide(32, 24, kBlack);
  draw_line(wide, {16.0, 12.0}, {17.0, 12.0}, {kRed, 1e30, 1.0f});
  EXPECT_EQ(count_not(wide, kRed), 0);
}

TEST(Text, GlyphsStayInTheirCells) {
  Image im(40, 12, kBlack);
  TextStyle ts;
  ts.colour = kRed;
  ts.halo = false;
  draw_text(im, 2, 2, "1-A", ts);
  int lit = 0;
  for (int v = 0; v < 12; ++v)
    for (int u = 0; u < 40; ++u) {
      if (im.at(u, v) == kBlack) continue;
      ++lit;
      EXPECT_GE(u, 2);
      EXPECT_LT(u, 2 + text_width("1-A"));
      EXPECT_GE(v, 2);
      EXPECT_LT(v, 2 + kGlyphHeight);
    }
  EXPECT_EQ(lit, 10 + 5 + 18);  // pixels of the glyphs '1', '-' and 'A'
  EXPECT_EQ(text_width("1-A"), 17);
  EXPECT_EQ(text_width("", 3), 0);
  EXPECT_EQ(text_width("ab", 2), 22);
}

TEST(Text, LowerCaseAndUnknownCharacters) {
  Image a(8, 8, kBlack), b(8, 8, kBlack), q(8, 8, kBlack), unknown(8, 8, kBlack);
  TextStyle ts;
  ts.halo = false;
  draw_text(a, 0, 0, "k", ts);
  draw_text(b, 0, 0, "K", ts);
  draw_text(q, 0, 0, "?", ts);
  draw_text(unknown, 0, 0, "~", ts);
  EXPECT_EQ(a.pixels(), b.pixels());
  EXPECT_EQ(q.pixels(), unknown.pixels());
}

TEST(Legend, BoxSizeAndSwatches) {
  Image im(200, 100, Rgb8{255, 255, 255});
  const std::vector<LegendEntry> entries{{"selected 1", Rgb8{0, 158, 115}}, {"accepted 3", Rgb8{86, 180, 233}}};
  int w = 0, h = 0;
  legend_size(entries, 1, &w, &h);
  EXPECT_EQ(h, 27);
  EXPECT_EQ(w, 4 + 8 + 5 + text_width("selected 1") + 5);
  draw_legend(im, entries);
  EXPECT_EQ(im.at(8 + 4 + 3, 8 + 4 + 3), (Rgb8{0, 158, 115}));
  EXPECT_EQ(im.at(8 + 4 + 3, 8 + 15 + 3), (Rgb8{86, 180, 233}));
  EXPECT_EQ(im.at(8 + w + 2, 8), (Rgb8{255, 255, 255}));  // outside the box
  EXPECT_NE(im.at(8 + w - 2, 8 + h - 2), (Rgb8{255, 255, 255}));  // inside the box
}

}  // namespace
}  // namespace cpatch::viz
