#include "cpatch/robot/urdf_loader.hpp"

#include <cstdio>
#include <fstream>
#include <random>
#include <string>

#include <console_bridge/console.h>
#include <gtest/gtest.h>

#include "cpatch/robot/forward_kinematics.hpp"
#include "robot_test_util.hpp"

namespace cpatch {
namespace {

std::string model_path(const std::string& file) {
  return std::string(CPATCH_SOURCE_DIR) + "/src/robot/models/" + file;
}

/// A URDF text with one revolute joint between `a` and `b`, plus `extra`.
std::string small_urdf(const std::string& extra = {}) {
  return R"(<?xml version="1.0"?>
<robot name="small">
  <link name="a"/> <link name="b"/> <link name="c"/> <link name="d"/>
  <joint name="ab" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="ac" type="fixed"><parent link="a"/><child link="c"/></joint>
  <joint name="cd" type="continuous"><parent link="c"/><child link="d"/><axis xyz="1 0 0"/></joint>
)" + extra + "</robot>\n";
}

struct Twin {
  const char* file;
  const char* base;
  const char* tip;
  KinematicChain chain;
};

std::vector<Twin> twins() {
  return {{"coman_like_upper_body.urdf", "pelvis", "r_hand", make_coman_like_upper_body()},
          {"franka_panda.urdf", "panda_link0", "panda_hand_tcp", make_franka_panda()},
          {"kuka_iiwa14.urdf", "iiwa_link_0", "iiwa_link_ee", make_kuka_iiwa14()}};
}

// The URDF file and the C++ factory of each shipped model are the same
// chain: same joints, limits, and (to rounding of the rpy -> matrix
// conversion) the same link and tool poses.
TEST(UrdfLoader, ShippedModelsMatchTheirFactories) {
  std::mt19937 rng(21);
  std::vector<RigidTransformd> la, lb;
  for (const Twin& t : twins()) {
    const UrdfChainResult r = load_urdf_chain_file(model_path(t.file), t.base, t.tip);
    ASSERT_TRUE(r.ok()) << t.file << ": " << r.message;
    const KinematicChain& u = *r.chain;
    ASSERT_EQ(u.dof(), t.chain.dof()) << t.file;
    ASSERT_EQ(u.joints().size(), t.chain.joints().size()) << t.file;
    for (std::size_t k = 0; k < u.joints().size(); ++k) {
      EXPECT_EQ(u.joints()[k].name, t.chain.joints()[k].name);
      EXPECT_EQ(u.joints()[k].child_link, t.chain.joints()[k].child_link);
      EXPECT_EQ(u.joints()[k].type, t.chain.joints()[k].type);
    }
    EXPECT_LT((u.lower_limits() - t.chain.lower_limits()).cwiseAbs().maxCoeff(), 1e-15) << t.file;
    EXPECT_LT((u.upper_limits() - t.chain.upper_limits()).cwiseAbs().maxCoeff(), 1e-15) << t.file;
    for (int k = 0; k < 100; ++k) {
      const JointVector q = test::random_configuration(u, rng);
      link_poses(u, q, &la);
      link_poses(t.chain, q, &lb);
      for (std::size_t i = 0; i < la.size(); ++i) {
        // 1e-12: both sides build rotations from pi/2-type angles in double.
        EXPECT_LT((la[i].translation - lb[i].translation).norm(), 1e-12) << t.file << " link " << i;
        EXPECT_LT((la[i].rotation - lb[i].rotation).norm(), 1e-12) << t.file << " link " << i;
      }
      const RigidTransformd A = tool_pose(u, q), B = tool_pose(t.chain, q);
      EXPECT_LT((A.translation - B.translation).norm(), 1e-12);
      EXPECT_LT((A.rotation - B.rotation).norm(), 1e-12);
    }
  }
}

TEST(UrdfLoader, StringAndSubChains) {
  const UrdfChainResult r = load_urdf_chain_string(small_urdf(), "a", "d");
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.chain->dof(), 1);
  EXPECT_EQ(r.chain->joints().size(), 2u);  // fixed ac + continuous cd
  EXPECT_EQ(r.chain->joints()[0].type, JointType::kFixed);
  EXPECT_TRUE(std::isinf(r.chain->lower_limits()[0]));
  EXPECT_EQ(r.chain->tip_link(), "d");
  // A sub-chain of a shipped model: the Panda without its hand.
  const UrdfChainResult arm = load_urdf_chain_file(model_path("franka_panda.urdf"), "panda_link2", "panda_link8");
  ASSERT_TRUE(arm.ok()) << arm.message;
  EXPECT_EQ(arm.chain->dof(), 5);  // joints 3 to 7
}

