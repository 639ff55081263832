#pragma once
/// \file
/// What a structured-light depth sensor (Kinect class) does to a perfect
/// depth image, with the same numbers as the fit's error model so that the
/// covariances the fit assumes are the ones the simulator produces.
///
/// Per returned pixel with true depth z (sensor frame, along the optical axis):
/// 1. random dropout with probability `random_dropout_probability`;
/// 2. grazing dropout: probability 0 below `grazing_start_deg` of incidence
///    (angle between the surface normal and the viewing ray), rising linearly
///    to 1 at `grazing_end_deg` (the projected pattern smears out);
/// 3. flying (mixed) pixels: a pixel whose clean depth differs from a
///    4-neighbour's by more than `edge_min_jump_m` is at a depth edge; with
///    probability `flying_pixel_probability` its depth becomes
///    z + t (z_nb - z), t ~ U(0, 1), z_nb the neighbour across the largest jump;
/// 4. axial noise in disparity space, as DisparityRangeError models it:
///    d = f b / z, d' = d + n, n ~ N(0, m - s^2/12), then quantised to steps
///    of s = `disparity_step_px` (1/8 px on a Kinect): d'' = s round(d'/s),
///    z' = f b / d''. The quantisation adds variance s^2/12 (Sheppard), so the
///    total disparity variance is m = model.disparity_variance_px2 and
///    sigma_z = model.depth_sigma(z) = sqrt(m) z^2 / (f b) to first order
///    (Kinect defaults: 4.0 mm at 1 m, 16 mm at 2 m, i.e. 0.0040 z^2; for
///    the often-quoted 0.0028 z^2 set model.disparity_variance_px2 to
///    (0.0028 f b)^2 = 0.0148 px^2 here and in the fit; depth steps of
///    s z^2 / (f b) = 2.9 mm at 1 m);
/// 5. lateral noise: the pixel position is off by N(0, p) px on u and v
///    (p = model.pixel_variance_px2), i.e. x' = x z'/z + sqrt(p) z'/f g_u and
///    likewise y, which is the first-order model DisparityRangeError::covariance
///    propagates.
/// Returns outside [min_depth, max_depth] of the renderer become no return.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>

#include "cpatch/sensor/range_error_model.hpp"
#include "cpatch/sim/detail/field_error.hpp"
#include "cpatch/sim/random.hpp"

namespace cpatch::sim {

/// Why a pixel has (or lacks) a point; see RenderResult::states.
enum class PixelState : std::uint8_t {
  kNoHit = 0,           ///< the ray hit nothing
  kValid = 1,           ///< a measured point on the surface the ray hit
  kOutOfRange = 2,      ///< hit outside the sensor's depth range: no return
  kDroppedRandom = 3,   ///< random dropout: no return
  kDroppedGrazing = 4,  ///< grazing incidence dropout: no return
  kFlying = 5,          ///< a mixed pixel at a depth edge: a point between surfaces
};

inline const char* to_string(PixelState s) {
  switch (s) {
    case PixelState::kNoHit: return "no_hit";
    case PixelState::kValid: return "valid";
    case PixelState::kOutOfRange: return "out_of_range";
    case PixelState::kDroppedRandom: return "dropped_random";
    case PixelState::kDroppedGrazing: return "dropped_grazing";
    case PixelState::kFlying: return "flying";
  }
  return "unknown";
}

struct DepthNoiseOptions {
  DisparityRangeError model = DisparityRangeError::kinect();  ///< f, b, p, m: shared with the fit
  bool axial_noise = true;                 ///< Gaussian disparity noise (step 4)
  bool lateral_noise = true;               ///< pixel-position noise (step 5)
  double disparity_step_px = 0.125;        ///< quantisation step s [px]; 0 disables
  double random_dropout_probability = 0.002;
  bool grazing_dropout = true;
  double grazing_start_deg = 70.0;         ///< incidence where dropouts begin
  double grazing_end_deg = 85.0;           ///< incidence where every pixel drops
  double flying_pixel_probability = 0.3;   ///< per edge pixel
  double edge_min_jump_m = 0.02;           ///< depth jump that makes a depth edge [m]

