#pragma once
/// \file
/// Pinhole intrinsics estimated from an organized cloud itself.
///
/// A range sensor computes the point at pixel (u, v) by back-projecting its
/// depth, so u = fx x/z + cx and v = fy y/z + cy hold for every valid point.
/// Two independent linear least-squares fits (u on x/z, v on y/z) recover
/// (fx, cx) and (fy, cy); a second pass drops points more than
/// `outlier_px` off the first fit (filtered or edited points) and refits.
/// A cloud that was transformed out of the sensor frame, cropped in the
/// image or resampled fits badly and is reported as kNotPinhole.
///
/// PCL's OrganizedNeighbor estimates a full 3x4 projection matrix for the same
/// purpose; the pinhole form here has four parameters and no SVD.

#include <cmath>
#include <cstddef>
#include <string>

#include "cpatch/cloud/organized_view.hpp"
#include "cpatch/sensor/pinhole_intrinsics.hpp"

namespace cpatch {

struct IntrinsicsEstimationOptions {
  int sample_step = 2;         ///< use every sample_step-th pixel in u and v (>= 1)
  int min_points = 50;         ///< fewer valid points than this: kTooFewPoints (>= 3)
  double outlier_px = 2.0;     ///< second pass drops points this far off the first fit [px] (> 0)
  /// Worse final RMS reprojection error: kNotPinhole [px] (> 0). A sensor's
  /// lateral noise shows here (0.57 px for sim::DepthNoiseOptions::harsh(),
  /// 0.45 px per axis, which 0.5 refused); a cloud moved out of the sensor
  /// frame is off by far more.
  double max_rms_px = 1.0;