TEST(UrdfLoader, PrismaticJointsLoad) {
  const UrdfChainResult r = load_urdf_chain_string(small_urdf(R"(
  <link name="e"/>
  <joint name="be" type="prismatic"><parent link="b"/><child link="e"/><axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="0.3" effort="1" velocity="1"/></joint>)"), "a", "e");
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.chain->dof(), 2);
  EXPECT_EQ(r.chain->moving_joint(1).type, JointType::kPrismatic);
  EXPECT_DOUBLE_EQ(r.chain->upper_limits()[1], 0.3);
}

TEST(UrdfLoader, MissingFile) {
  const UrdfChainResult r = load_urdf_chain_file("/nonexistent/robot.urdf", "a", "b");
  EXPECT_EQ(r.status, UrdfStatus::kFileNotFound);
  EXPECT_NE(r.message.find("/nonexistent/robot.urdf"), std::string::npos) << r.message;
  EXPECT_FALSE(r.chain.has_value());
}

TEST(UrdfLoader, MalformedInputs) {
  for (const std::string& xml : {std::string("<robot name=\"x\"><link name=\"a\"></robot"),  // broken XML
                                 std::string("not xml at all"), std::string(""),
                                 std::string("<notarobot/>"),                               // no <robot>
                                 small_urdf("<joint name=\"bad\" type=\"revolute\"><parent link=\"b\"/>"
                                            "<child link=\"c\"/></joint>")}) {  // revolute without limits
    const UrdfChainResult r = load_urdf_chain_string(xml, "a", "b");
    EXPECT_EQ(r.status, UrdfStatus::kMalformed) << xml;
    EXPECT_NE(r.message.find("URDF could not be parsed"), std::string::npos) << r.message;
  }
  // An empty file is malformed, not missing.
  const std::string path = testing::TempDir() + "cpatch_empty.urdf";
  std::ofstream(path).close();
  EXPECT_EQ(load_urdf_chain_file(path, "a", "b").status, UrdfStatus::kMalformed);
  std::remove(path.c_str());
}

TEST(UrdfLoader, UnknownLinks) {
  for (const auto& [base, tip, missing] : {std::tuple{"a", "nope", "nope"}, {"nada", "b", "nada"}}) {
    const UrdfChainResult r = load_urdf_chain_string(small_urdf(), base, tip);
    EXPECT_EQ(r.status, UrdfStatus::kUnknownLink);
    EXPECT_NE(r.message.find(std::string("'") + missing + "'"), std::string::npos) << r.message;
  }
}

TEST(UrdfLoader, NoChain) {
  // Reversed (tip above base), siblings, the same link, and a fixed-only path.
  for (const auto& [base, tip] : {std::pair{"b", "a"}, {"b", "d"}, {"a", "a"}, {"a", "c"}}) {
    const UrdfChainResult r = load_urdf_chain_string(small_urdf(), base, tip);
    EXPECT_EQ(r.status, UrdfStatus::kNoChain) << base << " -> " << tip;
    EXPECT_FALSE(r.message.empty());
  }
}

