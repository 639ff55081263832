#pragma once
/// \file
/// Forward kinematics of a KinematicChain: the tool pose (hot path, on the
/// chain's compact z-aligned form) and the pose of every link (from the
/// joint list as given, for display and checks).
///
/// Preconditions: q.size() == chain.dof(), else std::invalid_argument.
/// Non-finite joint values give non-finite poses (no check per call).

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "cpatch/robot/chain.hpp"

namespace cpatch {

namespace detail {

inline void check_joint_vector_size(const KinematicChain& chain, const JointVector& q) {
  if (q.size() != chain.dof()) {
    throw std::invalid_argument("joint vector has " + std::to_string(q.size()) + " entries, the chain has " +
                                std::to_string(chain.dof()) + " moving joints");
  }
}

/// Moves a z-aligned joint frame by q: a rotation about its z or a
/// translation along it.
inline void apply_z_motion(RigidTransformd& T, bool prismatic, double q) {
  if (prismatic) {
    T.translation += q * T.rotation.col(2);
    return;
  }
  const double c = std::cos(q), s = std::sin(q);
  const Vec3d x = T.rotation.col(0), y = T.rotation.col(1);
  T.rotation.col(0) = c * x + s * y;
  T.rotation.col(1) = c * y - s * x;
}

inline RigidTransformd chain_start(const KinematicChain& chain, ReferenceFrame frame) {
  return frame == ReferenceFrame::kSensor ? chain.T_sensor_base() : RigidTransformd::identity();
}

/// The compact forward pass. When `axes` / `origins` are non-null they
/// receive, per moving joint, its axis and origin in the start frame.
inline RigidTransformd forward_pass(const KinematicChain& chain, const JointVector& q, ReferenceFrame frame,
                                    Vec3d* axes, Vec3d* origins) {
  RigidTransformd T = chain_start(chain, frame);
  for (int i = 0; i < chain.dof(); ++i) {
    const KinematicChain::Segment& s = chain.segment(i);
    T = T * s.T_prev_joint;
    apply_z_motion(T, s.prismatic, q[i]);
    if (axes) axes[i] = T.rotation.col(2);
    if (origins) origins[i] = T.translation;
  }
  return T * chain.T_last_tool();
}

}  // namespace detail

/// T_frame_tool(q): the tool pose in the sensor frame (default) or the base frame.
inline RigidTransformd tool_pose(const KinematicChain& chain, const JointVector& q,
                                 ReferenceFrame frame = ReferenceFrame::kSensor) {
  detail::check_joint_vector_size(chain, q);
  return detail::forward_pass(chain, q, frame, nullptr, nullptr);
}

/// The pose of every link: (*T_frame_link)[0] is the base link and
/// (*T_frame_link)[k + 1] the child link of chain.joints()[k]. Reuses the
/// vector's storage (no allocation once it has the size).
inline void link_poses(const KinematicChain& chain, const JointVector& q, std::vector<RigidTransformd>* T_frame_link,
                       ReferenceFrame frame = ReferenceFrame::kSensor) {
  detail::check_joint_vector_size(chain, q);
  const std::vector<Joint>& joints = chain.joints();
  T_frame_link->resize(joints.size() + 1);
  RigidTransformd T = detail::chain_start(chain, frame);
  (*T_frame_link)[0] = T;
  int i = 0;
  for (std::size_t k = 0; k < joints.size(); ++k) {
    const Joint& j = joints[k];
    T = T * j.T_parent_joint;
    if (j.type == JointType::kRevolute) {
      T.rotation = T.rotation * Eigen::AngleAxisd(q[i++], j.axis).toRotationMatrix();
    } else if (j.type == JointType::kPrismatic) {
      T.translation += T.rotation * (q[i++] * j.axis);
    }
    (*T_frame_link)[k + 1] = T;
  }
}

/// Convenience overload returning a new vector.
inline std::vector<RigidTransformd> link_poses(const KinematicChain& chain, const JointVector& q,
                                               ReferenceFrame frame = ReferenceFrame::kSensor) {
  std::vector<RigidTransformd> out;
  link_poses(chain, q, &out, frame);
  return out;
}

}  // namespace cpatch
