#pragma once
/// \file
/// The picture of one frame's result: on a background image (depth_image()
/// or colour_image() of the frame), the detected circles, every patch filled
/// and outlined in its status colour, the chosen grasp frame prominent on
/// top, and a legend of the statuses shown with their counts.
///
/// \code
///   viz::OverlayScene scene;
///   scene.circles.push_back(valve_circle);                         // Circle3d, sensor frame
///   scene.patches.push_back({patch, PatchStatus::kAccepted, 3});
///   scene.T_sensor_grasp = grasp.T_sensor_hand;                     // optional
///   viz::Image image = viz::depth_image(view, grey).image;
///   std::string why;
///   if (!viz::draw_overlay(image, intrinsics, scene, {}, &why)) ...
/// \endcode
///
/// Drawing order: patches from the far ones to the near ones (so a near
/// patch is never hidden under a far one), the selected patch last and
/// thicker; then the circles, dashed so the patches on them show through;
/// then the grasp frame, then the legend.

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "cpatch/core/patch.hpp"
#include "cpatch/detect/shapes.hpp"
#include "cpatch/sensor/pinhole_intrinsics.hpp"
#include "cpatch/viz/draw.hpp"
#include "cpatch/viz/image.hpp"
#include "cpatch/refine/patch_status.hpp"
#include "cpatch/viz/status_colours.hpp"
#include "cpatch/viz/text.hpp"

namespace cpatch::viz {

struct OverlayPatch {
  Patchd patch;
  PatchStatus status = PatchStatus::kAccepted;
  int label = -1;  ///< number written beside the patch (e.g. its seed index); -1: none
};

struct OverlayScene {
  std::vector<Circle3d> circles;                ///< detected circles, sensor frame
  std::vector<OverlayPatch> patches;
  std::optional<RigidTransformd> T_sensor_grasp;  ///< the chosen hand pose, drawn as a frame
  std::string title;                            ///< one line at the bottom-left; empty: none
};

struct OverlayOptions {
  float fill_alpha = 0.4f;                ///< opacity of patch fills, [0, 1]
  float selected_fill_alpha = 0.6f;       ///< opacity of the selected patch's fill, [0, 1]
  double outline_width_px = 1.5;          ///< patch outlines
  double selected_outline_width_px = 3.5;  ///< the selected patch's outline
  double circle_width_px = 2.0;
  Rgb8 circle_colour{255, 255, 255};
  double grasp_axis_length_m = 0.08;      ///< [m]
  double grasp_axis_width_px = 3.0;
  bool legend = true;                     ///< statuses present, with counts, top-left
  bool labels = true;                     ///< OverlayPatch::label beside each patch
  int text_scale = 1;                     ///< legend, labels and title, in [1, 8]

