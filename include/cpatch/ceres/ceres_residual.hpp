#pragma once
/// \file
/// cpatch::weighted_algebraic_residual as Ceres autodiff functors: one cost
/// function per point for a ceres::Problem (curvature block + pose block of
/// patch_pose_manifold.hpp), and a whole-neighbourhood functor for
/// ceres::TinySolver over the six normal-line parameters. Both evaluate the
/// very functor the fast kernel is tested against, so any difference between
/// the solvers is the solvers'.

#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>

#include "cpatch/ceres/patch_pose_manifold.hpp"
#include "cpatch/fit/algebraic_residual.hpp"
#include "cpatch/fit/point_set.hpp"

namespace cpatch {

/// The residual of one point (coordinates relative to the point set's
/// origin) as a function of the curvature parameters (a, b), K = diag(map (a, b)),
/// and the pose block (qw, qx, qy, qz, cx, cy, cz).
class AlgebraicResidualFunctor {
 public:
  using CostFunction = ceres::AutoDiffCostFunction<AlgebraicResidualFunctor, 1, 2, PatchPoseManifold::kAmbientSize>;

  AlgebraicResidualFunctor(const Vec3d& point, const Mat3d& covariance, const Eigen::Matrix<double, 3, 2>& curvature_map)
      : point_(point), covariance_(covariance), curvature_map_(curvature_map) {}

  template <typename T>
  bool operator()(const T* ab, const T* pose, T* residual) const {
    const Eigen::Matrix<T, 3, 1> k = curvature_map_.template cast<T>() * Eigen::Matrix<T, 2, 1>(ab[0], ab[1]);
    Eigen::Matrix<T, 3, 3> R;
    ceres::QuaternionToRotation(pose, ceres::ColumnMajorAdapter3x3(R.data()));
    const Eigen::Matrix<T, 3, 1> c(pose[4], pose[5], pose[6]);
    residual[0] = weighted_algebraic_residual<T, double>(k, R, c, point_, covariance_);
    return true;
  }

  /// A new cost function owning its functor (a ceres::Problem takes ownership of it).
  static CostFunction* create(const Vec3d& point, const Mat3d& covariance,
                              const Eigen::Matrix<double, 3, 2>& curvature_map) {
    return new CostFunction(new AlgebraicResidualFunctor(point, covariance, curvature_map));
  }

 private:
  Vec3d point_;
  Mat3d covariance_;
  Eigen::Matrix<double, 3, 2> curvature_map_;
};

/// The residuals of a whole point set for ceres::TinySolver (through
/// ceres::TinySolverAutoDiffFunction<TinySolverAlgebraicFunctor,
/// Eigen::Dynamic, 6>). Parameters x = (a, b, d, t): curvatures through the
/// model's map, R = R0 exp([d]x), apex c0 + t n0. TinySolver steps
/// additively in x, so the rotation is parameterised about the start R0
/// (well defined for the small turns a fit from the quadric start makes).
/// The point set must outlive the functor. The adapter keeps a reference to
/// the functor, so one functor, adapter and solver can serve many fits of
/// the same size: refill the point set and call set_start().
class TinySolverAlgebraicFunctor {
 public:
  static constexpr int kParameters = 6;

  TinySolverAlgebraicFunctor(const PointSet<double>& set, const Eigen::Matrix<double, 3, 2>& curvature_map,
                             const Mat3d& R0, const Vec3d& c0, const Vec3d& n0)
      : set_(set), curvature_map_(curvature_map), R0_(R0), c0_(c0), n0_(n0) {}

  /// The start frame R0, the apex c0 on the normal line and its direction n0.
  void set_start(const Mat3d& R0, const Vec3d& c0, const Vec3d& n0) {
    R0_ = R0;
    c0_ = c0;
    n0_ = n0;
  }

  int NumResiduals() const { return set_.size; }

  template <typename T>
  bool operator()(const T* x, T* residuals) const {
    const Eigen::Matrix<T, 3, 1> k = curvature_map_.template cast<T>() * Eigen::Matrix<T, 2, 1>(x[0], x[1]);
    Eigen::Matrix<T, 3, 3> E;
    ceres::AngleAxisToRotationMatrix(x + 2, ceres::ColumnMajorAdapter3x3(E.data()));
    const Eigen::Matrix<T, 3, 3> R = R0_.template cast<T>() * E;
    const Eigen::Matrix<T, 3, 1> c = c0_.template cast<T>() + x[5] * n0_.template cast<T>();
    for (int i = 0; i < set_.size; ++i) {
      residuals[i] = weighted_algebraic_residual<T, double>(k, R, c, set_.point(i), set_.covariance(i));
    }
    return true;
  }

 private:
  const PointSet<double>& set_;
  Eigen::Matrix<double, 3, 2> curvature_map_;
  Mat3d R0_;
  Vec3d c0_, n0_;
};

}  // namespace cpatch
