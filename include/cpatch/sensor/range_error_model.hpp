#pragma once
/// \file
/// Per-point 3x3 covariance from a range-sensor error model: the weights of
/// the patch fit.
///
/// Four models, each a small value type with `covariance(p_sensor)`:
/// - ConstantRangeError, LinearRangeError, QuadraticRangeError: a standard
///   deviation along the viewing ray that is constant, linear or quadratic
///   in range, plus a lateral deviation proportional to range (the pixel
///   footprint);
/// - DisparityRangeError: the stereo / structured-light model of Murray and
///   Little. The point is back-projected to (u, v, d = f b / z) with pixel
///   variance p on u and v and disparity variance m on d, and propagated to
///   first order: Sigma = J diag(p, p, m) J^T, J = d(x, y, z)/d(u, v, d).
///   Kinect defaults: f = 580 px, b = 0.075 m, p = 0.12 px^2, m = 0.03 px^2,
///   which give about 4 mm along z at 1 m, growing with z^2.
///
/// `SensorModel` is a variant over the four; `covariance(model, p)` visits it.

#include <cmath>
#include <string>
#include <variant>

#include "cpatch/core/types.hpp"

namespace cpatch {

namespace detail {
inline bool fail_field(std::string* why, const char* model, const char* field, double value, const char* expected) {
  if (why) *why = std::string(model) + "." + field + " = " + std::to_string(value) + ", expected " + expected;
  return false;
}

/// sigma_axial^2 r r^T + sigma_lateral^2 (I - r r^T) for the unit ray r toward p.
template <typename S>
Mat3<S> ray_aligned_covariance(const Vec3<S>& p, S sigma_axial, S sigma_lateral) {
  const S range = p.norm();
  const Vec3<S> r = range > S(0) ? Vec3<S>(p / range) : Vec3<S>::UnitZ();
  const S a2 = sigma_axial * sigma_axial, l2 = sigma_lateral * sigma_lateral;
  return l2 * Mat3<S>::Identity() + (a2 - l2) * (r * r.transpose());
}
}  // namespace detail

/// sigma_axial = sigma [m] at every range.
struct ConstantRangeError {
  double sigma = 0.002;                  ///< along the ray [m]
  double lateral_per_metre = 0.0006;     ///< lateral sigma per metre of range [m/m]
  bool validate(std::string* why = nullptr) const {
    if (!(std::isfinite(sigma) && sigma > 0)) return detail::fail_field(why, "ConstantRangeError", "sigma", sigma, "> 0");
    if (!(std::isfinite(lateral_per_metre) && lateral_per_metre >= 0))
      return detail::fail_field(why, "ConstantRangeError", "lateral_per_metre", lateral_per_metre, ">= 0");
    return true;
  }
  template <typename S>
  Mat3<S> covariance(const Vec3<S>& p) const {
    return detail::ray_aligned_covariance<S>(p, S(sigma), S(lateral_per_metre) * p.norm());
  }
};

/// sigma_axial = sigma_per_metre * range.
struct LinearRangeError {
  double sigma_per_metre = 0.003;        ///< [m/m]
  double lateral_per_metre = 0.0006;     ///< [m/m]
  bool validate(std::string* why = nullptr) const {
    if (!(std::isfinite(sigma_per_metre) && sigma_per_metre > 0))
      return detail::fail_field(why, "LinearRangeError", "sigma_per_metre", sigma_per_metre, "> 0");
    if (!(std::isfinite(lateral_per_metre) && lateral_per_metre >= 0))
      return detail::fail_field(why, "LinearRangeError", "lateral_per_metre", lateral_per_metre, ">= 0");
    return true;
  }
  template <typename S>
  Mat3<S> covariance(const Vec3<S>& p) const {
    const S range = p.norm();
    return detail::ray_aligned_covariance<S>(p, S(sigma_per_metre) * range, S(lateral_per_metre) * range);
  }
};

/// sigma_axial = sigma_per_metre2 * range^2 (a Kinect is about 0.0028 m / m^2).
struct QuadraticRangeError {
  double sigma_per_metre2 = 0.0028;      ///< [1/m]
  double lateral_per_metre = 0.0006;     ///< [m/m]
  bool validate(std::string* why = nullptr) const {
    if (!(std::isfinite(sigma_per_metre2) && sigma_per_metre2 > 0))
      return detail::fail_field(why, "QuadraticRangeError", "sigma_per_metre2", sigma_per_metre2, "> 0");
    if (!(std::isfinite(lateral_per_metre) && lateral_per_metre >= 0))
      return detail::fail_field(why, "QuadraticRangeError", "lateral_per_metre", lateral_per_metre, ">= 0");
    return true;
  }
  template <typename S>
  Mat3<S> covariance(const Vec3<S>& p) const {
    const S range = p.norm();
    return detail::ray_aligned_covariance<S>(p, S(sigma_per_metre2) * range * range, S(lateral_per_metre) * range);
  }
};

/// Murray and Little's stereo / structured-light model.
struct DisparityRangeError {
  double focal_length_px = 580.0;        ///< f [px]
  double baseline_m = 0.075;             ///< b [m]
  double pixel_variance_px2 = 0.12;      ///< p [px^2]
  double disparity_variance_px2 = 0.03;  ///< m [px^2]