  /// A Kinect / Xtion in an office (the defaults).
  static DepthNoiseOptions kinect() { return {}; }
  /// The hard case: twice the disparity variance (sigma_z x 1.41), more
  /// holes, dropouts from 60 deg, most edge pixels mixed.
  static DepthNoiseOptions harsh() {
    DepthNoiseOptions o;
    o.model.disparity_variance_px2 = 0.06;
    o.model.pixel_variance_px2 = 0.2;
    o.random_dropout_probability = 0.01;
    o.grazing_start_deg = 60.0;
    o.grazing_end_deg = 82.0;
    o.flying_pixel_probability = 0.6;
    return o;
  }

  /// Variance of the Gaussian added to the disparity [px^2]: the model's
  /// variance less what quantisation contributes.
  double gaussian_disparity_variance_px2() const {
    if (!axial_noise) return 0.0;
    return model.disparity_variance_px2 - disparity_step_px * disparity_step_px / 12.0;
  }
  /// Standard deviation of measured depth at true depth z [m], first order.
  double depth_sigma(double z) const {
    const double var = gaussian_disparity_variance_px2() + disparity_step_px * disparity_step_px / 12.0;
    return std::sqrt(var) * z * z / (model.focal_length_px * model.baseline_m);
  }

  bool validate(std::string* why = nullptr) const {
    const char* t = "DepthNoiseOptions";
    if (!model.validate(why)) return false;
    const double q = disparity_step_px * disparity_step_px / 12.0;
    if (!(std::isfinite(disparity_step_px) && disparity_step_px >= 0.0) ||
        (axial_noise && q >= model.disparity_variance_px2))
      return detail::field_error(why, t, "disparity_step_px", disparity_step_px,
                                 ">= 0 with step^2 / 12 < model.disparity_variance_px2 = " +
                                     detail::number(model.disparity_variance_px2));
    auto prob = [](double p) { return std::isfinite(p) && p >= 0.0 && p <= 1.0; };
    if (!prob(random_dropout_probability))
      return detail::field_error(why, t, "random_dropout_probability", random_dropout_probability, "in [0, 1]");
    if (!(std::isfinite(grazing_start_deg) && grazing_start_deg >= 0.0 && grazing_start_deg < 90.0))
      return detail::field_error(why, t, "grazing_start_deg", grazing_start_deg, "in [0, 90)");
    if (!(std::isfinite(grazing_end_deg) && grazing_end_deg > grazing_start_deg && grazing_end_deg <= 90.0))
      return detail::field_error(why, t, "grazing_end_deg", grazing_end_deg,
                                 "in (grazing_start_deg = " + detail::number(grazing_start_deg) + ", 90]");
    if (!prob(flying_pixel_probability))
      return detail::field_error(why, t, "flying_pixel_probability", flying_pixel_probability, "in [0, 1]");
    if (!(std::isfinite(edge_min_jump_m) && edge_min_jump_m > 0.0))
      return detail::field_error(why, t, "edge_min_jump_m", edge_min_jump_m, "> 0");
    return true;
  }
};

/// Draws the sensor's errors of steps 1-5 for one pixel after another, with
/// the options' constants worked out once. Deterministic: the same options,
/// seed and sequence of calls give the same numbers everywhere (random.hpp).
class DepthNoiseSampler {
 public:
  DepthNoiseSampler(const DepthNoiseOptions& o, std::uint64_t seed)
      : o_(o), rng_(seed), fb_(o.model.focal_length_px * o.model.baseline_m),
        sigma_d_(std::sqrt(std::max(0.0, o.gaussian_disparity_variance_px2()))),
        inv_step_(o.disparity_step_px > 0.0 ? 1.0 / o.disparity_step_px : 0.0),
        lateral_(o.lateral_noise ? std::sqrt(o.model.pixel_variance_px2) / o.model.focal_length_px : 0.0),
        cos_start_(std::cos(o.grazing_start_deg * kPi<double> / 180.0)),
        cos_end_(std::cos(o.grazing_end_deg * kPi<double> / 180.0)),
        log_keep_(o.random_dropout_probability > 0.0 && o.random_dropout_probability < 1.0
                      ? detail::portable_log(1.0 - o.random_dropout_probability)
                      : 0.0) {
    draw_gap();
  }

