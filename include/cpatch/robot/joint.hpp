#pragma once
/// \file
/// One joint of a serial kinematic chain, as URDF describes it: the joint
/// frame sits at `T_parent_joint` in the parent link's frame when q = 0, and
/// the child link frame is the joint frame moved by q about (revolute) or
/// along (prismatic) `axis`, which is expressed in the joint frame.
///
/// Also the fixed-capacity vector types of the robot module: chains have at
/// most kMaxChainJoints moving joints, so joint vectors and Jacobians live on
/// the stack and no kinematics call allocates.

#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Core>

#include "cpatch/core/rigid_transform.hpp"
#include "cpatch/core/types.hpp"

namespace cpatch {

/// Largest number of moving (revolute or prismatic) joints in a chain. A
/// humanoid waist plus arm has 10; 16 leaves room for a torso and two arms'
/// worth of a tree branch while keeping a 6 x 16 Jacobian at 768 bytes.
inline constexpr int kMaxChainJoints = 16;

/// Joint positions [rad for revolute, m for prismatic], one per moving joint
/// in chain order. Dynamic size with a fixed capacity: never allocates.
/// Precondition: at most kMaxChainJoints entries (converting a longer
/// Eigen::VectorXd is undefined; Eigen asserts in debug builds). The robot
/// module is double only: IK tolerances of 1e-4 m over chains of ~1 m leave
/// float too little headroom, and FK in double costs the same.
using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxChainJoints, 1>;

enum class JointType { kRevolute, kPrismatic, kFixed };

inline const char* to_string(JointType t) {
  switch (t) {
    case JointType::kRevolute: return "revolute";
    case JointType::kPrismatic: return "prismatic";
    case JointType::kFixed: return "fixed";
  }
  return "unknown";
}

/// A joint and the link it moves. Plain aggregate; KinematicChain checks the
/// invariants (finite values, proper rotation, non-zero axis, lower <= upper)
/// when the chain is built.
struct Joint {
  std::string name;
  JointType type = JointType::kFixed;
  RigidTransformd T_parent_joint;  ///< joint frame in the parent link frame at q = 0 (URDF `<origin>`)
  Vec3d axis = Vec3d::UnitZ();     ///< motion axis in the joint frame; normalised by the chain
  double lower = -std::numeric_limits<double>::infinity();  ///< [rad] or [m]; -inf: unbounded
  double upper = std::numeric_limits<double>::infinity();   ///< [rad] or [m]; +inf: unbounded
  std::string child_link;          ///< name of the link this joint moves

  bool is_moving() const { return type != JointType::kFixed; }

  static Joint revolute(std::string name, const RigidTransformd& T_parent_joint, const Vec3d& axis,
                        double lower, double upper, std::string child_link = {}) {
    return {std::move(name), JointType::kRevolute, T_parent_joint, axis, lower, upper, std::move(child_link)};
  }
  /// A revolute joint without limits (URDF "continuous").
  static Joint continuous(std::string name, const RigidTransformd& T_parent_joint, const Vec3d& axis,
                          std::string child_link = {}) {
    const double inf = std::numeric_limits<double>::infinity();
    return revolute(std::move(name), T_parent_joint, axis, -inf, inf, std::move(child_link));
  }
  static Joint prismatic(std::string name, const RigidTransformd& T_parent_joint, const Vec3d& axis,
                         double lower, double upper, std::string child_link = {}) {
    return {std::move(name), JointType::kPrismatic, T_parent_joint, axis, lower, upper, std::move(child_link)};
  }
  static Joint fixed(std::string name, const RigidTransformd& T_parent_joint, std::string child_link = {}) {
    return {std::move(name), JointType::kFixed, T_parent_joint, Vec3d::UnitZ(), 0.0, 0.0, std::move(child_link)};
  }
};

}  // namespace cpatch
