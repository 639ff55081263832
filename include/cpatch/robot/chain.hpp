#pragma once
/// \file
/// A serial kinematic chain: base link -> joints (revolute, prismatic, fixed)
/// -> tip link, a tool (hand) frame rigidly attached to the tip link, and the
/// pose of the base in the sensor frame.
///
/// Frames:
/// - `T_sensor_base`: the chain's base link in the range sensor's frame (the
///   frame patches are expressed in), given by the user (extrinsics / head
///   kinematics). Identity by default, i.e. the sensor *is* the base.
/// - `T_tip_tool`: the tool (hand) frame in the tip link frame: the frame
///   inverse kinematics places on the target pose.
/// So `T_sensor_tool(q) = T_sensor_base * prod_k [T_parent_joint_k * motion_k(q)] * T_tip_tool`.
///
/// Besides the joint list as given, the constructor precomputes a compact
/// form for the hot paths: fixed joints are folded into the next moving
/// joint's origin, and each moving joint's frame is rotated so that its axis
/// is z, which turns every motion into a rotation about (or translation
/// along) z: two column updates instead of a 3x3 product.
///
/// Invariants (else std::invalid_argument from the constructor and setters):
/// 1 <= dof() <= kMaxChainJoints; every transform finite with a proper
/// rotation (|R^T R - I| <= 1e-6, det > 0); moving axes finite and non-zero
/// (they are normalised); limits not NaN and lower <= upper.
///
/// Thread safety: const member functions may be called concurrently.

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "cpatch/core/rigid_transform.hpp"
#include "cpatch/robot/joint.hpp"

namespace cpatch {

/// The frame in which poses and Jacobians are expressed.
enum class ReferenceFrame { kSensor, kBase };

namespace detail {

inline void check_transform(const RigidTransformd& T, const std::string& what) {
  const double orth = (T.rotation.transpose() * T.rotation - Mat3d::Identity()).cwiseAbs().maxCoeff();
  if (!(T.rotation.allFinite() && T.translation.allFinite()) || !(orth <= 1e-6) ||
      !(T.rotation.determinant() > 0.0)) {
    throw std::invalid_argument(what + " must be finite with a proper rotation (|R^T R - I| = " +
                                std::to_string(orth) + ")");
  }
}

/// A rotation A with A * z = a (a unit).
inline Mat3d rotation_z_to(const Vec3d& a) {
  if (a.z() > 1.0 - 1e-12) return Mat3d::Identity();
  if (a.z() < -1.0 + 1e-12) return Vec3d(1.0, -1.0, -1.0).asDiagonal();
  return Eigen::Quaterniond::FromTwoVectors(Vec3d::UnitZ(), a).toRotationMatrix();
}

}  // namespace detail

class KinematicChain {
 public:
  /// One moving joint in the compact form: the transform from the previous
  /// moving joint's z-aligned frame (after its motion; the base for the
  /// first) to this joint's z-aligned frame before its motion.
  struct Segment {
    RigidTransformd T_prev_joint;
    bool prismatic = false;
  };

  KinematicChain(std::string base_link, std::vector<Joint> joints, const RigidTransformd& T_tip_tool = {},
                 const RigidTransformd& T_sensor_base = {})
      : base_link_(std::move(base_link)), joints_(std::move(joints)) {
    validate_joints();
    set_T_sensor_base(T_sensor_base);
    set_T_tip_tool(T_tip_tool);  // also builds the compact form
  }

  /// Number of moving joints: the size of every JointVector of this chain.
  int dof() const { return dof_; }
  const std::string& base_link() const { return base_link_; }
  /// The child link of the last joint.
  const std::string& tip_link() const { return joints_.back().child_link; }
  /// All joints, fixed ones included, from the base to the tip.
  const std::vector<Joint>& joints() const { return joints_; }
  /// The i-th moving joint (0 <= i < dof()).
  const Joint& moving_joint(int i) const { return joints_[moving_index_[i]]; }

  const RigidTransformd& T_sensor_base() const { return T_sensor_base_; }
  const RigidTransformd& T_tip_tool() const { return T_tip_tool_; }
  void set_T_sensor_base(const RigidTransformd& T_sensor_base) {
    detail::check_transform(T_sensor_base, "T_sensor_base");
    T_sensor_base_ = T_sensor_base;
  }
  void set_T_tip_tool(const RigidTransformd& T_tip_tool) {
    detail::check_transform(T_tip_tool, "T_tip_tool");
    T_tip_tool_ = T_tip_tool;
    build_compact_form();
  }

