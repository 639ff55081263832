#pragma once
/// \file
/// A bounded curved patch: a surface and a boundary in the patch's local
/// frame, and the pose of that frame in the sensor frame.
///
/// Frames: local z is the surface normal at the apex (the local origin),
/// local x and y are the principal curvature directions; `pose()` is
/// T_sensor_patch, so `p_sensor = R p_local + c`.
///
/// Preconditions for the constructor (else std::invalid_argument): the pose
/// rotation is orthonormal with determinant +1 to within 1e-4, everything is
/// finite, and a convex-quad bound sits only on a plane (as in the reference
/// toolbox; a curved quad has no fitting rule).

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "cpatch/core/bound.hpp"
#include "cpatch/core/rigid_transform.hpp"
#include "cpatch/core/surface.hpp"
#include "cpatch/core/types.hpp"

namespace cpatch {

template <typename S>
class Patch {
 public:
  Patch() = default;
  Patch(const Surface<S>& surface, const Bound<S>& bound, const RigidTransform<S>& T_sensor_patch)
      : surface_(surface), bound_(bound), pose_(T_sensor_patch) {
    if (!(pose_.rotation.allFinite() && pose_.translation.allFinite())) {
      throw std::invalid_argument("patch pose must be finite");
    }
    const S orth = (pose_.rotation.transpose() * pose_.rotation - Mat3<S>::Identity()).cwiseAbs().maxCoeff();
    if (orth > S(1e-4) || pose_.rotation.determinant() < S(0)) {
      throw std::invalid_argument("patch pose rotation must be a proper rotation (|R^T R - I| = " +
                                  std::to_string(orth) + ", det = " + std::to_string(pose_.rotation.determinant()) + ")");
    }
    if (bound_.type() == BoundType::kConvexQuad && surface_.type() != SurfaceType::kPlane) {
      throw std::invalid_argument(std::string("a convex quad bound needs a plane surface, got ") +
                                  to_string(surface_.type()));
    }
  }

  const Surface<S>& surface() const { return surface_; }
  const Bound<S>& bound() const { return bound_; }
  /// T_sensor_patch.
  const RigidTransform<S>& pose() const { return pose_; }
  /// The apex in the sensor frame [m].
  const Vec3<S>& center() const { return pose_.translation; }
  /// The normal at the apex in the sensor frame (local z).
  Vec3<S> normal() const { return pose_.rotation.col(2); }

  Vec3<S> to_local(const Vec3<S>& p_sensor) const { return pose_.inverse_apply(p_sensor); }
  Vec3<S> to_sensor(const Vec3<S>& p_local) const { return pose_ * p_local; }
  /// The surface point above local (x, y), in the sensor frame.
  Vec3<S> point_at(S x, S y) const { return to_sensor(surface_.point_at(x, y)); }
  /// The unit surface normal above local (x, y), in the sensor frame.
  Vec3<S> normal_at(S x, S y) const { return pose_.rotation * surface_.normal_at(x, y); }
  /// True when the local (x, y) projection of a sensor-frame point is inside the bound.
  bool bound_contains(const Vec3<S>& p_sensor) const {
    const Vec3<S> q = to_local(p_sensor);
    return bound_.contains(q.x(), q.y());
  }
  /// Area of the boundary region in the local xy plane [m^2].
  S area() const { return bound_.area(); }

  /// Axis-aligned box in the sensor frame that contains the bounded patch.
  /// The local height range comes from the apex and 64 boundary samples
  /// (exact for the paraboloids, whose height is monotone along rays from
  /// the apex; conservative by the sampling step otherwise).
  Eigen::AlignedBox<S, 3> bounding_box() const {
    Vec2<S> lo = Vec2<S>::Zero(), hi = Vec2<S>::Zero();
    bound_.extent(lo, hi);
    S zmin = S(0), zmax = S(0);
    constexpr int kSamples = 64;
    for (int i = 0; i < kSamples; ++i) {
      const Vec2<S> b = bound_.boundary_point(S(i) / S(kSamples));
      for (const S f : {S(1), S(0.5)}) {  // boundary and a ring inside it (saddles, spheres)
        const S z = surface_.height(f * b.x(), f * b.y());
        if (std::isfinite(z)) {
          zmin = std::min(zmin, z);
          zmax = std::max(zmax, z);
        }
      }
    }
    Eigen::AlignedBox<S, 3> box;
    for (int c = 0; c < 8; ++c) {
      const Vec3<S> corner((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? zmax : zmin);
      box.extend(to_sensor(corner));
    }
    return box;
  }

  /// The patch moved rigidly: given T_new_sensor, returns the same patch with
  /// pose T_new_patch = T_new_sensor * T_sensor_patch.
  Patch transformed(const RigidTransform<S>& T_new_sensor) const {
    return Patch(surface_, bound_, T_new_sensor * pose_);
  }

  /// The same geometry with |kx| <= |ky|: if needed the frame turns +90
  /// degrees about local z (x' = y, y' = -x), swapping the curvatures and
  /// the bound's x and y sizes.
  Patch canonical() const {
    if (std::abs(surface_.kx()) <= std::abs(surface_.ky())) return *this;
    const Mat3<S>& R = pose_.rotation;
    Mat3<S> R2;
    R2 << R.col(1), -R.col(0), R.col(2);
    const Surface<S> swapped = Surface<S>::paraboloid(surface_.ky(), surface_.kx());
    return Patch(swapped, bound_.rotated_quarter(), {R2, pose_.translation});
  }

  /// The same geometry in a frame turned half a turn about local x
  /// (y -> -y, z -> -z): the normal reverses and every curvature changes sign.
  Patch flipped() const {
    const Mat3<S>& R = pose_.rotation;
    Mat3<S> R2;
    R2 << R.col(0), -R.col(1), -R.col(2);
    return Patch(surface_.flipped(), bound_.mirrored_y(), {R2, pose_.translation});
  }

  /// This patch, flipped if needed so that its normal points toward
  /// `viewpoint` (sensor frame; the origin for the sensor itself).
  Patch facing(const Vec3<S>& viewpoint) const {
    return normal().dot(viewpoint - center()) < S(0) ? flipped() : *this;
  }

  template <typename T>
  Patch<T> cast() const {
    RigidTransform<T> pose = pose_.template cast<T>();
    // Re-orthonormalise: a double rotation rounded to float can miss the
    // orthonormality check by a few ulps, never by 1e-4, but keep it exact.
    Eigen::Quaternion<T> q(pose.rotation);
    pose.rotation = q.normalized().toRotationMatrix();
    return Patch<T>(surface_.template cast<T>(), bound_.template cast<T>(), pose);
  }

 private:
  Surface<S> surface_;
  Bound<S> bound_;
  RigidTransform<S> pose_;
};

using Patchf = Patch<float>;
using Patchd = Patch<double>;

}  // namespace cpatch
