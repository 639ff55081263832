#pragma once
/// \file
/// Ray casting a Scene into an organized cloud, as a pinhole depth sensor at
/// T_world_sensor sees it.
///
/// One ray per pixel through the pixel centre (u, v integer, the convention
/// of PinholeIntrinsics::back_project), scaled so that the ray parameter is
/// the depth along the optical axis. The loop is object-order: each part's
/// local bounding box is projected to a pixel rectangle and only the rays in
/// it are intersected with that part (exact intersection, depth test against
/// the buffer), so a small torus costs only the pixels it covers and the
/// shape dispatch happens once per part, not per pixel. Depth noise
/// (depth_noise.hpp) is applied to the clean depth image afterwards.
///
/// Thread safety: a Renderer holds scratch buffers; use one per thread.
/// render() allocates nothing once warm (same image size, reused result).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "cpatch/cloud/organized_cloud.hpp"
#include "cpatch/core/rigid_transform.hpp"
#include "cpatch/sensor/pinhole_intrinsics.hpp"
#include "cpatch/sim/depth_noise.hpp"
#include "cpatch/sim/intersect.hpp"
#include "cpatch/sim/random.hpp"
#include "cpatch/sim/scene.hpp"

namespace cpatch::sim {

struct RenderOptions {
  bool colors = true;        ///< fill cloud.colors (Lambert shading of each part's colour)
  bool labels = true;        ///< fill cloud.labels (0 where there is no point)
  double min_depth_m = 0.4;  ///< nearer returns are dropped (Kinect: about 0.4-0.5 m)
  double max_depth_m = 6.0;  ///< farther returns are dropped
  std::optional<DepthNoiseOptions> noise = DepthNoiseOptions::kinect();  ///< nullopt: exact depths
  std::uint64_t seed = 0;    ///< seeds the noise; same seed, same cloud

  bool validate(std::string* why = nullptr) const {
    if (!(std::isfinite(min_depth_m) && min_depth_m > 0.0))
      return detail::field_error(why, "RenderOptions", "min_depth_m", min_depth_m, "> 0");
    if (!(max_depth_m > min_depth_m))  // also rejects NaN; +inf allowed
      return detail::field_error(why, "RenderOptions", "max_depth_m", max_depth_m,
                                 "> min_depth_m = " + detail::number(min_depth_m));
    if (noise && !noise->validate(why)) return false;
    return true;
  }
};

enum class RenderStatus { kOk, kInvalidOptions, kInvalidIntrinsics, kInvalidSensorPose, kInvalidScene };

inline const char* to_string(RenderStatus s) {
  switch (s) {
    case RenderStatus::kOk: return "ok";
    case RenderStatus::kInvalidOptions: return "invalid_options";
    case RenderStatus::kInvalidIntrinsics: return "invalid_intrinsics";
    case RenderStatus::kInvalidSensorPose: return "invalid_sensor_pose";
    case RenderStatus::kInvalidScene: return "invalid_scene";
  }
  return "unknown";
}

/// The rendered frame. cloud.labels name the surface hit at each pixel
/// centre where there is a point (0 where there is none); a flying pixel
/// keeps the label of its own surface although its point lies between two
/// surfaces, so evaluation that needs exact surface points should skip
/// states == kFlying.
struct RenderResult {
  RenderStatus status = RenderStatus::kOk;
  std::string message;                     ///< one line; empty on success
  OrganizedCloud cloud;                    ///< sensor frame; intrinsics set; NaN = no return
  std::vector<PixelState> states;          ///< per pixel: why it has (or lacks) a point
  std::vector<float> true_depth;           ///< noise-free depth of the surface at the pixel centre, NaN if none [m]
  std::vector<std::uint32_t> true_labels;  ///< label of that surface whether or not it returned, 0 if none
  bool ok() const { return status == RenderStatus::kOk; }
};

/// Pixel rectangle [u0, u1] x [v0, v1] (inclusive); empty when u0 > u1.
struct PixelRect {
  int u0 = 0, v0 = 0, u1 = -1, v1 = -1;
  bool empty() const { return u0 > u1 || v0 > v1; }
};

/// A conservative pixel rectangle around the projection of a part's local
/// bounding box: the whole image when the box straddles the image plane z = 0.
inline PixelRect screen_bounds(const LocalBounds& b, const RigidTransformd& T_sensor_part, const PinholeIntrinsics& K) {
  double umin = std::numeric_limits<double>::infinity(), vmin = umin, umax = -umin, vmax = -umin;
  int behind = 0;
  for (int i = 0; i < 8; ++i) {
    const Vec3d c((i & 1) ? b.hi.x() : b.lo.x(), (i & 2) ? b.hi.y() : b.lo.y(), (i & 4) ? b.hi.z() : b.lo.z());
    const Vec3d p = T_sensor_part * c;
    if (p.z() <= 1e-9) {
      ++behind;
      continue;
    }
    const double u = K.fx * p.x() / p.z() + K.cx, v = K.fy * p.y() / p.z() + K.cy;
    umin = std::min(umin, u), umax = std::max(umax, u), vmin = std::min(vmin, v), vmax = std::max(vmax, v);
  }
  if (behind == 8) return {};
  if (behind > 0) return {0, 0, K.width - 1, K.height - 1};
  PixelRect r;
  r.u0 = static_cast<int>(std::max(0.0, std::floor(umin) - 1.0));
  r.v0 = static_cast<int>(std::max(0.0, std::floor(vmin) - 1.0));
  r.u1 = static_cast<int>(std::min(K.width - 1.0, std::ceil(umax) + 1.0));
  r.v1 = static_cast<int>(std::min(K.height - 1.0, std::ceil(vmax) + 1.0));
  return r;
}

class Renderer {
 public:
  /// Renders `scene` seen from T_world_sensor into *out (reusing its
  /// buffers). On invalid input out->status says which and out->message why;
  /// the cloud is then empty.
  void render(const Scene& scene, const RigidTransformd& T_world_sensor, const PinholeIntrinsics& K,
              const RenderOptions& options, RenderResult* out) {
    if (!check(scene, T_world_sensor, K, options, out)) return;
    prepare(K, out);
    const RigidTransformd T_sensor_world = T_world_sensor.inverse();
    for (std::size_t i = 0; i < scene.parts.size(); ++i) {
      const Part& part = scene.parts[i];
      const RigidTransformd T_sensor_part = T_sensor_world * part.T_world_part;
      const PixelRect rect = screen_bounds(local_bounds(part.shape), T_sensor_part, K);
      if (rect.empty()) continue;
      std::visit([&](const auto& s) { cast_part(s, static_cast<int>(i), T_sensor_part, rect, K.width); }, part.shape);
    }
    finish(scene, K, options, out);
  }

