#include <gtest/gtest.h>
#include <png.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <unistd.h>

#include "cpatch/viz/png.hpp"
#include "viz_test_support.hpp"

namespace cpatch::viz {
namespace {

using test::temp_path;

/// Reads an 8-bit RGB PNG with libpng's simplified API (independent of write_png's code path).
bool read_with_libpng(const std::string& path, int* w, int* h, std::vector<unsigned char>* rgb) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) return false;
  image.format = PNG_FORMAT_RGB;
  rgb->resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, rgb->data(), 0, nullptr)) return false;
  *w = static_cast<int>(image.width);
  *h = static_cast<int>(image.height);
  return true;
}

TEST(WritePng, RoundTripsEveryPixel) {
  Image im(7, 5);
  for (int v = 0; v < 5; ++v)
    for (int u = 0; u < 7; ++u)
      im.at(u, v) = {static_cast<std::uint8_t>(36 * u), static_cast<std::uint8_t>(50 * v),
                     static_cast<std::uint8_t>((u * 31 + v * 17) % 256)};
  const std::string path = temp_path("roundtrip.png");
  std::string error = "untouched";
  ::testing::internal::CaptureStderr();
  ASSERT_TRUE(write_png(im, path, &error)) << error;
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  int w = 0, h = 0;
  std::vector<unsigned char> rgb;
  ASSERT_TRUE(read_with_libpng(path, &w, &h, &rgb));
  EXPECT_EQ(w, 7);
  EXPECT_EQ(h, 5);
  ASSERT_EQ(rgb.size(), 7u * 5u * 3u);
  for (int v = 0; v < 5; ++v)
    for (int u = 0; u < 7; ++u) {
      const std::size_t i = 3 * (static_cast<std::size_t>(v) * 7 + u);
      EXPECT_EQ(rgb[i], im.at(u, v).r);
      EXPECT_EQ(rgb[i + 1], im.at(u, v).g);
      EXPECT_EQ(rgb[i + 2], im.at(u, v).b);
    }
  // The PNG signature.
  std::ifstream in(path, std::ios::binary);
  char sig[8];
  in.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  std::remove(path.c_str());
}

TEST(WritePng, UnwritablePathIsAnErrorNotAMessage) {
  std::string error;
  ::testing::internal::CaptureStderr();
  EXPECT_FALSE(write_png(Image(4, 4), "/nonexistent-cpatch-dir/x.png", &error));
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  EXPECT_NE(error.find("/nonexistent-cpatch-dir/x.png"), std::string::npos) << error;
  EXPECT_NE(error.find("No such file"), std::string::npos) << error;
  EXPECT_FALSE(write_png(Image(4, 4), ::testing::TempDir(), &error));  // a directory
  EXPECT_FALSE(write_png(Image(4, 4), "/nonexistent-cpatch-dir/x.png", nullptr));
}

TEST(WritePng, FullDeviceIsAnError) {
  if (std::FILE* f = std::fopen("/dev/full", "wb")) {
    std::fclose(f);
  } else {
    GTEST_SKIP() << "no /dev/full";
  }
  std::string error;
  EXPECT_FALSE(write_png(Image(64, 64, Rgb8{1, 2, 3}), "/dev/full", &error));
  EXPECT_NE(error.find("/dev/full"), std::string::npos) << error;
}

TEST(WritePng, CompressionLevels) {
  Image im(64, 48, Rgb8{200, 10, 10});
  const std::string path = temp_path("levels.png");
  std::string error;
  PngOptions o;
  o.compression_level = 10;
  EXPECT_FALSE(write_png(im, path, o, &error));
  EXPECT_NE(error.find("compression_level = 10"), std::string::npos) << error;
  EXPECT_FALSE(std::ifstream(path).good());
  for (const int level : {0, 1, 9}) {
    o.compression_level = level;
    ASSERT_TRUE(write_png(im, path, o, &error)) << error;
    int w = 0, h = 0;
    std::vector<unsigned char> rgb;
    ASSERT_TRUE(read_with_libpng(path, &w, &h, &rgb));
    EXPECT_EQ(rgb[3 * 100], 200);
    EXPECT_EQ(rgb[3 * 100 + 1], 10);
  }
  std::remove(path.c_str());
}

TEST(WritePng, EmptyImageIsAnError) {
  std::string error;
  const std::string path = temp_path("empty.png");
  EXPECT_FALSE(write_png(Image(), path, &error));
  EXPECT_NE(error.find("empty"), std::string::npos);
  EXPECT_FALSE(std::ifstream(path).good());  // no file left behind
}

}  // namespace
}  // namespace cpatch::viz