TEST(UrdfLoader, UnsupportedJoints) {
  for (const std::string type : {"floating", "planar"}) {
    const std::string extra = "<link name=\"e\"/><joint name=\"de\" type=\"" + type +
                              "\"><parent link=\"d\"/><child link=\"e\"/><axis xyz=\"0 0 1\"/></joint>";
    const UrdfChainResult r = load_urdf_chain_string(small_urdf(extra), "a", "e");
    EXPECT_EQ(r.status, UrdfStatus::kUnsupportedJoint) << type << ": " << r.message;
    EXPECT_NE(r.message.find(type), std::string::npos) << r.message;
    // Off the path, the same joint does not matter.
    EXPECT_TRUE(load_urdf_chain_string(small_urdf(extra), "a", "b").ok());
  }
  const std::string mimic = R"(<link name="e"/>
  <joint name="de" type="revolute"><parent link="d"/><child link="e"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="cd" multiplier="2"/></joint>)";
  const UrdfChainResult r = load_urdf_chain_string(small_urdf(mimic), "a", "e");
  EXPECT_EQ(r.status, UrdfStatus::kUnsupportedJoint);
  EXPECT_NE(r.message.find("mimic"), std::string::npos) << r.message;
}

TEST(UrdfLoader, InvalidChain) {
  const std::string inverted = R"(<link name="e"/>
  <joint name="de" type="revolute"><parent link="d"/><child link="e"/><axis xyz="0 0 1"/>
    <limit lower="1" upper="-1" effort="1" velocity="1"/></joint>)";
  const UrdfChainResult r = load_urdf_chain_string(small_urdf(inverted), "a", "e");
  EXPECT_EQ(r.status, UrdfStatus::kInvalidChain) << r.message;
  EXPECT_NE(r.message.find("de"), std::string::npos) << r.message;
}

// urdfdom reports parse errors through console_bridge, which prints to the
// terminal by default: nothing may reach stdout or stderr.
TEST(UrdfLoader, PrintsNothing) {
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  load_urdf_chain_string("<robot name=\"x\"><link name=\"a\"></robot", "a", "b");
  load_urdf_chain_string(small_urdf("<joint name=\"bad\" type=\"revolute\"><parent link=\"b\"/></joint>"), "a", "b");
  load_urdf_chain_string("<robot><link name=\"a\"/></robot>", "a", "a");  // no robot name
  load_urdf_chain_file("/nonexistent/robot.urdf", "a", "b");
  load_urdf_chain_file(model_path("franka_panda.urdf"), "panda_link0", "panda_hand_tcp");
  const std::string out = testing::internal::GetCapturedStdout();
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(out, "");
  EXPECT_EQ(err, "");
}

class RecordingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel, const char*, int) override { last = text; }
  std::string last;
};

// The caller's console_bridge handlers (current and previous) are back in
// place after a load, including a failing one.
TEST(UrdfLoader, RestoresTheCallersConsoleHandlers) {
  RecordingHandler first, second;
  console_bridge::useOutputHandler(&first);
  console_bridge::useOutputHandler(&second);  // current: second, previous: first
  load_urdf_chain_string("<robot name=\"x\"><link", "a", "b");
  EXPECT_EQ(console_bridge::getOutputHandler(), &second);
  CONSOLE_BRIDGE_logError("after the load");
  EXPECT_EQ(second.last, "after the load");
  console_bridge::restorePreviousOutputHandler();
  EXPECT_EQ(console_bridge::getOutputHandler(), &first);
  console_bridge::noOutputHandler();
}

TEST(UrdfStatus, HasNames) {
  for (const UrdfStatus s : {UrdfStatus::kOk, UrdfStatus::kFileNotFound, UrdfStatus::kMalformed,
                             UrdfStatus::kUnknownLink, UrdfStatus::kNoChain, UrdfStatus::kUnsupportedJoint,
                             UrdfStatus::kInvalidChain}) {
    EXPECT_STRNE(to_string(s), "unknown");
  }
}

}  // namespace
}  // namespace cpatch
