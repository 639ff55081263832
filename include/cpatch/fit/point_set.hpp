#pragma once
/// \file
/// The points of one fit, gathered into structure-of-arrays storage that the
/// vectorised residual evaluation reads. A FitWorkspace owns one; its
/// buffers grow to the largest fit seen and are then reused, so fitting
/// allocates nothing once warm.

#include <algorithm>
#include <cmath>
#include <variant>

#include <Eigen/Core>

#include "cpatch/core/span.hpp"
#include "cpatch/core/types.hpp"
#include "cpatch/fit/lane_ops.hpp"
#include "cpatch/sensor/range_error_model.hpp"

/// Inlines every call inside a vectorised kernel. Without it GCC leaves
/// some fixed-size Eigen array assignments as calls in the kernels' cheaper
/// instantiations (the cost-only one spent half its time in them).
#if defined(__GNUC__)
#define CPATCH_FLATTEN __attribute__((flatten))
#else
#define CPATCH_FLATTEN
#endif

namespace cpatch {

template <typename S>
using ArrayX = Eigen::Array<S, Eigen::Dynamic, 1>;

/// Gathered points relative to an origin (the weighted centroid, for
/// precision in float), with their covariances as six arrays.
template <typename S>
struct PointSet {
  int size = 0;
  Vec3<S> origin = Vec3<S>::Zero();     ///< sensor-frame point the coordinates are relative to
  ArrayX<S> x, y, z;                    ///< sensor-frame coordinates minus origin [m]
  ArrayX<S> sxx, sxy, sxz, syy, syz, szz;  ///< covariance entries [m^2]
  /// 1 for the `size` points, 0 for the padding after them: the arrays are
  /// padded to a multiple of kLanes with harmless entries (origin, identity
  /// covariance) so the vectorised kernels run whole blocks.
  ArrayX<S> valid;

  /// Padding granule: one 512-bit register, the widest block any kernel
  /// runs (the run-time dispatched ones included).
  static constexpr int kLanes = 64 / static_cast<int>(sizeof(S));
  int padded_size() const { return (size + kLanes - 1) / kLanes * kLanes; }

