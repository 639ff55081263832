#pragma once
/// \file
/// Pictures of an organized cloud, pixel for pixel: a colour-mapped depth
/// image and, when the cloud carries per-point RGB, a colour image. Either is
/// the background an overlay (overlay.hpp) is drawn on.
///
/// \code
///   viz::ImageResult depth = viz::depth_image(OrganizedView::of(cloud));
///   if (!depth.ok()) return depth.message;   // e.g. "no valid point in the 640x480 cloud"
///   // depth.image: 640x480; depth.near_m, depth.far_m: the range the colours span
/// \endcode
///
/// The depth range is robust: by default it runs from the 0.5th to the
/// 99.5th percentile of the valid depths, so a few stray returns do not wash
/// out the picture; depths outside it saturate. Within it the map is linear
/// in depth, or (equalize) in depth rank. Pixels without a return are
/// drawn in `invalid_colour` (dark). Optional shading by the grid normal
/// (Lambertian, light at the sensor) makes shapes readable at a glance.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "cpatch/cloud/organized_cloud.hpp"
#include "cpatch/cloud/organized_view.hpp"
#include "cpatch/viz/image.hpp"

namespace cpatch::viz {

enum class ImageStatus {
  kOk,
  kInvalidOptions,  ///< message names the field
  kInvalidCloud,    ///< the cloud's arrays disagree with its size, or it is empty
  kNoValidPoints,   ///< no point with a finite, positive depth
  kNoColours,       ///< colour_image() of a cloud without per-point RGB
};

inline const char* to_string(ImageStatus s) {
  switch (s) {
    case ImageStatus::kOk: return "ok";
    case ImageStatus::kInvalidOptions: return "invalid_options";
    case ImageStatus::kInvalidCloud: return "invalid_cloud";
    case ImageStatus::kNoValidPoints: return "no_valid_points";
    case ImageStatus::kNoColours: return "no_colours";
  }
  return "unknown";
}

struct ImageResult {
  ImageStatus status = ImageStatus::kOk;
  std::string message;  ///< empty when ok
  Image image;          ///< the cloud's width x height when ok
  double near_m = 0.0;  ///< depth_image(): depth drawn in the nearest colour [m]
  double far_m = 0.0;   ///< depth_image(): depth drawn in the farthest colour [m]
  bool ok() const { return status == ImageStatus::kOk; }
};

enum class ColourMap {
  kViridis,  ///< perceptually uniform, colour-blind safe; near yellow, far purple
  kGrey,     ///< near light, far dark: the quiet background for status colours
};

struct DepthImageOptions {
  ColourMap colour_map = ColourMap::kViridis;
  double near_percentile = 0.005;  ///< robust range: lower percentile of valid depths, [0, 1)
  double far_percentile = 0.995;   ///< upper percentile, (near_percentile, 1]
  /// Colour by depth rank within the range (histogram equalisation over
  /// 1024 bins) instead of linearly: each colour covers as many pixels, so
  /// a small object in front of a deep background keeps its relief.
  bool equalize = false;
  double near_m = 0.0;            ///< fixed range when both near_m and far_m are > 0 [m]
  double far_m = 0.0;             ///< fixed range, > near_m [m]
  bool shade = true;              ///< modulate by |normal . viewing ray| from the grid neighbours
  float ambient = 0.35f;          ///< shading floor in [0, 1]: brightness of a surface seen edge-on
  /// Normals from points this many pixels apart, in [1, 16]: wider is
  /// smoother on noisy depth (a Kinect's millimetres over 2 mm pixels).
  int shade_step_px = 3;
  Rgb8 invalid_colour{20, 20, 24};

