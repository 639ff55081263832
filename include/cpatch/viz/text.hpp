#pragma once
/// \file
/// Small text labels and a legend, from a built-in 5x7 bitmap font (digits,
/// letters shown upper case, a little punctuation; anything else is '?').
/// Each glyph cell is 6 x 8 pixels at scale 1. Text gets a one-pixel dark
/// halo so it stays legible on any background.

#include <algorithm>
#include <string>
#include <vector>

#include "cpatch/viz/detail/font5x7.hpp"
#include "cpatch/viz/image.hpp"
#include "cpatch/viz/raster.hpp"

namespace cpatch::viz {

constexpr int kGlyphAdvance = 6;  ///< horizontal advance per character at scale 1 [px]
constexpr int kGlyphHeight = 7;   ///< glyph height at scale 1 [px]

/// Width of `text` drawn at `scale` [px] (no trailing gap).
inline int text_width(const std::string& text, int scale = 1) {
  return text.empty() ? 0 : (kGlyphAdvance * static_cast<int>(text.size()) - 1) * scale;
}

struct TextStyle {
  Rgb8 colour{255, 255, 255};
  int scale = 1;         ///< each font pixel becomes scale x scale pixels, >= 1
  bool halo = true;      ///< a one-font-pixel outline in halo_colour around each stroke
  Rgb8 halo_colour{0, 0, 0};
};

namespace detail {
inline void draw_glyphs(Image& image, int u, int v, const std::string& text, int scale, Rgb8 colour, int offset) {
  for (std::size_t k = 0; k < text.size(); ++k) {
    const Glyph& g = glyph(text[k]);
    const int u0 = u + static_cast<int>(k) * kGlyphAdvance * scale;
    for (int row = 0; row < kGlyphHeight; ++row)
      for (int col = 0; col < 5; ++col)
        if (g[row] & (0x10 >> col)) {
          fill_rect(image, u0 + col * scale - offset, v + row * scale - offset, u0 + (col + 1) * scale - 1 + offset,
                    v + (row + 1) * scale - 1 + offset, colour);
        }
  }
}
}  // namespace detail

/// Draws `text` with its top-left corner at pixel (u, v); clipped to the image.
inline void draw_text(Image& image, int u, int v, const std::string& text, const TextStyle& style = {}) {
  const int scale = style.scale < 1 ? 1 : style.scale;
  if (style.halo) detail::draw_glyphs(image, u, v, text, scale, style.halo_colour, 1);
  detail::draw_glyphs(image, u, v, text, scale, style.colour, 0);
}

struct LegendEntry {
  std::string label;
  Rgb8 colour;
};

struct LegendOptions {
  int u = 8;                       ///< top-left corner of the box [px]
  int v = 8;
  int scale = 1;                   ///< text scale, >= 1
  Rgb8 background{0, 0, 0};
  float background_alpha = 0.6f;  ///< opacity of the box
  Rgb8 text_colour{255, 255, 255};
};

/// Size of the legend box legend() draws [px].
inline void legend_size(const std::vector<LegendEntry>& entries, int scale, int* width, int* height) {
  scale = scale < 1 ? 1 : scale;
  int w = 0;
  for (const LegendEntry& e : entries) w = std::max(w, text_width(e.label, scale));
  const int line = 11 * scale, swatch = 8 * scale;
  *width = entries.empty() ? 0 : 4 * scale + swatch + 5 * scale + w + 5 * scale;
  *height = entries.empty() ? 0 : line * static_cast<int>(entries.size()) + 5 * scale;
}

/// A box of colour swatches and their labels, one line each.
inline void draw_legend(Image& image, const std::vector<LegendEntry>& entries, const LegendOptions& o = {}) {
  if (entries.empty()) return;
  const int s = o.scale < 1 ? 1 : o.scale;
  int w = 0, h = 0;
  legend_size(entries, s, &w, &h);
  fill_rect(image, o.u, o.v, o.u + w - 1, o.v + h - 1, o.background, o.background_alpha);
  const int line = 11 * s, swatch = 8 * s;
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const int top = o.v + 4 * s + static_cast<int>(k) * line;
    fill_rect(image, o.u + 4 * s, top, o.u + 4 * s + swatch - 1, top + swatch - 1, entries[k].colour);
    TextStyle ts;
    ts.colour = o.text_colour;
    ts.scale = s;
    ts.halo = false;
    draw_text(image, o.u + 4 * s + swatch + 5 * s, top + s / 2, entries[k].label, ts);
  }
}

}  // namespace cpatch::viz