  bool validate(std::string* why = nullptr) const {
    auto fail = [&](const std::string& m) {
      if (why) *why = "IntrinsicsEstimationOptions." + m;
      return false;
    };
    if (sample_step < 1) return fail("sample_step = " + std::to_string(sample_step) + ", expected >= 1");
    if (min_points < 3) return fail("min_points = " + std::to_string(min_points) + ", expected >= 3");
    if (!(std::isfinite(outlier_px) && outlier_px > 0)) return fail("outlier_px = " + std::to_string(outlier_px) + ", expected > 0");
    if (!(std::isfinite(max_rms_px) && max_rms_px > 0)) return fail("max_rms_px = " + std::to_string(max_rms_px) + ", expected > 0");
    return true;
  }
};

enum class IntrinsicsStatus { kOk, kInvalidOptions, kNotOrganized, kTooFewPoints, kDegenerate, kNotPinhole };

inline const char* to_string(IntrinsicsStatus s) {
  switch (s) {
    case IntrinsicsStatus::kOk: return "ok";
    case IntrinsicsStatus::kInvalidOptions: return "invalid_options";
    case IntrinsicsStatus::kNotOrganized: return "not_organized";
    case IntrinsicsStatus::kTooFewPoints: return "too_few_points";
    case IntrinsicsStatus::kDegenerate: return "degenerate";
    case IntrinsicsStatus::kNotPinhole: return "not_pinhole";
  }
  return "unknown";
}

struct IntrinsicsEstimate {
  IntrinsicsStatus status = IntrinsicsStatus::kOk;
  std::string message;               ///< one line; empty on success
  PinholeIntrinsics intrinsics{};    ///< valid only when ok()
  double rms_error_px = 0;           ///< RMS reprojection error of the points used [px]
  std::size_t points_used = 0;       ///< points in the final fit
  bool ok() const { return status == IntrinsicsStatus::kOk; }
};

namespace detail {

/// Least-squares line  pixel = f * ratio + c  accumulated in double.
struct LineFit {
  double n = 0, sa = 0, saa = 0, sp = 0, sap = 0;
  void add(double a, double p) {
    n += 1;
    sa += a;
    saa += a * a;
    sp += p;
    sap += a * p;
  }
  /// False when the ratios have (numerically) no spread.
  bool solve(double* f, double* c) const {
    const double det = n * saa - sa * sa;
    if (!(n >= 2) || !(det > 1e-12 * n * n)) return false;
    *f = (n * sap - sa * sp) / det;
    *c = (saa * sp - sa * sap) / det;
    return true;
  }
};

/// One pass of both fits over the sampled grid; with `prev`, points whose
/// reprojection is more than `gate_px` off are skipped.
inline void accumulate_pinhole(const OrganizedView& view, int step, const PinholeIntrinsics* prev, double gate_px,
                               LineFit* fu, LineFit* fv) {
  for (int v = 0; v < view.height(); v += step) {
    for (int u = 0; u < view.width(); u += step) {
      const std::size_t i = view.index(u, v);
      if (!view.is_valid(i)) continue;
      const auto p = view.point(i);
      if (!(p.z() > 0)) continue;
      const double a = double(p.x()) / p.z(), b = double(p.y()) / p.z();
      if (prev && (std::abs(prev->fx * a + prev->cx - u) > gate_px || std::abs(prev->fy * b + prev->cy - v) > gate_px)) {
        continue;
      }
      fu->add(a, u);
      fv->add(b, v);
    }
  }
}

/// RMS of the 2D reprojection error over the sampled points that pass the gate.
inline double pinhole_rms(const OrganizedView& view, int step, const PinholeIntrinsics& k, double gate_px,
                          std::size_t* used) {
  double sum = 0;
  std::size_t n = 0;
  for (int v = 0; v < view.height(); v += step) {
    for (int u = 0; u < view.width(); u += step) {
      const std::size_t i = view.index(u, v);
      if (!view.is_valid(i) || !(view.point(i).z() > 0)) continue;
      const auto p = view.point(i);
      const double du = k.fx * p.x() / p.z() + k.cx - u, dv = k.fy * p.y() / p.z() + k.cy - v;
      if (std::abs(du) > gate_px || std::abs(dv) > gate_px) continue;
      sum += du * du + dv * dv;
      ++n;
    }
  }
  *used = n;
  return n ? std::sqrt(sum / double(n)) : 0.0;
}

}  // namespace detail

/// Estimates fx, fy, cx, cy from the points of an organized view (its own
/// intrinsics, if any, are ignored). Statuses: kNotOrganized (height or width
/// <= 1), kTooFewPoints, kDegenerate (no spread in x/z or y/z), kNotPinhole
/// (negative focal length or RMS error above max_rms_px, or too many
/// points off the model).
inline IntrinsicsEstimate estimate_intrinsics(const OrganizedView& view, const IntrinsicsEstimationOptions& options = {}) {
  IntrinsicsEstimate r;
  auto fail = [&](IntrinsicsStatus s, const std::string& m) {
    r.status = s;
    r.message = m;
    return r;
  };
  std::string why;
  if (!options.validate(&why)) return fail(IntrinsicsStatus::kInvalidOptions, why);
  if (!view.is_organized()) {
    return fail(IntrinsicsStatus::kNotOrganized, "cannot estimate intrinsics of an unorganized cloud (" +
                                                     std::to_string(view.width()) + "x" + std::to_string(view.height()) + ")");
  }
  detail::LineFit fu, fv;
  detail::accumulate_pinhole(view, options.sample_step, nullptr, 0, &fu, &fv);
  if (fu.n < options.min_points) {
    return fail(IntrinsicsStatus::kTooFewPoints, "only " + std::to_string(std::size_t(fu.n)) +
                                                     " valid sampled points, need " + std::to_string(options.min_points));
  }
  PinholeIntrinsics k;
  k.width = view.width();
  k.height = view.height();
  if (!fu.solve(&k.fx, &k.cx) || !fv.solve(&k.fy, &k.cy)) {
    return fail(IntrinsicsStatus::kDegenerate, "the valid points span no area of the image");
  }
  // Second pass without the points the first fit cannot explain.
  detail::LineFit gu, gv;
  detail::accumulate_pinhole(view, options.sample_step, &k, options.outlier_px, &gu, &gv);
  if (gu.n < 0.5 * fu.n || !gu.solve(&k.fx, &k.cx) || !gv.solve(&k.fy, &k.cy)) {
    return fail(IntrinsicsStatus::kNotPinhole, "most points do not follow a pinhole projection of the grid");
  }
  if (!(k.fx > 0 && k.fy > 0)) {
    return fail(IntrinsicsStatus::kNotPinhole, "fitted focal lengths are not positive (fx " + std::to_string(k.fx) +
                                                   ", fy " + std::to_string(k.fy) + "): the grid is mirrored or not in the sensor frame");
  }
  r.rms_error_px = detail::pinhole_rms(view, options.sample_step, k, options.outlier_px, &r.points_used);
  if (r.rms_error_px > options.max_rms_px) {
    return fail(IntrinsicsStatus::kNotPinhole, "pinhole reprojection error " + std::to_string(r.rms_error_px) +
                                                   " px exceeds max_rms_px " + std::to_string(options.max_rms_px));
  }
  r.intrinsics = k;
  return r;
}

}  // namespace cpatch
