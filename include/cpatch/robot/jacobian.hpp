#pragma once
/// \file
/// The 6 x dof geometric Jacobian of the tool frame.
///
/// Convention: rows 0-2 are the linear velocity of the tool *origin*, rows
/// 3-5 the angular velocity of the tool frame, both expressed in the sensor
/// frame (default) or the chain's base frame: [v; w] = J(q) qdot. Column i
/// for a revolute joint with unit axis z_i through o_i is [z_i x (p - o_i); z_i],
/// for a prismatic joint [z_i; 0], with p the tool origin.
///
/// The two frames differ by the base rotation only:
/// J_sensor = blockdiag(R_sensor_base, R_sensor_base) J_base.
///
/// Preconditions: q.size() == chain.dof(), else std::invalid_argument.

#include <Eigen/Core>

#include "cpatch/robot/forward_kinematics.hpp"

namespace cpatch {

/// 6 x dof, fixed capacity (never allocates).
using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::ColMajor, 6, kMaxChainJoints>;

/// The tool pose and the Jacobian from one forward pass (what IK needs per
/// iteration). Either output may be null.
inline void tool_pose_and_jacobian(const KinematicChain& chain, const JointVector& q, RigidTransformd* T_frame_tool,
                                   Jacobian* J, ReferenceFrame frame = ReferenceFrame::kSensor) {
  detail::check_joint_vector_size(chain, q);
  Vec3d axes[kMaxChainJoints];
  Vec3d origins[kMaxChainJoints];
  const RigidTransformd T = detail::forward_pass(chain, q, frame, axes, origins);
  if (T_frame_tool) *T_frame_tool = T;
  if (!J) return;
  const int n = chain.dof();
  J->resize(6, n);
  for (int i = 0; i < n; ++i) {
    if (chain.segment(i).prismatic) {
      J->col(i) << axes[i], Vec3d::Zero();
    } else {
      J->col(i) << axes[i].cross(T.translation - origins[i]), axes[i];
    }
  }
}

inline Jacobian geometric_jacobian(const KinematicChain& chain, const JointVector& q,
                                   ReferenceFrame frame = ReferenceFrame::kSensor) {
  Jacobian J;
  tool_pose_and_jacobian(chain, q, nullptr, &J, frame);
  return J;
}

}  // namespace cpatch
