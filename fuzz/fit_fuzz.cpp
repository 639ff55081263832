// Fuzzes fit_patch (fit/patch_fitter.hpp) and validate_patch with arbitrary
// point sets: NaN, Inf, huge, tiny, duplicate and near-collinear
// coordinates, arbitrary (also indefinite or non-finite) covariances, and
// every forced surface/bound type, residual, loss and centre mode. Any
// input must give a status; a successful fit must be a finite, valid patch.
//
// Layout: 6 option bytes, a point-mode byte, then per point a selector byte
// (duplicate / collinear / fresh) and coordinates.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "cpatch/fit/patch_fitter.hpp"
#include "cpatch/validate/patch_validation.hpp"
#include "fuzz_input.hpp"

namespace {

using cpatch::fuzz::FuzzInput;

cpatch::FitOptions fuzz_options(FuzzInput& in) {
  cpatch::FitOptions o;
  const std::uint8_t a = in.u8(), b = in.u8(), c = in.u8();
  o.residual = (a & 1) ? cpatch::ResidualKind::kGeometric : cpatch::ResidualKind::kAlgebraic;
  o.robust_loss = static_cast<cpatch::RobustLoss>((a >> 1) % 3);
  o.centre = (a & 8) ? cpatch::CentreMode::kFree : cpatch::CentreMode::kOnNormalLine;
  o.compute_covariance = (a & 16) == 0;
  if (b % 9 < cpatch::kSurfaceTypeCount) o.surface_type = static_cast<cpatch::SurfaceType>(b % 9);
  if ((b >> 4) % 6 < cpatch::kBoundTypeCount) o.bound_type = static_cast<cpatch::BoundType>((b >> 4) % 6);
  // A quad bound needs a plane: keep the invalid combination for 1 in 8 inputs only.
  if (o.bound_type == cpatch::BoundType::kConvexQuad && (a & 0xe0) != 0xe0) o.surface_type = cpatch::SurfaceType::kPlane;
  o.min_points = 6 + c % 8;
  o.max_points = o.min_points + in.range(0, 64);
  o.max_iterations = 1 + in.u8() % 40;
  if (in.u8() < 16) o.type_significance = 0;
  o.viewpoint = cpatch::Vec3d(0, 0, (in.u8() & 1) ? 0.0 : -1.0);
  return o;
}

cpatch::Vec3d fresh_point(FuzzInput& in, float scale) {
  return cpatch::Vec3d(in.hostile_float(-scale, scale), in.hostile_float(-scale, scale),
                       in.hostile_float(0.0f, 4.0f * scale));
}

std::vector<cpatch::Vec3d> fuzz_points(FuzzInput& in) {
  const std::uint8_t mode = in.u8();
  // Scales from millimetres to kilometres: the fit must cope with both.
  const float scale = (mode & 3) == 0 ? 1e-3f : (mode & 3) == 1 ? 0.05f : (mode & 3) == 2 ? 1.0f : 1e3f;
  const std::size_t n = std::min<std::size_t>(300, in.remaining() / 4);
  std::vector<cpatch::Vec3d> pts;
  pts.reserve(n);
  while (pts.size() < n && !in.empty()) {
    const std::uint8_t sel = in.u8();
    if (sel < 24 && !pts.empty()) {
      pts.push_back(pts[in.u8() % pts.size()]);  // exact duplicate
    } else if (sel < 48 && pts.size() >= 2) {  // on the line through two points
      const cpatch::Vec3d& p = pts[in.u8() % pts.size()];
      const cpatch::Vec3d& q = pts[in.u8() % pts.size()];
      pts.push_back(p + double(in.unit_range(-2, 2)) * (q - p));
    } else if (sel < 96) {  // a smooth height field: what fits converge on
      const double x = in.unit_range(-scale, scale), y = in.unit_range(-scale, scale);
      const double k = in.unit_range(-30, 30) / scale;
      pts.emplace_back(x, y, 2.0 * scale + 0.5 * k * x * x + double(in.unit_range(-1, 1)) * 1e-3 * scale);
    } else {
      pts.push_back(fresh_point(in, scale));
    }
  }
  return pts;
}

std::vector<cpatch::Mat3d> fuzz_covariances(FuzzInput& in, std::size_t n) {
  std::vector<cpatch::Mat3d> cov;
  cov.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    cpatch::Mat3d c = cpatch::Mat3d::Identity() * 1e-6;
    const std::uint8_t sel = in.u8();
    if (sel >= 128) {
      for (int r = 0; r < 3; ++r)
        for (int k = r; k < 3; ++k) c(r, k) = c(k, r) = in.hostile_float(-1e-4f, 1e-4f);
    }
    cov.push_back(c);
  }
  return cov;
}

