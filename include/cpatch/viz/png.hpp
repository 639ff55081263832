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

/// Writes `image` to `path`; false (reason in `error`) on failure.
bool write_png(const Image& image, const std::string& path, std::string* error = nullptr);

}  // namespace cpatch::viz