  RenderResult render(const Scene& scene, const RigidTransformd& T_world_sensor, const PinholeIntrinsics& K,
                      const RenderOptions& options = {}) {
    RenderResult r;
    render(scene, T_world_sensor, K, options, &r);
    return r;
  }

 private:
  static bool check(const Scene& scene, const RigidTransformd& T, const PinholeIntrinsics& K, const RenderOptions& o,
                    RenderResult* out) {
    auto fail = [&](RenderStatus s, const std::string& m) {
      out->status = s;
      out->message = m;
      out->cloud = OrganizedCloud();
      out->states.clear(), out->true_depth.clear(), out->true_labels.clear();
      return false;
    };
    std::string why;
    if (!o.validate(&why)) return fail(RenderStatus::kInvalidOptions, why);
    if (!K.validate(&why)) return fail(RenderStatus::kInvalidIntrinsics, why);
    if (!is_rigid(T)) return fail(RenderStatus::kInvalidSensorPose, "T_world_sensor is not a finite rigid transform");
    if (!scene.validate(&why)) return fail(RenderStatus::kInvalidScene, why);
    out->status = RenderStatus::kOk;
    out->message.clear();
    return true;
  }

  void prepare(const PinholeIntrinsics& K, RenderResult* out) {
    const std::size_t n = static_cast<std::size_t>(K.width) * static_cast<std::size_t>(K.height);
    depth_.assign(n, std::numeric_limits<double>::infinity());
    part_.assign(n, -1);
    cos_.resize(n);
    xs_.resize(K.width);
    ys_.resize(K.height);
    for (int u = 0; u < K.width; ++u) xs_[u] = (u - K.cx) / K.fx;
    for (int v = 0; v < K.height; ++v) ys_[v] = (v - K.cy) / K.fy;
    out->cloud.width = K.width;
    out->cloud.height = K.height;
    out->cloud.intrinsics = K;
    out->cloud.points.resize(n);
    out->states.resize(n);
    out->true_depth.resize(n);
    out->true_labels.resize(n);
  }

