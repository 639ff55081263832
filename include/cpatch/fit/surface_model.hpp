#pragma once
/// \file
/// How the fit parameterises each surface type: which curvature parameters
/// exist and how they map to K = diag(kx, ky, kz), and which pose directions
/// are gauge freedoms that must be held fixed.
///
/// The parameter vector is [a, b, dx, dy, dz, centre...]: two curvature
/// parameters, a rotation increment of the patch frame about its own axes
/// (R <- R exp([d]x)), then either the apex offset t along the fixed normal
/// line (6 parameters) or a 3D apex offset in the patch frame (8 parameters).

#include <array>

#include <Eigen/Core>

#include "cpatch/core/surface.hpp"
#include "cpatch/fit/fit_options.hpp"

namespace cpatch {

template <typename S>
struct SurfaceModel {
  SurfaceType type = SurfaceType::kEllipticParaboloid;  ///< elliptic stands for "general paraboloid" until the type decision
  Eigen::Matrix<S, 3, 2> curvature_map = Eigen::Matrix<S, 3, 2>::Zero();  ///< K diagonal = map * (a, b)
  std::array<bool, 8> free{};  ///< which of the 8 parameter slots move (slots 5..7 are centre offsets)

  static constexpr int kCurvatureA = 0, kCurvatureB = 1, kRotX = 2, kRotY = 3, kRotZ = 4, kCentre = 5;
};

/// The model of a surface type under a centre mode. Gauge freedoms held fixed:
/// - rotation about the normal for planes, circular paraboloids and spheres
///   (the surface is symmetric about its axis);
/// - with a free centre: in-plane apex motion for planes, motion along the
///   axis for cylindric surfaces, motion over the surface for spheres (and
///   around the axis for circular cylinders), which the pose absorbs.
template <typename S>
SurfaceModel<S> surface_model(SurfaceType type, CentreMode centre) {
  SurfaceModel<S> m;
  m.type = type;
  auto& A = m.curvature_map;
  bool a = true, b = false, rot_z = true, cx = true, cy = true;
  switch (type) {
    case SurfaceType::kEllipticParaboloid:
    case SurfaceType::kHyperbolicParaboloid:
      A(0, 0) = 1;
      A(1, 1) = 1;
      b = true;
      break;
    case SurfaceType::kPlane:
      a = false;
      rot_z = false;
      cx = cy = false;
      break;
    case SurfaceType::kCircularParaboloid:
      A(0, 0) = A(1, 0) = 1;
      rot_z = false;
      break;
    case SurfaceType::kCylindricParaboloid:
      A(1, 0) = 1;
      cx = false;
      break;
    case SurfaceType::kSphere:
      A(0, 0) = A(1, 0) = A(2, 0) = 1;
      rot_z = false;
      cx = cy = false;
      break;
    case SurfaceType::kCircularCylinder:
      A(1, 0) = A(2, 0) = 1;
      cx = cy = false;
      break;
  }
  m.free = {a, b, true, true, rot_z, false, false, false};
  if (centre == CentreMode::kOnNormalLine) {
    m.free[SurfaceModel<S>::kCentre] = true;  // t along the normal line
  } else {
    m.free[5] = cx;
    m.free[6] = cy;
    m.free[7] = true;
  }
  return m;
}

/// The state the parameters increment: frame, apex, curvature diagonal.
template <typename S>
struct ModelState {
  Mat3<S> rotation = Mat3<S>::Identity();  ///< R = T_sensor_patch rotation
  Vec3<S> apex = Vec3<S>::Zero();          ///< relative to the point set's origin [m]
  Vec3<S> k = Vec3<S>::Zero();             ///< (kx, ky, kz) [1/m]
};

}  // namespace cpatch
