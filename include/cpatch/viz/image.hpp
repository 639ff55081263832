#pragma once
/// \file
/// An RGB image with 8 bits per channel: the canvas every viz/ function
/// draws on and write_png() stores. Row-major, pixel (u = column, v = row),
/// the same indexing as an organized cloud, so pixel (u, v) of a depth image
/// shows point (u, v) of its cloud. Pixel (u, v) covers [u - 0.5, u + 0.5] x
/// [v - 0.5, v + 0.5] in the intrinsics' pixel coordinates (its centre is
/// the integer position), so PinholeIntrinsics::project() lands on it.
///
/// Thread safety: a value type; distinct images may be drawn on concurrently.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace cpatch::viz {

/// One 8-bit RGB colour.
struct Rgb8 {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
  friend bool operator==(const Rgb8& a, const Rgb8& b) { return a.r == b.r && a.g == b.g && a.b == b.b; }
  friend bool operator!=(const Rgb8& a, const Rgb8& b) { return !(a == b); }
};
static_assert(sizeof(Rgb8) == 3, "Rgb8 must be three packed bytes (Image::data() is interleaved RGB)");

/// `a` mixed toward `b` by t in [0, 1] (0: a, 1: b).
inline Rgb8 mix(const Rgb8& a, const Rgb8& b, float t) {
  const auto ch = [t](std::uint8_t x, std::uint8_t y) {
    return static_cast<std::uint8_t>(static_cast<float>(x) + t * (static_cast<float>(y) - static_cast<float>(x)) + 0.5f);
  };
  return {ch(a.r, b.r), ch(a.g, b.g), ch(a.b, b.b)};
}

/// Largest width or height an Image accepts (keeps width * height * 3 far from overflow).
constexpr int kMaxImageSide = 1 << 15;

class Image {
 public:
  /// An empty 0x0 image.
  Image() = default;
  /// A width x height image filled with `fill`. Throws std::invalid_argument
  /// when a side is negative or above kMaxImageSide.
  Image(int width, int height, Rgb8 fill = {}) : width_(width), height_(height) {
    if (width < 0 || height < 0 || width > kMaxImageSide || height > kMaxImageSide) {
      throw std::invalid_argument("Image: size must be in [0, " + std::to_string(kMaxImageSide) + "] per side, got " +
                                  std::to_string(width) + "x" + std::to_string(height));
    }
    pixels_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), fill);
  }

  int width() const { return width_; }
  int height() const { return height_; }
  bool empty() const { return pixels_.empty(); }
  bool contains(int u, int v) const { return u >= 0 && v >= 0 && u < width_ && v < height_; }

  /// Pixel (u, v); no bounds check (see contains()).
  const Rgb8& at(int u, int v) const { return pixels_[index(u, v)]; }
  Rgb8& at(int u, int v) { return pixels_[index(u, v)]; }
  const std::vector<Rgb8>& pixels() const { return pixels_; }
  /// Interleaved R, G, B bytes, row-major, 3 * width bytes per row.
  const std::uint8_t* data() const { return pixels_.empty() ? nullptr : &pixels_.front().r; }

  /// Paints `c` over pixel (u, v) with opacity `alpha` in [0, 1]; pixels
  /// outside the image and alpha <= 0 are ignored, alpha >= 1 replaces.
  void blend(int u, int v, Rgb8 c, float alpha) {
    if (!contains(u, v) || !(alpha > 0.0f)) return;
    Rgb8& p = pixels_[index(u, v)];
    p = alpha >= 1.0f ? c : mix(p, c, alpha);
  }

  void fill(Rgb8 c) { std::fill(pixels_.begin(), pixels_.end(), c); }

 private:
  std::size_t index(int u, int v) const {
    return static_cast<std::size_t>(v) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(u);
  }

  int width_ = 0;
  int height_ = 0;
  std::vector<Rgb8> pixels_;
};

}  // namespace cpatch::viz
