#include "cpatch/robot/urdf_loader.hpp"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>

namespace cpatch {

const char* to_string(UrdfStatus status) {
  switch (status) {
    case UrdfStatus::kOk: return "ok";
    case UrdfStatus::kFileNotFound: return "file not found";
    case UrdfStatus::kMalformed: return "malformed URDF";
    case UrdfStatus::kUnknownLink: return "unknown link";
    case UrdfStatus::kNoChain: return "no chain";
    case UrdfStatus::kUnsupportedJoint: return "unsupported joint";
    case UrdfStatus::kInvalidChain: return "invalid chain";
  }
  return "unknown";
}

namespace {

/// Keeps urdfdom's warnings and errors instead of printing them.
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error.empty()) first_error = text;
  }
  std::string first_error;
};

/// Installs a CapturingHandler for its lifetime. console_bridge keeps a
/// current and a previous handler; both are read (restorePrevious swaps
/// them, twice is a no-op) and both are put back on destruction.
class ScopedCapture {
 public:
  explicit ScopedCapture(CapturingHandler* handler) {
    current_ = console_bridge::getOutputHandler();
    console_bridge::restorePreviousOutputHandler();
    previous_ = console_bridge::getOutputHandler();
    console_bridge::restorePreviousOutputHandler();
    console_bridge::useOutputHandler(handler);
  }
  ~ScopedCapture() {
    console_bridge::useOutputHandler(previous_);
    console_bridge::useOutputHandler(current_);
  }
  ScopedCapture(const ScopedCapture&) = delete;
  ScopedCapture& operator=(const ScopedCapture&) = delete;

 private:
  console_bridge::OutputHandler* current_ = nullptr;
  console_bridge::OutputHandler* previous_ = nullptr;
};

std::mutex& parse_mutex() {
  static std::mutex m;
  return m;
}

UrdfChainResult failure(UrdfStatus status, std::string message) {
  UrdfChainResult r;
  r.status = status;
  r.message = std::move(message);
  return r;
}

/// urdfdom's model, or null with the first error urdfdom reported.
urdf::ModelInterfaceSharedPtr parse_quietly(const std::string& xml, std::string* error) {
  std::lock_guard<std::mutex> lock(parse_mutex());
  CapturingHandler handler;
  urdf::ModelInterfaceSharedPtr model;
  {
    ScopedCapture capture(&handler);
    try {
      model = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
      model.reset();
      if (handler.first_error.empty()) handler.first_error = e.what();
    }
  }
  *error = handler.first_error.empty() ? "urdfdom could not build a model" : handler.first_error;
  return model;
}

RigidTransformd to_transform(const urdf::Pose& pose) {
  Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  q.normalize();
  return {q.toRotationMatrix(), Vec3d(pose.position.x, pose.position.y, pose.position.z)};
}

/// Our Joint for a urdfdom joint, or a failure status in *status.
Joint convert_joint(const urdf::Joint& j, UrdfStatus* status, std::string* message) {
  const RigidTransformd origin = to_transform(j.parent_to_joint_origin_transform);
  const Vec3d axis(j.axis.x, j.axis.y, j.axis.z);
  const double lower = j.limits ? j.limits->lower : 0.0, upper = j.limits ? j.limits->upper : 0.0;
  if (j.mimic) {
    *status = UrdfStatus::kUnsupportedJoint;
    *message = "joint '" + j.name + "' mimics '" + j.mimic->joint_name + "'; mimic joints are not supported";
    return {};
  }
  switch (j.type) {
    case urdf::Joint::REVOLUTE: return Joint::revolute(j.name, origin, axis, lower, upper, j.child_link_name);
    case urdf::Joint::CONTINUOUS: return Joint::continuous(j.name, origin, axis, j.child_link_name);
    case urdf::Joint::PRISMATIC: return Joint::prismatic(j.name, origin, axis, lower, upper, j.child_link_name);
    case urdf::Joint::FIXED: return Joint::fixed(j.name, origin, j.child_link_name);
    default: break;
  }
  const char* type = j.type == urdf::Joint::FLOATING ? "floating" : j.type == urdf::Joint::PLANAR ? "planar" : "unknown";
  *status = UrdfStatus::kUnsupportedJoint;
  *message = "joint '" + j.name + "' between '" + j.parent_link_name + "' and '" + j.child_link_name + "' is " +
             type + "; only revolute, continuous, prismatic and fixed joints are supported";
  return {};
}

/// The urdfdom joints from base_link down to tip_link, or a failure.
UrdfChainResult collect_path(const urdf::ModelInterface& model, const std::string& base_link,
                             const std::string& tip_link, std::vector<urdf::JointSharedPtr>* path) {
  for (const std::string* name : {&base_link, &tip_link}) {
    if (!model.getLink(*name)) {
      return failure(UrdfStatus::kUnknownLink, "robot '" + model.getName() + "' has no link '" + *name + "'");
    }
  }
  urdf::LinkConstSharedPtr link = model.getLink(tip_link);
  while (link && link->name != base_link) {
    if (!link->parent_joint) break;
    path->push_back(link->parent_joint);
    link = model.getLink(link->parent_joint->parent_link_name);
  }
  if (!link || link->name != base_link) {
    return failure(UrdfStatus::kNoChain, "link '" + base_link + "' is not an ancestor of link '" + tip_link + "'");
  }
  std::reverse(path->begin(), path->end());
  return {};
}

UrdfChainResult build_chain(const urdf::ModelInterface& model, const std::string& base_link,
                            const std::string& tip_link) {
  std::vector<urdf::JointSharedPtr> path;
  UrdfChainResult r = collect_path(model, base_link, tip_link, &path);
  if (!r.ok()) return r;
  std::vector<Joint> joints;
  for (const urdf::JointSharedPtr& uj : path) {
    joints.push_back(convert_joint(*uj, &r.status, &r.message));
    if (!r.ok()) return r;
  }
  if (std::none_of(joints.begin(), joints.end(), [](const Joint& j) { return j.is_moving(); })) {
    return failure(UrdfStatus::kNoChain, "no moving joint between '" + base_link + "' and '" + tip_link + "'");
  }
  try {
    r.chain.emplace(base_link, std::move(joints));
  } catch (const std::invalid_argument& e) {
    return failure(UrdfStatus::kInvalidChain, e.what());
  }
  return r;
}

}  // namespace

UrdfChainResult load_urdf_chain_string(const std::string& xml, const std::string& base_link,
                                       const std::string& tip_link) {
  std::string error;
  const urdf::ModelInterfaceSharedPtr model = parse_quietly(xml, &error);
  if (!model) return failure(UrdfStatus::kMalformed, "URDF could not be parsed: " + error);
  return build_chain(*model, base_link, tip_link);
}

UrdfChainResult load_urdf_chain_file(const std::string& path, const std::string& base_link,
                                     const std::string& tip_link) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return failure(UrdfStatus::kFileNotFound, "cannot open URDF file '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return failure(UrdfStatus::kFileNotFound, "cannot read URDF file '" + path + "'");
  UrdfChainResult r = load_urdf_chain_string(text.str(), base_link, tip_link);
  if (!r.ok()) r.message = path + ": " + r.message;
  return r;
}

}  // namespace cpatch
