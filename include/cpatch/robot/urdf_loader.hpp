#pragma once
/// \file
/// A KinematicChain from a URDF robot description, through urdfdom (compiled
/// in cpatch::robot; this header includes no urdfdom header).
///
/// The chain is the path of joints from `base_link` down to `tip_link`;
/// revolute, continuous (a revolute joint without limits), prismatic and
/// fixed joints are supported. The tip link frame is the tool frame
/// (T_tip_tool = identity; change it with set_T_tip_tool) and the base sits
/// at the sensor origin (change it with set_T_sensor_base).
///
/// Errors never print and never throw: urdfdom's console output
/// (console_bridge) is captured for the duration of the parse, its first
/// error becomes part of `message`, and the previous console_bridge output
/// handlers are restored afterwards. Parses are serialised by a mutex,
/// because console_bridge's handler is process-wide; log messages that other
/// threads send through console_bridge during a parse are swallowed too.

#include <optional>
#include <string>

#include "cpatch/robot/chain.hpp"

namespace cpatch {

enum class UrdfStatus {
  kOk,
  kFileNotFound,      ///< the file does not exist or cannot be read
  kMalformed,         ///< not XML, or XML that is not a valid URDF model
  kUnknownLink,       ///< base_link or tip_link is not a link of the model
  kNoChain,           ///< base_link is not an ancestor of tip_link, or no moving joint between them
  kUnsupportedJoint,  ///< a floating, planar or mimic joint on the path
  kInvalidChain,      ///< the joints break a KinematicChain invariant (e.g. lower > upper, too many joints)
};

const char* to_string(UrdfStatus status);

struct UrdfChainResult {
  UrdfStatus status = UrdfStatus::kOk;
  std::string message;                 ///< one line; empty on success
  std::optional<KinematicChain> chain; ///< set when status == kOk
  bool ok() const { return status == UrdfStatus::kOk; }
};

/// Reads the URDF file at `path`.
UrdfChainResult load_urdf_chain_file(const std::string& path, const std::string& base_link,
                                     const std::string& tip_link);

/// Parses URDF XML held in memory.
UrdfChainResult load_urdf_chain_string(const std::string& xml, const std::string& base_link,
                                       const std::string& tip_link);

}  // namespace cpatch