  bool validate(std::string* why = nullptr) const {
    const auto fail = [why](const std::string& m) {
      if (why) *why = "DepthImageOptions: " + m;
      return false;
    };
    if (!(near_percentile >= 0.0 && near_percentile < 1.0))
      return fail("near_percentile = " + std::to_string(near_percentile) + ", allowed [0, 1)");
    if (!(far_percentile > near_percentile && far_percentile <= 1.0))
      return fail("far_percentile = " + std::to_string(far_percentile) + ", allowed (near_percentile, 1]");
    const bool fixed = near_m != 0.0 || far_m != 0.0;
    if (fixed && !(std::isfinite(near_m) && std::isfinite(far_m) && near_m > 0.0 && far_m > near_m))
      return fail("near_m = " + std::to_string(near_m) + ", far_m = " + std::to_string(far_m) +
                  ", allowed both 0 (automatic) or 0 < near_m < far_m");
    if (!(ambient >= 0.0f && ambient <= 1.0f)) return fail("ambient = " + std::to_string(ambient) + ", allowed [0, 1]");
    if (shade_step_px < 1 || shade_step_px > 16)
      return fail("shade_step_px = " + std::to_string(shade_step_px) + ", allowed [1, 16]");
    return true;
  }
};

/// Colour of t in [0, 1] (clamped; NaN gives t = 0) on a colour map.
inline Rgb8 colour_map(ColourMap map, float t) {
  t = t > 0.0f ? std::min(t, 1.0f) : 0.0f;
  if (map == ColourMap::kGrey) {
    const auto g = static_cast<std::uint8_t>(60.0f + 180.0f * t + 0.5f);
    return {g, g, g};
  }
  // Viridis sampled at 9 evenly spaced stops (matplotlib's table), linear in between.
  static constexpr std::array<Rgb8, 9> kStops{{{68, 1, 84},
                                               {71, 44, 122},
                                               {59, 82, 139},
                                               {44, 113, 142},
                                               {33, 145, 140},
                                               {39, 173, 129},
                                               {92, 200, 99},
                                               {170, 220, 50},
                                               {253, 231, 37}}};
  const float x = t * 8.0f;
  const int i = std::min(7, static_cast<int>(x));
  return mix(kStops[i], kStops[i + 1], x - static_cast<float>(i));
}

namespace detail {

inline bool has_depth(const OrganizedView& view, std::size_t i) { return view.is_valid(i) && view.raw(i)[2] > 0.0f; }

/// The depth range [near, far] of the valid points by percentiles; false when none is valid.
inline bool robust_depth_range(const OrganizedView& view, double lo_q, double hi_q, double* near_m, double* far_m) {
  std::vector<float> z;
  z.reserve(view.size());
  for (std::size_t i = 0; i < view.size(); ++i)
    if (has_depth(view, i)) z.push_back(view.raw(i)[2]);
  if (z.empty()) return false;
  const auto at = [&z](double q) {
    const auto k = static_cast<std::size_t>(std::lround(q * static_cast<double>(z.size() - 1)));
    std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(k), z.end());
    return static_cast<double>(z[k]);
  };
  *near_m = at(lo_q);
  *far_m = at(hi_q);
  if (*far_m - *near_m < 1e-3) {  // a flat-on wall: keep a 1 mm span so the map is defined
    *near_m -= 5e-4;
    *far_m += 5e-4;
  }
  return true;
}

/// Depth [m] to the colour-map coordinate t in [0, 1], 1 the nearest.
class DepthToUnit {
 public:
  static constexpr int kBins = 1024;
  DepthToUnit(const OrganizedView& view, double near_m, double far_m, bool equalize)
      : near_(static_cast<float>(near_m)), inv_span_(static_cast<float>(1.0 / (far_m - near_m))) {
    if (!equalize) return;
    std::vector<double> count(kBins, 0.0);
    double n = 0.0;
    for (std::size_t i = 0; i < view.size(); ++i)
      if (has_depth(view, i)) count[static_cast<std::size_t>(bin(view.raw(i)[2]))] += 1.0, n += 1.0;
    cdf_.assign(kBins + 1, 0.0f);
    for (int b = 0; b < kBins; ++b)
      cdf_[static_cast<std::size_t>(b) + 1] = cdf_[static_cast<std::size_t>(b)] + static_cast<float>(count[static_cast<std::size_t>(b)] / n);
  }
  float operator()(float z) const {
    const float x = std::clamp((z - near_) * inv_span_, 0.0f, 1.0f);
    if (cdf_.empty()) return 1.0f - x;
    const float f = x * kBins;
    const int b = std::min(kBins - 1, static_cast<int>(f));
    const float lo = cdf_[static_cast<std::size_t>(b)], hi = cdf_[static_cast<std::size_t>(b) + 1];
    return 1.0f - (lo + (f - static_cast<float>(b)) * (hi - lo));
  }

