#pragma once
/// \file
/// A rigid transform T_a_b that maps coordinates in frame b to frame a:
/// p_a = R p_b + t. Names carry frames: `T_sensor_patch * p_patch` is in the
/// sensor frame.

#include <Eigen/Core>

#include "cpatch/core/so3.hpp"
#include "cpatch/core/types.hpp"

namespace cpatch {

template <typename S>
struct RigidTransform {
  Mat3<S> rotation = Mat3<S>::Identity();  ///< columns: the axes of frame b in frame a
  Vec3<S> translation = Vec3<S>::Zero();   ///< origin of frame b in frame a [m]

  static RigidTransform identity() { return {}; }
  static RigidTransform from_rotation_vector(const Vec3<S>& r, const Vec3<S>& t) {
    return {so3_exp(r), t};
  }

  Vec3<S> operator*(const Vec3<S>& p) const { return rotation * p + translation; }
  RigidTransform operator*(const RigidTransform& o) const {
    return {rotation * o.rotation, rotation * o.translation + translation};
  }
  RigidTransform inverse() const {
    const Mat3<S> rt = rotation.transpose();
    return {rt, -(rt * translation)};
  }
  /// Maps a point of frame a into frame b (inverse() applied without forming it).
  Vec3<S> inverse_apply(const Vec3<S>& p) const { return rotation.transpose() * (p - translation); }

  Vec3<S> rotation_vector() const { return so3_log(rotation); }

  template <typename T>
  RigidTransform<T> cast() const {
    return {rotation.template cast<T>(), translation.template cast<T>()};
  }
};

using RigidTransformf = RigidTransform<float>;
using RigidTransformd = RigidTransform<double>;

}  // namespace cpatch