  /// Step 1 for the next pixel with a surface. The gaps between dropouts
  /// are drawn from their geometric law (one draw per dropout, not per
  /// pixel); the pixels are still independent Bernoulli trials.
  bool random_dropout() {
    if (o_.random_dropout_probability <= 0.0) return false;
    if (o_.random_dropout_probability >= 1.0) return true;
    if (gap_ > 0) {
      --gap_;
      return false;
    }
    draw_gap();
    return true;
  }

  /// Probability of step 2 at `cos_incidence` = |n . ray|.
  double grazing_probability(double cos_incidence) const {
    if (!o_.grazing_dropout || cos_incidence >= cos_start_) return 0.0;
    if (cos_incidence <= cos_end_) return 1.0;
    const double angle_deg = std::acos(std::max(0.0, cos_incidence)) * (180.0 / kPi<double>);
    const double ramp = (angle_deg - o_.grazing_start_deg) / (o_.grazing_end_deg - o_.grazing_start_deg);
    return std::min(1.0, std::max(0.0, ramp));
  }
  bool grazing_dropout(double cos_incidence) {
    const double p = grazing_probability(cos_incidence);
    return p > 0.0 && (p >= 1.0 || rng_.uniform() < p);
  }

  /// Step 3: given the depth across an edge (NaN: not at an edge), maybe
  /// mixes *z toward it; true when it did.
  bool flying(double partner_depth, double* z) {
    if (!(o_.flying_pixel_probability > 0.0) || !std::isfinite(partner_depth)) return false;
    if (!(rng_.uniform() < o_.flying_pixel_probability)) return false;
    *z += rng_.uniform() * (partner_depth - *z);
    return true;
  }

  /// Step 4: the reported depth for true depth z > 0 (infinity when the
  /// noisy disparity is not positive).
  double measured_depth(double z) {
    double d = fb_ / z;
    if (o_.axial_noise) d += sigma_d_ * rng_.normal();
    if (o_.disparity_step_px > 0.0) d = o_.disparity_step_px * std::nearbyint(d * inv_step_);
    return d > 0.0 ? fb_ / d : std::numeric_limits<double>::infinity();
  }

  /// Step 5: lateral offsets [m] of a point at measured depth z.
  void lateral(double z, double* dx, double* dy) {
    if (lateral_ == 0.0) {
      *dx = *dy = 0.0;
      return;
    }
    const double s = lateral_ * z;
    double gu = 0.0, gv = 0.0;
    rng_.normal_pair(&gu, &gv);
    *dx = s * gu;
    *dy = s * gv;
  }

 private:
  void draw_gap() {
    if (log_keep_ == 0.0) return;
    // Pixels kept before the next dropout: floor(log U / log(1 - p)), U in (0, 1].
    const double g = std::floor(detail::portable_log(1.0 - rng_.uniform()) / log_keep_);
    gap_ = g < 1e15 ? static_cast<std::int64_t>(g) : std::int64_t(1) << 50;
  }

  DepthNoiseOptions o_;
  Rng rng_;
  double fb_, sigma_d_, inv_step_, lateral_, cos_start_, cos_end_, log_keep_;
  std::int64_t gap_ = 0;
};

/// The clean depth across the largest jump above `edge_min_jump_m` among the
/// 4-neighbours of pixel (u, v), or NaN when the pixel is not at a depth
/// edge. `depth` is row-major width x height; non-finite means no surface.
inline double depth_edge_partner(const double* depth, int width, int height, int u, int v, double edge_min_jump_m) {
  const double z = depth[static_cast<std::size_t>(v) * width + u];
  double best = std::numeric_limits<double>::quiet_NaN(), best_jump = edge_min_jump_m;
  const int du[4] = {-1, 1, 0, 0}, dv[4] = {0, 0, -1, 1};
  for (int k = 0; k < 4; ++k) {
    const int x = u + du[k], y = v + dv[k];
    if (x < 0 || y < 0 || x >= width || y >= height) continue;
    const double zn = depth[static_cast<std::size_t>(y) * width + x];
    if (!std::isfinite(zn)) continue;
    const double jump = std::abs(zn - z);
    if (jump > best_jump) best_jump = jump, best = zn;
  }
  return best;
}

}  // namespace cpatch::sim