  void reserve(int capacity) {
    const int padded = (capacity + kLanes - 1) / kLanes * kLanes;
    if (x.size() >= padded) return;
    for (ArrayX<S>* a : {&x, &y, &z, &sxx, &sxy, &sxz, &syy, &syz, &szz, &valid}) a->resize(padded);
  }
  /// Fills the padding after `size` (call after changing `size`).
  void pad() {
    const int n = size, end = padded_size();
    valid.head(n).setOnes();
    for (int k = n; k < end; ++k) {
      x[k] = y[k] = z[k] = sxy[k] = sxz[k] = syz[k] = valid[k] = S(0);
      sxx[k] = syy[k] = szz[k] = S(1);
    }
  }
  Vec3<S> point(int i) const { return {x[i], y[i], z[i]}; }
  Mat3<S> covariance(int i) const {
    Mat3<S> c;
    c << sxx[i], sxy[i], sxz[i], sxy[i], syy[i], syz[i], sxz[i], syz[i], szz[i];
    return c;
  }
};

/// One block of Ops::kLanes consecutive points of a PointSet, loaded on the
/// lanes of `Ops` (lane_ops.hpp): what every vectorised kernel reads per
/// block.
template <typename Ops, typename S>
struct PointBlock {
  typename Ops::V x, y, z, sxx, sxy, sxz, syy, syz, szz, valid;
  PointBlock(const PointSet<S>& set, int first) {
    Ops::load(x, set.x.data() + first);
    Ops::load(y, set.y.data() + first);
    Ops::load(z, set.z.data() + first);
    Ops::load(sxx, set.sxx.data() + first);
    Ops::load(sxy, set.sxy.data() + first);
    Ops::load(sxz, set.sxz.data() + first);
    Ops::load(syy, set.syy.data() + first);
    Ops::load(syz, set.syz.data() + first);
    Ops::load(szz, set.szz.data() + first);
    Ops::load(valid, set.valid.data() + first);
  }
};

/// Where each point's covariance comes from.
enum class CovarianceSource { kGiven, kSensorModel, kIsotropic };

namespace detail {

/// Whether a point and its (symmetrised) covariance are usable, as 0 or 1:
/// everything finite, the diagonal positive and every 2x2 principal minor
/// >= 0. (A full eigen-check per point would cost more than the fit.) The
/// symmetrised entries are what the fit uses, and a non-finite input entry
/// leaves its average non-finite too. x * 0 is NaN exactly for NaN and
/// +-Inf, so one comparison checks a sum of them; non-short-circuit & on
/// ints makes the whole test one value with no branch (gathering runs it on
/// every point of every fit).
template <typename S>
int usable_point(S x, S y, S z, S xx, S xy, S xz, S yy, S yz, S zz) {
  const S t = x * S(0) + y * S(0) + z * S(0) + xx * S(0) + xy * S(0) + xz * S(0) + yy * S(0) + yz * S(0) + zz * S(0);
  return int(t == t) & int(xx > S(0)) & int(yy > S(0)) & int(zz > S(0)) & int(xx * yy >= xy * xy) &
         int(xx * zz >= xz * xz) & int(yy * zz >= yz * yz);
}

}  // namespace detail

/// Moves the coordinates' origin to `new_origin` (sensor frame).
template <typename S>
void recentre(PointSet<S>& set, const Vec3<S>& new_origin) {
  const Vec3<S> d = new_origin - set.origin;
  const int n = set.size;
  set.x.head(n) -= d.x();
  set.y.head(n) -= d.y();
  set.z.head(n) -= d.z();
  set.origin = new_origin;
  set.pad();
}

/// Counts of what gathering dropped.
struct GatherCounts {
  int finite = 0;          ///< points with finite coordinates and a usable covariance
  int non_finite = 0;      ///< points dropped for NaN/Inf coordinates or an unusable covariance
  int subsampled_out = 0;  ///< finite points dropped by the max_points stride
};

/// Gathers the finite points (and their covariances: given, from a sensor
/// model, or the identity) into `set`, then keeps at most `max_points` of
/// them with a fixed stride: evenly spread and deterministic. Coordinates are
/// stored relative to the first kept point (the fit re-centres them on the
/// weighted centroid afterwards).
template <typename S, typename P>
GatherCounts gather_points(Span<const Vec3<P>> points, Span<const Mat3<S>> covariances, const SensorModel* model,
                           int max_points, PointSet<S>& set) {
  GatherCounts counts;
  const int n = static_cast<int>(points.size());
  set.reserve(std::max(n, 1));
  // Raw pointers and a local count: the stores then need no reload of the
  // arrays' addresses.
  S *const x = set.x.data(), *const y = set.y.data(), *const z = set.z.data();
  S *const sxx = set.sxx.data(), *const sxy = set.sxy.data(), *const sxz = set.sxz.data();
  S *const syy = set.syy.data(), *const syz = set.syz.data(), *const szz = set.szz.data();
  int kept = 0;
  // Every point is written to the next free slot, which it keeps only when
  // it is usable: no branch per point (unusable points are rare, and a
  // test-and-skip costs more than the stores it saves).
  auto store = [&](const Vec3<S>& p, const Mat3<S>& c) {
    const int k = kept;
    const S cxy = (c(0, 1) + c(1, 0)) / S(2), cxz = (c(0, 2) + c(2, 0)) / S(2), cyz = (c(1, 2) + c(2, 1)) / S(2);
    x[k] = p.x();
    y[k] = p.y();
    z[k] = p.z();
    sxx[k] = c(0, 0);
    sxy[k] = cxy;
    sxz[k] = cxz;
    syy[k] = c(1, 1);
    syz[k] = cyz;
    szz[k] = c(2, 2);
    kept += detail::usable_point(p.x(), p.y(), p.z(), c(0, 0), cxy, cxz, c(1, 1), cyz, c(2, 2));
  };
  // One loop per covariance source, the sensor model visited once per
  // fit rather than once per point.
  if (!covariances.empty()) {
    for (int i = 0; i < n; ++i) store(points[i].template cast<S>(), covariances[i]);
  } else if (model) {
    std::visit(
        [&](const auto& m) {
          for (int i = 0; i < n; ++i) {
            const Vec3<S> p = points[i].template cast<S>();
            store(p, m.template covariance<S>(p));
          }
        },
        *model);
  } else {
    const Mat3<S> identity = Mat3<S>::Identity();
    for (int i = 0; i < n; ++i) store(points[i].template cast<S>(), identity);
  }
  set.size = kept;
  counts.finite = set.size;
  counts.non_finite = n - set.size;
  if (set.size > max_points) {
    // Keep element floor(j * finite / max_points) for j = 0..max_points-1.
    for (int j = 0; j < max_points; ++j) {
      const int from = static_cast<int>((static_cast<long long>(j) * set.size) / max_points);
      for (ArrayX<S>* a : {&set.x, &set.y, &set.z, &set.sxx, &set.sxy, &set.sxz, &set.syy, &set.syz, &set.szz}) {
        (*a)[j] = (*a)[from];
      }
    }
    counts.subsampled_out = set.size - max_points;
    set.size = max_points;
  }
  // Relative coordinates keep float fits precise far from the sensor. The
  // stride keeps the first point, so it is the origin either way.
  set.origin = Vec3<S>::Zero();
  recentre(set, set.size > 0 ? set.point(0) : Vec3<S>::Zero());
  return counts;
}

}  // namespace cpatch