  const JointVector& lower_limits() const { return lower_; }
  const JointVector& upper_limits() const { return upper_; }
  /// True when q has dof() finite entries inside [lower - tol, upper + tol].
  bool within_limits(const JointVector& q, double tolerance = 0.0) const {
    if (q.size() != dof_ || !q.allFinite()) return false;
    return ((q.array() >= lower_.array() - tolerance) && (q.array() <= upper_.array() + tolerance)).all();
  }
  /// q projected onto the joint limits (precondition: q.size() == dof()).
  JointVector clamped(const JointVector& q) const { return q.cwiseMax(lower_).cwiseMin(upper_); }
  /// Middle of each range; 0 (clamped into the range) for unbounded joints.
  JointVector mid_configuration() const {
    JointVector m(dof_);
    for (int i = 0; i < dof_; ++i) {
      const bool finite = std::isfinite(lower_[i]) && std::isfinite(upper_[i]);
      m[i] = finite ? 0.5 * (lower_[i] + upper_[i]) : std::clamp(0.0, lower_[i], upper_[i]);
    }
    return m;
  }

  /// Upper bound [m] on the distance from reach_centre() to the tool origin
  /// over all q (triangle inequality over the link offsets and the prismatic
  /// travel); +inf with an unbounded prismatic joint. IK uses it to reject
  /// far targets without iterating.
  double reach_bound() const { return reach_bound_; }
  /// The origin of the first moving joint in the base frame: it does not move.
  const Vec3d& reach_centre_base() const { return reach_centre_base_; }

  /// Compact form used by forward kinematics and the Jacobian.
  const Segment& segment(int i) const { return segments_[static_cast<std::size_t>(i)]; }
  /// From the last moving joint's z-aligned frame (after its motion) to the tool.
  const RigidTransformd& T_last_tool() const { return T_last_tool_; }

 private:
  void validate_joints();
  void build_compact_form();

  std::string base_link_;
  std::vector<Joint> joints_;
  std::vector<int> moving_index_;
  std::vector<Segment> segments_;
  RigidTransformd T_sensor_base_, T_tip_tool_, T_last_tool_;
  JointVector lower_, upper_;
  Vec3d reach_centre_base_ = Vec3d::Zero();
  double reach_bound_ = 0.0;
  int dof_ = 0;
};

inline void KinematicChain::validate_joints() {
  moving_index_.clear();
  for (std::size_t k = 0; k < joints_.size(); ++k) {
    Joint& j = joints_[k];
    const std::string who = "joint '" + j.name + "'";
    detail::check_transform(j.T_parent_joint, who + " origin");
    if (!j.is_moving()) continue;
    const double n = j.axis.norm();
    if (!(std::isfinite(n) && n > 1e-12)) throw std::invalid_argument(who + " axis must be finite and non-zero");
    j.axis /= n;
    if (std::isnan(j.lower) || std::isnan(j.upper) || !(j.lower <= j.upper)) {
      throw std::invalid_argument(who + " limits [" + std::to_string(j.lower) + ", " + std::to_string(j.upper) +
                                  "] must satisfy lower <= upper");
    }
    moving_index_.push_back(static_cast<int>(k));
  }
  dof_ = static_cast<int>(moving_index_.size());
  if (dof_ < 1 || dof_ > kMaxChainJoints) {
    throw std::invalid_argument("a chain needs 1 to " + std::to_string(kMaxChainJoints) + " moving joints, got " +
                                std::to_string(dof_));
  }
  lower_.resize(dof_);
  upper_.resize(dof_);
  for (int i = 0; i < dof_; ++i) {
    lower_[i] = moving_joint(i).lower;
    upper_[i] = moving_joint(i).upper;
  }
}

inline void KinematicChain::build_compact_form() {
  segments_.clear();
  RigidTransformd C;                   // fixed transforms since the last moving joint
  Mat3d A_prev = Mat3d::Identity();    // alignment of the last moving joint frame
  double reach = 0.0;
  for (const Joint& j : joints_) {
    C = C * j.T_parent_joint;
    if (!j.is_moving()) continue;
    if (segments_.empty()) {
      reach_centre_base_ = C.translation;
    } else {
      reach += C.translation.norm();
    }
    if (j.type == JointType::kPrismatic) reach += std::max(std::abs(j.lower), std::abs(j.upper));
    const Mat3d A = detail::rotation_z_to(j.axis);
    const Mat3d At_prev = A_prev.transpose();
    segments_.push_back({RigidTransformd{At_prev * C.rotation * A, At_prev * C.translation},
                         j.type == JointType::kPrismatic});
    A_prev = A;
    C = RigidTransformd::identity();
  }
  C = C * T_tip_tool_;
  T_last_tool_ = {A_prev.transpose() * C.rotation, A_prev.transpose() * C.translation};
  reach_bound_ = reach + C.translation.norm();
}

}  // namespace cpatch
