// write_png through libpng's setjmp/longjmp error protocol: every libpng call
// happens inside write_rows(), whose only non-trivial locals are PODs, so a
// longjmp out of libpng skips no destructor.
#include "cpatch/viz/png.hpp"

#include <png.h>

#include "output_file.hpp"

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <string>

namespace cpatch::viz {
namespace {

struct PngErrorSink {
  char message[256] = "unknown libpng error";
};

void on_error(png_structp png, png_const_charp msg) {
  auto* sink = static_cast<PngErrorSink*>(png_get_error_ptr(png));
  std::snprintf(sink->message, sizeof(sink->message), "%s", msg ? msg : "unknown libpng error");
  png_longjmp(png, 1);
}

void on_warning(png_structp, png_const_charp) {}  // the library never prints

/// Writes the PNG stream to `file`; false with sink->message set on a libpng error.
bool write_rows(const Image& image, int level, std::FILE* file, PngErrorSink* sink) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, sink, on_error, on_warning);
  if (!png) {
    std::snprintf(sink->message, sizeof(sink->message), "cannot create the libpng write structure");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    std::snprintf(sink->message, sizeof(sink->message), "cannot create the libpng info structure");
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, file);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width()), static_cast<png_uint_32>(image.height()), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, level);
  png_write_info(png, info);
  const auto* data = image.data();
  const std::size_t stride = 3 * static_cast<std::size_t>(image.width());
  for (int v = 0; v < image.height(); ++v) png_write_row(png, data + stride * static_cast<std::size_t>(v));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

bool write_png(const Image& image, const std::string& path, const PngOptions& options, std::string* error) {
  std::string why;
  if (!options.validate(&why)) return detail::fail(error, "write_png: " + path + ": " + why);
  if (image.empty()) return detail::fail(error, "write_png: " + path + ": the image is empty (" + std::to_string(image.width()) +
                                            "x" + std::to_string(image.height()) + ")");
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) return detail::fail(error, "write_png: cannot open " + path + " for writing: " + std::strerror(errno));
  PngErrorSink sink;
  const bool written = write_rows(image, options.compression_level, file, &sink);
  const bool flushed = std::fflush(file) == 0;
  const int flush_errno = errno;
  const bool closed = std::fclose(file) == 0;
  if (written && flushed && closed) return true;
  detail::remove_partial_output(path);
  if (!written) return detail::fail(error, "write_png: " + path + ": " + sink.message);
  return detail::fail(error, "write_png: cannot write " + path + ": " + std::strerror(flush_errno));
}

}  // namespace cpatch::viz
