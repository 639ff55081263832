#pragma once
/// \file
/// Writing an Image as an 8-bit RGB PNG (libpng; cpatch::viz).
///
/// Never prints: libpng's errors and warnings are captured, and a failure
/// (unwritable path, empty image, libpng error) returns false with one line
/// naming the path and the cause in `error`. A partly written file is removed.

#include <string>

#include "cpatch/viz/image.hpp"

namespace cpatch::viz {

struct PngOptions {
  /// zlib level in [0, 9]: 1 writes a 640x480 overlay several times faster
  /// than 6 for a somewhat larger file (benchmarks/viz, BM_WritePng).
  int compression_level = 6;

  bool validate(std::string* why = nullptr) const {
    if (compression_level >= 0 && compression_level <= 9) return true;
    if (why) *why = "PngOptions: compression_level = " + std::to_string(compression_level) + ", allowed [0, 9]";
    return false;
  }
};

/// Writes `image` to `path`; false (reason in `error`) on failure or invalid options.
bool write_png(const Image& image, const std::string& path, const PngOptions& options, std::string* error = nullptr);

/// write_png() with the default options.
inline bool write_png(const Image& image, const std::string& path, std::string* error = nullptr) {
  return write_png(image, path, PngOptions{}, error);
}

}  // namespace cpatch::viz