template <typename S>
void check_result(const cpatch::FitResult<S>& r, std::size_t n) {
  FUZZ_CHECK(r.points_used >= 0 && r.points_skipped >= 0);
  FUZZ_CHECK(static_cast<std::size_t>(r.points_used) <= n);
  if (!r.ok()) {
    FUZZ_CHECK(!r.message.empty());
    return;
  }
  FUZZ_CHECK(r.patch.pose().rotation.allFinite() && r.patch.pose().translation.allFinite());
  FUZZ_CHECK(std::isfinite(r.patch.surface().kx()) && std::isfinite(r.patch.surface().ky()));
  FUZZ_CHECK(std::isfinite(r.patch.area()) && r.patch.area() > 0);
  FUZZ_CHECK(std::isfinite(r.final_cost) && r.final_cost >= 0);
  // An orthonormal frame: the patch's pose is a rotation.
  const auto RtR = r.patch.pose().rotation.transpose() * r.patch.pose().rotation;
  FUZZ_CHECK((RtR - decltype(RtR)::Identity()).cwiseAbs().maxCoeff() < S(1e-3));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzInput in(data, size);
  const cpatch::FitOptions o = fuzz_options(in);
  const bool per_point = (in.u8() & 1) != 0;
  const std::vector<cpatch::Vec3d> pts = fuzz_points(in);
  const std::vector<cpatch::Mat3d> cov = per_point ? fuzz_covariances(in, pts.size()) : std::vector<cpatch::Mat3d>{};
  const cpatch::Span<const cpatch::Vec3d> span(pts.data(), pts.size());

  cpatch::FitWorkspace<double> ws;
  const cpatch::FitResult<double> r =
      cpatch::fit_patch<double, double>(span, cpatch::Span<const cpatch::Mat3d>(cov.data(), cov.size()), o, ws);
  check_result(r, pts.size());
  // Same inputs, same workspace (now warm): bit-identical (determinism).
  const cpatch::FitResult<double> again =
      cpatch::fit_patch<double, double>(span, cpatch::Span<const cpatch::Mat3d>(cov.data(), cov.size()), o, ws);
  FUZZ_CHECK(again.status == r.status && again.iterations == r.iterations);
  FUZZ_CHECK(!r.ok() || again.patch.pose().translation == r.patch.pose().translation);

  // Float points through the sensor model, float fit.
  std::vector<cpatch::Vec3f> ptsf(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) ptsf[i] = pts[i].cast<float>();
  cpatch::FitWorkspace<float> wsf;
  const cpatch::FitResult<float> rf = cpatch::fit_patch<float, float>(
      cpatch::Span<const cpatch::Vec3f>(ptsf.data(), ptsf.size()), cpatch::SensorModel(cpatch::DisparityRangeError::kinect()),
      o, wsf);
  check_result(rf, pts.size());

  if (std::getenv("CPATCH_FUZZ_VERBOSE")) {  // what the inputs reach, for tuning the corpus
    std::fprintf(stderr, "fit_fuzz: %zu points: double %s (%d used, %d it), float %s\n", pts.size(), cpatch::to_string(r.status),
                 r.points_used, r.iterations, cpatch::to_string(rf.status));
  }
  if (r.ok()) {
    cpatch::ValidationOptions vo;
    const auto v = cpatch::validate_patch(r.patch, span, vo);
    (void)v;
  }
  return 0;
}