 private:
  int bin(float z) const { return std::min(kBins - 1, static_cast<int>(std::clamp((z - near_) * inv_span_, 0.0f, 1.0f) * kBins)); }
  float near_, inv_span_;
  std::vector<float> cdf_;  ///< empty: linear
};

/// |n . ray| at pixel (u, v), the normal from grid differences `step`
/// pixels apart (central, else one-sided, else 1 pixel apart); 1 when undefined.
inline float view_facing(const OrganizedView& view, int u, int v, int step) {
  const auto valid = [&](int uu, int vv) { return view.contains(uu, vv) && has_depth(view, view.index(uu, vv)); };
  const auto diff = [&](int du, int dv) -> Vec3f {
    for (const int k : {step, 1}) {
      const bool fwd = valid(u + k * du, v + k * dv), back = valid(u - k * du, v - k * dv);
      if (fwd && back) return view.point(u + k * du, v + k * dv) - view.point(u - k * du, v - k * dv);
      if (fwd) return view.point(u + k * du, v + k * dv) - view.point(u, v);
      if (back) return view.point(u, v) - view.point(u - k * du, v - k * dv);
    }
    return Vec3f::Zero();
  };
  const Vec3f n = diff(1, 0).cross(diff(0, 1));
  const Vec3f p = view.point(u, v);
  const float d = n.norm() * p.norm();
  return d > 0.0f ? std::abs(n.dot(p)) / d : 1.0f;
}

}  // namespace detail

/// The depth (z) of every pixel through a colour map; see the file comment.
inline ImageResult depth_image(const OrganizedView& view, const DepthImageOptions& options = {}) {
  ImageResult r;
  const auto fail = [&r](ImageStatus s, std::string m) {
    r.status = s;
    r.message = std::move(m);
    return r;
  };
  std::string why;
  if (!options.validate(&why)) return fail(ImageStatus::kInvalidOptions, why);
  if (view.empty()) return fail(ImageStatus::kInvalidCloud, "depth_image: the cloud is empty");
  const std::string size = std::to_string(view.width()) + "x" + std::to_string(view.height());
  if (options.near_m > 0.0) {
    r.near_m = options.near_m;
    r.far_m = options.far_m;
  } else if (!detail::robust_depth_range(view, options.near_percentile, options.far_percentile, &r.near_m, &r.far_m)) {
    return fail(ImageStatus::kNoValidPoints, "depth_image: no valid point in the " + size + " cloud");
  }
  r.image = Image(view.width(), view.height(), options.invalid_colour);
  const detail::DepthToUnit to_unit(view, r.near_m, r.far_m, options.equalize);
  const float ambient = options.ambient;
  for (int v = 0; v < view.height(); ++v) {
    for (int u = 0; u < view.width(); ++u) {
      const std::size_t i = view.index(u, v);
      if (!detail::has_depth(view, i)) continue;
      Rgb8 c = colour_map(options.colour_map, to_unit(view.raw(i)[2]));
      if (options.shade) c = mix(Rgb8{}, c, ambient + (1.0f - ambient) * detail::view_facing(view, u, v, options.shade_step_px));
      r.image.at(u, v) = c;
    }
  }
  return r;
}

/// The cloud's per-point RGB as an image; points without a return are drawn
/// in `invalid_colour`. kNoColours when the cloud has no colours.
inline ImageResult colour_image(const OrganizedCloud& cloud, Rgb8 invalid_colour = {20, 20, 24}) {
  ImageResult r;
  std::string why;
  if (!cloud.validate(&why)) {
    r.status = ImageStatus::kInvalidCloud;
    r.message = "colour_image: " + why;
    return r;
  }
  if (cloud.empty() || !cloud.has_colors()) {
    r.status = cloud.empty() ? ImageStatus::kInvalidCloud : ImageStatus::kNoColours;
    r.message = cloud.empty() ? "colour_image: the cloud is empty" : "colour_image: the cloud has no per-point colours";
    return r;
  }
  r.image = Image(cloud.width, cloud.height, invalid_colour);
  for (int v = 0; v < cloud.height; ++v) {
    for (int u = 0; u < cloud.width; ++u) {
      const std::size_t i = cloud.index(u, v);
      if (!cloud.points[i].allFinite()) continue;
      const auto& c = cloud.colors[i];
      r.image.at(u, v) = {c[0], c[1], c[2]};
    }
  }
  return r;
}

}  // namespace cpatch::viz
