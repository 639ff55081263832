#pragma once
/// \file
/// The built-in arms by name, and where each sits by default relative to the
/// sensor, so that a command line or a demo can pick one without a URDF.
///
/// - "coman": the COMAN-like upper body (robot/models/coman_like.hpp), the
///   paper's robot; default T_sensor_base: its head sensor, tilted down 0.45 rad;
/// - "panda": Franka Emika Panda with the Franka Hand TCP;
/// - "iiwa": KUKA LBR iiwa 14 to the flange.
/// For the fixed arms the default base is 0.9 m below and 0.3 m in front of
/// the sensor (x right, y down, z forward), the arm's x axis along the
/// sensor's z: a sensor on a mast behind and above the arm.

#include <optional>
#include <string>

#include "cpatch/robot/models.hpp"

namespace cpatch {

/// The default T_sensor_base of built-in arm `name` (nullopt for an unknown name).
inline std::optional<RigidTransformd> default_sensor_base(const std::string& name) {
  if (name == "coman") return coman_like_head_sensor_pose(0.45);
  if (name == "panda" || name == "iiwa") {
    Mat3d R_sensor_base;  // columns: base x (forward = sensor z), y (left = -sensor x), z (up = -sensor y)
    R_sensor_base << 0, -1, 0, 0, 0, -1, 1, 0, 0;
    return RigidTransformd{R_sensor_base, Vec3d(0.0, 0.9, 0.3)};
  }
  return std::nullopt;
}

/// Built-in arm `name` with its base at T_sensor_base (nullopt for an unknown name).
inline std::optional<KinematicChain> builtin_robot(const std::string& name, const RigidTransformd& T_sensor_base) {
  if (name == "coman") return make_coman_like_upper_body(T_sensor_base);
  if (name == "panda") return make_franka_panda(T_sensor_base);
  if (name == "iiwa") return make_kuka_iiwa14(T_sensor_base);
  return std::nullopt;
}

}  // namespace cpatch