  /// The per-part pixel loop, one instantiation per shape type.
  template <typename ShapeT>
  void cast_part(const ShapeT& shape, int index, const RigidTransformd& T_sensor_part, const PixelRect& rect,
                 int width) {
    const Mat3d Rt = T_sensor_part.rotation.transpose();
    const Vec3d o = -(Rt * T_sensor_part.translation);  // the sensor origin in the part frame
    const Vec3d cx = Rt.col(0), cy = Rt.col(1), cz = Rt.col(2);
    for (int v = rect.v0; v <= rect.v1; ++v) {
      const Vec3d row = cz + ys_[v] * cy;
      std::size_t idx = static_cast<std::size_t>(v) * width + rect.u0;
      for (int u = rect.u0; u <= rect.u1; ++u, ++idx) {
        const Vec3d d = row + xs_[u] * cx;  // R^T (x_n, y_n, 1)
        Hit hit;
        if (!intersect(shape, o, d, 1e-9, depth_[idx], &hit)) continue;
        depth_[idx] = hit.t;
        part_[idx] = index;
        cos_[idx] = static_cast<float>(std::abs(hit.normal.dot(d)) / d.norm());
      }
    }
  }

  void finish(const Scene& scene, const PinholeIntrinsics& K, const RenderOptions& o, RenderResult* out) {
    const std::size_t n = depth_.size();
    OrganizedCloud& cloud = out->cloud;
    if (o.colors) cloud.colors.resize(n); else cloud.colors.clear();
    if (o.labels) cloud.labels.resize(n); else cloud.labels.clear();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::optional<DepthNoiseSampler> noise;
    if (o.noise) noise.emplace(*o.noise, o.seed);
    for (int v = 0; v < K.height; ++v) {
      for (int u = 0; u < K.width; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * K.width + u;
        const int p = part_[i];
        const std::uint32_t label = p >= 0 ? scene.parts[p].label : kLabelNoReturn;
        out->true_depth[i] = p >= 0 ? static_cast<float>(depth_[i]) : nan;
        out->true_labels[i] = label;
        Vec3d point;
        const PixelState state = p < 0 ? PixelState::kNoHit : measure(o, noise ? &*noise : nullptr, K, u, v, &point);
        out->states[i] = state;
        const bool returned = state == PixelState::kValid || state == PixelState::kFlying;
        cloud.points[i] = returned ? Vec3f(point.cast<float>()) : Vec3f::Constant(nan);
        if (o.labels) cloud.labels[i] = returned ? label : kLabelNoReturn;
        if (o.colors) cloud.colors[i] = returned ? shade(scene.parts[p].color, cos_[i]) : Rgb{{0, 0, 0}};
      }
    }
  }

  /// The sensor's reading at a pixel whose ray hit a surface.
  PixelState measure(const RenderOptions& o, DepthNoiseSampler* noise, const PinholeIntrinsics& K, int u, int v,
                     Vec3d* point) const {
    const std::size_t i = static_cast<std::size_t>(v) * K.width + u;
    double z = depth_[i];
    if (noise == nullptr) {
      if (z < o.min_depth_m || z > o.max_depth_m) return PixelState::kOutOfRange;
      *point = Vec3d(xs_[u] * z, ys_[v] * z, z);
      return PixelState::kValid;
    }
    if (noise->random_dropout()) return PixelState::kDroppedRandom;
    if (noise->grazing_dropout(cos_[i])) return PixelState::kDroppedGrazing;
    PixelState state = PixelState::kValid;
    if (o.noise->flying_pixel_probability > 0.0 &&
        noise->flying(depth_edge_partner(depth_.data(), K.width, K.height, u, v, o.noise->edge_min_jump_m), &z))
      state = PixelState::kFlying;
    const double zm = noise->measured_depth(z);
    if (!(zm >= o.min_depth_m && zm <= o.max_depth_m)) return PixelState::kOutOfRange;
    double dx = 0.0, dy = 0.0;
    noise->lateral(zm, &dx, &dy);
    *point = Vec3d(xs_[u] * zm + dx, ys_[v] * zm + dy, zm);
    return state;
  }

  static Rgb shade(const Rgb& c, float cos_incidence) {
    const float k = 0.35f + 0.65f * cos_incidence;
    return {{static_cast<std::uint8_t>(c[0] * k + 0.5f), static_cast<std::uint8_t>(c[1] * k + 0.5f),
             static_cast<std::uint8_t>(c[2] * k + 0.5f)}};
  }

  std::vector<double> depth_;
  std::vector<int> part_;
  std::vector<float> cos_;
  std::vector<double> xs_, ys_;
};

/// One-shot rendering (allocates its buffers; keep a Renderer for a stream of frames).
inline RenderResult render(const Scene& scene, const RigidTransformd& T_world_sensor,
                           const PinholeIntrinsics& K = PinholeIntrinsics::kinect_vga(),
                           const RenderOptions& options = {}) {
  Renderer r;
  return r.render(scene, T_world_sensor, K, options);
}

}  // namespace cpatch::sim