  static DisparityRangeError kinect() { return {}; }

  bool validate(std::string* why = nullptr) const {
    if (!(std::isfinite(focal_length_px) && focal_length_px > 0))
      return detail::fail_field(why, "DisparityRangeError", "focal_length_px", focal_length_px, "> 0");
    if (!(std::isfinite(baseline_m) && baseline_m > 0))
      return detail::fail_field(why, "DisparityRangeError", "baseline_m", baseline_m, "> 0");
    if (!(std::isfinite(pixel_variance_px2) && pixel_variance_px2 >= 0))
      return detail::fail_field(why, "DisparityRangeError", "pixel_variance_px2", pixel_variance_px2, ">= 0");
    if (!(std::isfinite(disparity_variance_px2) && disparity_variance_px2 > 0))
      return detail::fail_field(why, "DisparityRangeError", "disparity_variance_px2", disparity_variance_px2, "> 0");
    return true;
  }

  /// Standard deviation of depth z at depth z [m] (sqrt(m) z^2 / (f b)).
  double depth_sigma(double z) const { return std::sqrt(disparity_variance_px2) * z * z / (focal_length_px * baseline_m); }

  /// Requires p.z() > 0 (a point in front of the sensor). With
  /// J = [[z/f, 0, c], [0, z/f, d], [0, 0, t]], t = dz/dd = -z^2 / (f b),
  /// c = x t / z, d = y t / z, the six entries of J diag(p, p, m) J^T are
  /// written out: each is one fixed scalar expression, so every inlined
  /// copy computes the same bits (a matrix product may be vectorised
  /// differently in different contexts), and the result is exactly
  /// symmetric.
  template <typename S>
  Mat3<S> covariance(const Vec3<S>& p) const {
    const S f = S(focal_length_px), pv = S(pixel_variance_px2), m = S(disparity_variance_px2);
    const S z = p.z();
    const S a = z / f;
    const S t = -z * z / (f * S(baseline_m));  // z = f b / d
    const S c = p.x() / z * t, d = p.y() / z * t;
    const S lateral = a * a * pv;
    const S cm = c * m, dm = d * m;
    Mat3<S> C;
    C(0, 0) = lateral + c * cm;
    C(1, 1) = lateral + d * dm;
    C(2, 2) = t * t * m;
    C(0, 1) = C(1, 0) = d * cm;
    C(0, 2) = C(2, 0) = t * cm;
    C(1, 2) = C(2, 1) = t * dm;
    return C;
  }
};

using SensorModel = std::variant<DisparityRangeError, ConstantRangeError, LinearRangeError, QuadraticRangeError>;

template <typename S>
Mat3<S> covariance(const SensorModel& model, const Vec3<S>& p_sensor) {
  return std::visit([&](const auto& m) { return m.template covariance<S>(p_sensor); }, model);
}

inline bool validate(const SensorModel& model, std::string* why = nullptr) {
  return std::visit([&](const auto& m) { return m.validate(why); }, model);
}

}  // namespace cpatch