  bool validate(std::string* why = nullptr) const {
    const auto fail = [why](const std::string& field, double value, const char* range) {
      if (why) *why = "OverlayOptions: " + field + " = " + std::to_string(value) + ", allowed " + range;
      return false;
    };
    if (!(fill_alpha >= 0.0f && fill_alpha <= 1.0f)) return fail("fill_alpha", fill_alpha, "[0, 1]");
    if (!(selected_fill_alpha >= 0.0f && selected_fill_alpha <= 1.0f))
      return fail("selected_fill_alpha", selected_fill_alpha, "[0, 1]");
    if (!(outline_width_px > 0.0 && outline_width_px <= 64.0)) return fail("outline_width_px", outline_width_px, "(0, 64]");
    if (!(selected_outline_width_px > 0.0 && selected_outline_width_px <= 64.0))
      return fail("selected_outline_width_px", selected_outline_width_px, "(0, 64]");
    if (!(circle_width_px > 0.0 && circle_width_px <= 64.0)) return fail("circle_width_px", circle_width_px, "(0, 64]");
    if (!(std::isfinite(grasp_axis_length_m) && grasp_axis_length_m > 0.0))
      return fail("grasp_axis_length_m", grasp_axis_length_m, "finite and > 0");
    if (!(grasp_axis_width_px > 0.0 && grasp_axis_width_px <= 64.0))
      return fail("grasp_axis_width_px", grasp_axis_width_px, "(0, 64]");
    if (text_scale < 1 || text_scale > 8) return fail("text_scale", text_scale, "[1, 8]");
    return true;
  }
};

namespace detail {

inline bool check_scene(const OverlayScene& scene, std::string* why) {
  const auto fail = [why](const std::string& m) {
    if (why) *why = "draw_overlay: " + m;
    return false;
  };
  for (std::size_t k = 0; k < scene.circles.size(); ++k) {
    const Circle3d& c = scene.circles[k];
    if (!(c.centre.allFinite() && c.normal.allFinite() && std::isfinite(c.radius) && c.radius > 0.0 &&
          c.normal.norm() > 0.0))
      return fail("circle " + std::to_string(k) + " is not finite or has no radius or normal");
  }
  if (scene.T_sensor_grasp &&
      !(scene.T_sensor_grasp->rotation.allFinite() && scene.T_sensor_grasp->translation.allFinite()))
    return fail("the grasp pose is not finite");
  return true;
}

inline void draw_overlay_patch(Image& image, const PinholeIntrinsics& K, const OverlayPatch& p,
                               const OverlayOptions& o) {
  const bool selected = p.status == PatchStatus::kSelected;
  const Rgb8 colour = status_colour(p.status);
  const std::vector<Vec3d> boundary = patch_boundary(p.patch);
  fill_polygon_3d(image, K, boundary, colour, selected ? o.selected_fill_alpha : o.fill_alpha);
  const double width = selected ? o.selected_outline_width_px : o.outline_width_px;
  draw_polyline_3d(image, K, boundary, true, {Rgb8{0, 0, 0}, width + 1.5, 0.7f});
  draw_polyline_3d(image, K, boundary, true, {colour, width, 1.0f});
  if (!o.labels || p.label < 0 || p.patch.center().z() < kNearPlane_m) return;
  // Label just right of the boundary's rightmost projected point.
  const std::vector<Vec2d> px = project_polygon(K, boundary);
  if (px.empty()) return;
  double left = px[0].x(), right = px[0].x(), top = px[0].y(), bottom = px[0].y();
  for (const Vec2d& q : px) {
    left = std::min(left, q.x()), right = std::max(right, q.x());
    top = std::min(top, q.y()), bottom = std::max(bottom, q.y());
  }
  const double mid = 0.5 * (top + bottom);
  if (!(right > -64.0 && left < image.width() + 64.0 && mid > -64.0 && mid < image.height() + 64.0)) return;
  const std::string text = std::to_string(p.label);
  const int w = text_width(text, o.text_scale);
  // Right of the patch, or left of it when that would leave the image.
  const int u = right + 3 + w < image.width() ? static_cast<int>(right) + 3 : static_cast<int>(left) - 3 - w;
  TextStyle ts;  // white on a dark halo: legible over any fill
  ts.scale = o.text_scale;
  draw_text(image, u, static_cast<int>(mid) - 3 * o.text_scale, text, ts);
}

/// Dashed, over the patches (which usually sit on it), with a dot at the centre.
inline void draw_detected_circle(Image& image, const PinholeIntrinsics& K, const Circle3d& c, const OverlayOptions& o) {
  const std::vector<Vec3d> pts = circle_points(c, 96);
  std::vector<Vec3d> dash(3);
  for (std::size_t k = 0; k < pts.size(); k += 4) {  // 24 dashes, each half of its 4-sample period
    for (std::size_t j = 0; j < 3; ++j) dash[j] = pts[(k + j) % pts.size()];
    draw_polyline_3d(image, K, dash, false, {Rgb8{0, 0, 0}, o.circle_width_px + 2.0, 0.6f});
    draw_polyline_3d(image, K, dash, false, {o.circle_colour, o.circle_width_px, 1.0f});
  }
  Vec2d pc, unused;
  if (c.centre.z() >= kNearPlane_m && project_segment(K, c.centre, c.centre, &pc, &unused)) {
    fill_disc(image, pc, 3.5, Rgb8{0, 0, 0}, 0.6f);
    fill_disc(image, pc, 2.5, o.circle_colour);
  }
}

inline void draw_status_legend(Image& image, const OverlayScene& scene, const OverlayOptions& o) {
  std::array<int, kPatchStatusCount> count{};
  for (const OverlayPatch& p : scene.patches) ++count[static_cast<std::size_t>(p.status)];
  std::vector<LegendEntry> entries;
  for (int k = 0; k < kPatchStatusCount; ++k) {
    if (count[static_cast<std::size_t>(k)] == 0) continue;
    const auto s = static_cast<PatchStatus>(k);
    std::string label = to_string(s);
    std::replace(label.begin(), label.end(), '_', ' ');
    entries.push_back({label + " " + std::to_string(count[static_cast<std::size_t>(k)]), status_colour(s)});
  }
  if (!scene.circles.empty()) entries.push_back({"detected circle", o.circle_colour});
  LegendOptions lo;
  lo.scale = o.text_scale;
  draw_legend(image, entries, lo);
}

}  // namespace detail

/// Draws `scene` over `image` (see the file comment). False, with the
/// reason in `why` and the image untouched, when the options or the
/// intrinsics are invalid or the scene holds a non-finite circle or pose.
inline bool draw_overlay(Image& image, const PinholeIntrinsics& K, const OverlayScene& scene,
                         const OverlayOptions& options = {}, std::string* why = nullptr) {
  std::string reason;
  if (!options.validate(&reason) || !K.validate(&reason) || !detail::check_scene(scene, &reason)) {
    if (why) *why = reason;
    return false;
  }
  // Far to near, the selected patches last: the order in which they may hide each other.
  std::vector<std::size_t> order(scene.patches.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const OverlayPatch& pa = scene.patches[a];
    const OverlayPatch& pb = scene.patches[b];
    const bool sa = pa.status == PatchStatus::kSelected, sb = pb.status == PatchStatus::kSelected;
    if (sa != sb) return sb;
    return pa.patch.center().z() > pb.patch.center().z();
  });
  for (const std::size_t k : order) detail::draw_overlay_patch(image, K, scene.patches[k], options);
  for (const Circle3d& c : scene.circles) detail::draw_detected_circle(image, K, c, options);
  if (scene.T_sensor_grasp) {
    FrameStyle fs;
    fs.axis_length_m = options.grasp_axis_length_m;
    fs.width_px = options.grasp_axis_width_px;
    draw_frame(image, K, *scene.T_sensor_grasp, fs);
  }
  if (options.legend) detail::draw_status_legend(image, scene, options);
  if (!scene.title.empty()) {
    TextStyle ts;
    ts.scale = options.text_scale;
    draw_text(image, 8, image.height() - 8 - kGlyphHeight * options.text_scale, scene.title, ts);
  }
  return true;
}

}  // namespace cpatch::viz
