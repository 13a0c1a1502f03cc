// robot-codegen as a program: deterministic output, and every bad input rejected with a
// message naming the file, the element and the problem, without writing anything.
#include <gtest/gtest.h>
#include <unistd.h>

#include <regex>
#include <sstream>

#include "../support/run_command.hpp"

namespace {

namespace fs = std::filesystem;
using testing_support::run_command;
using testing_support::write_text;

const std::string kInertial =
    "<inertial><origin xyz=\"0 0 0.1\"/><mass value=\"1\"/>"
    "<inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.005\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>";

std::string joint(const std::string& name, const std::string& type, const std::string& parent, const std::string& child,
                  const std::string& axis = "0 0 1") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent + "\"/><child link=\"" + child +
         "\"/><origin xyz=\"0 0 0.2\"/><axis xyz=\"" + axis +
         "\"/><limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"1\"/></joint>";
}

// base -j1-> l1 -j2-> l2 -fixed-> tip
std::string good_urdf(const std::string& l2_inertial = kInertial, const std::string& j2_axis = "0 1 0",
                      const std::string& j2_type = "revolute", const std::string& extra = "") {
  return "<?xml version=\"1.0\"?>\n<robot name=\"r\">\n<link name=\"base\"/>\n" + joint("j1", "revolute", "base", "l1") +
         "\n<link name=\"l1\">" + kInertial + "</link>\n" + joint("j2", j2_type, "l1", "l2", j2_axis) + "\n<link name=\"l2\">" +
         l2_inertial + "</link>\n" + joint("tipj", "fixed", "l2", "tip") + "\n<link name=\"tip\"/>\n" + extra + "</robot>\n";
}

class Codegen : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing_support::fresh_dir(::testing::UnitTest::GetInstance()->current_test_info()->name()); }
  void TearDown() override { fs::remove_all(dir_); }

  // Writes the URDF (if given) and a config, runs the generator into dir/out.
  testing_support::CommandResult generate(const std::string* urdf, const std::string& config_extra = "",
                                          const std::string& ee = "tip", const std::string& armature = "0.1") {
    if (urdf) write_text(dir_ / "r.urdf", *urdf);
    write_text(dir_ / "robot.yaml", "name: r\nurdf: r.urdf\nee_frame: " + ee + "\narmature: " + armature + "\n" + config_extra);
    return run_command(std::string(ROBOT_CODEGEN_EXE) + " --config " + (dir_ / "robot.yaml").string() + " --out " +
                       (dir_ / "out").string());
  }

  // The generator failed, said why (every fragment), and wrote nothing.
  void expect_rejected(const testing_support::CommandResult& r, const std::vector<std::string>& fragments) {
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("robot-codegen: error: "), std::string::npos) << r.output;
    for (const auto& f : fragments) EXPECT_NE(r.output.find(f), std::string::npos) << "missing '" << f << "' in: " << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "out") && !fs::is_empty(dir_ / "out")) << "partial output written";
  }

  fs::path dir_;
};

TEST_F(Codegen, GoodUrdfGeneratesAllFiles) {
  const std::string u = good_urdf();
  const auto r = generate(&u);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"include/r/dynamics.hpp", "src/model_detail.hpp", "src/lane_passes.hpp", "src/kinematics.cpp",
                        "src/rnea.cpp", "src/crba.cpp", "src/minv.cpp", "src/aba.cpp", "src/rnea_derivatives.cpp",
                        "src/aba_derivatives.cpp", "src/node_derivatives.cpp"}) {
    EXPECT_TRUE(fs::exists(dir_ / "out" / f)) << f;
  }
}

// The pack width of the lane passes: 4 and 8 generate code for the matching rbd::lanes::kWidth (checked
// there by a static_assert), anything else is refused by name.
TEST_F(Codegen, LaneWidthOtherThanFourOrEightIsRefused) {
  const std::string cfg = std::string(IIWA_CONFIG);
  for (const char* w : {"4", "8"}) {
    const auto r = run_command(std::string(ROBOT_CODEGEN_EXE) + " --config " + cfg + " --lane-width " + w + " --out " + (dir_ / w).string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    std::ifstream in(dir_ / w / "src/lane_passes.hpp");
    std::stringstream ss;
    ss << in.rdbuf();
    EXPECT_NE(ss.str().find(std::string("static_assert(lanes::kWidth == ") + w + ","), std::string::npos) << w;
  }
  const auto bad = run_command(std::string(ROBOT_CODEGEN_EXE) + " --config " + cfg + " --lane-width 5 --out " + (dir_ / "5").string());
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("--lane-width"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir_ / "5"));
}

TEST_F(Codegen, OutputIsDeterministicAndMatchesTheBuild) {
  const std::string cfg = std::string(IIWA_CONFIG);
  const auto a = run_command(std::string(ROBOT_CODEGEN_EXE) + " --config " + cfg + " --label robot/iiwa14/robot.yaml --lane-width " IIWA_LANE_WIDTH " --out " + (dir_ / "a").string());
  ASSERT_EQ(a.exit_code, 0) << a.output;
  ::sleep(1);  // a timestamp would differ
  const auto b = run_command(std::string(ROBOT_CODEGEN_EXE) + " --config " + cfg + " --label robot/iiwa14/robot.yaml --lane-width " IIWA_LANE_WIDTH " --out " + (dir_ / "b").string());
  ASSERT_EQ(b.exit_code, 0) << b.output;
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir_ / "a")) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), dir_ / "a");
    const auto read = [](const fs::path& p) {
      std::ifstream in(p, std::ios::binary);
      std::stringstream ss;
      ss << in.rdbuf();
      return ss.str();
    };
    const std::string x = read(e.path());
    EXPECT_EQ(x, read(dir_ / "b" / rel)) << rel;
    EXPECT_EQ(x, read(fs::path(IIWA_GENERATED_DIR) / rel)) << rel << " differs from the build's generated file";
    EXPECT_FALSE(std::regex_search(x, std::regex("[0-9]{2}:[0-9]{2}:[0-9]{2}|20[0-9]{2}-[0-9]{2}-[0-9]{2}"))) << rel << " has a timestamp";
    ++files;
  }
  EXPECT_EQ(files, 11);
}

TEST_F(Codegen, SharedIiwaUrdfWithEdgeInertiaIsAccepted) {
  // L2's inertia sits exactly on the triangle-inequality edge (Ixx + Iyy = Izz).
  write_text(dir_ / "robot.yaml", "name: iiwa\nurdf: " + std::string(SHARED_IIWA_URDF) + "\nee_frame: contact\narmature: 0.1\n");
  const auto r = run_command(std::string(ROBOT_CODEGEN_EXE) + " --config " + (dir_ / "robot.yaml").string() + " --out " + (dir_ / "out").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST_F(Codegen, MissingUrdfFile) {
  const auto r = generate(nullptr);
  expect_rejected(r, {"r.urdf", "cannot open the URDF file"});
}

TEST_F(Codegen, MissingConfigFile) {
  const auto r = run_command(std::string(ROBOT_CODEGEN_EXE) + " --config " + (dir_ / "nope.yaml").string() + " --out " + (dir_ / "out").string());
  expect_rejected(r, {"nope.yaml", "cannot open"});
}

TEST_F(Codegen, MalformedXml) {
  std::string u = good_urdf();
  u.resize(u.size() - 10);  // cut the closing tags
  expect_rejected(generate(&u), {"r.urdf", "malformed XML at line"});
}

TEST_F(Codegen, NoRobotElement) {
  const std::string u = "<?xml version=\"1.0\"?>\n<robut name=\"x\"/>\n";
  expect_rejected(generate(&u), {"r.urdf", "no <robot>"});
}

TEST_F(Codegen, SeveralRoots) {
  const std::string u = good_urdf(kInertial, "0 1 0", "revolute", "<link name=\"stray\"/>\n");
  expect_rejected(generate(&u), {"r.urdf", "Two root links", "stray"});
}

TEST_F(Codegen, NoRootBecauseOfALoop) {
  const std::string u = good_urdf(kInertial, "0 1 0", "revolute", joint("back", "revolute", "tip", "base") + "\n");
  expect_rejected(generate(&u), {"r.urdf", "joint 'back'", "its own ancestor", "only trees"});
}

TEST_F(Codegen, JointWithItsLinkAsParentAndChild) {
  // Found by the fuzzer: urdfdom links such a model into a shared-pointer cycle (a leak).
  const std::string u = good_urdf(kInertial, "0 1 0", "revolute", "<link name=\"s\"/>" + joint("self", "revolute", "s", "s") + "\n");
  expect_rejected(generate(&u), {"r.urdf", "joint 'self'", "link 's' is its own ancestor"});
}

TEST_F(Codegen, LoopBelowAValidRoot) {
  // l2 gets a second parent joint: urdfdom accepts this, the generator must not loop.
  const std::string u = "<robot name=\"r\"><link name=\"w\"/>" + joint("a", "revolute", "w", "l1") + "<link name=\"l1\">" + kInertial +
                        "</link>" + joint("b", "revolute", "l1", "l2") + "<link name=\"l2\">" + kInertial + "</link>" +
                        joint("c", "revolute", "l2", "l1") + "<link name=\"tip\"/>" + joint("d", "fixed", "l2", "tip") + "</robot>";
  expect_rejected(generate(&u), {"r.urdf", "link 'l1' is the child of two joints", "loop"});
}

TEST_F(Codegen, FloatingJoint) {
  const std::string u = good_urdf(kInertial, "0 1 0", "floating");
  expect_rejected(generate(&u), {"r.urdf", "joint 'j2'", "'floating' is not supported"});
}

TEST_F(Codegen, PlanarJoint) {
  const std::string u = good_urdf(kInertial, "0 1 0", "planar");
  expect_rejected(generate(&u), {"r.urdf", "joint 'j2'", "'planar' is not supported"});
}

TEST_F(Codegen, ContinuousJointIsSupported) {
  const std::string u = good_urdf(kInertial, "0 1 0", "continuous");
  EXPECT_EQ(generate(&u).exit_code, 0);
}

TEST_F(Codegen, ZeroLengthAxis) {
  const std::string u = good_urdf(kInertial, "0 0 0");
  expect_rejected(generate(&u), {"r.urdf", "joint 'j2'", "<axis xyz> has zero length"});
}

// Massless links, links without <inertial> and point masses are accepted, as Pinocchio's parser
// does, as long as every joint still moves some inertia: l2 is massless, its fixed child carries mass.
TEST_F(Codegen, MasslessLinksAndPointMassesAreAccepted) {
  const std::string massless = "<inertial><mass value=\"0\"/><inertia ixx=\"0\" iyy=\"0\" izz=\"0\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>";
  const std::string point = "<inertial><origin xyz=\"0.1 0 0\"/><mass value=\"0.5\"/><inertia ixx=\"0\" iyy=\"0\" izz=\"0\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>";
  std::string u = good_urdf(massless, "0 1 0", "revolute", joint("toolj", "fixed", "l2", "tool") + "<link name=\"tool\">" + point + "</link>\n");
  EXPECT_EQ(generate(&u, "", "tip", "0").exit_code, 0) << generate(&u, "", "tip", "0").output;
  u = good_urdf("", "0 1 0", "revolute", joint("toolj", "fixed", "l2", "tool") + "<link name=\"tool\">" + point + "</link>\n");
  EXPECT_EQ(generate(&u, "", "tip", "0").exit_code, 0);
}

TEST_F(Codegen, JointThatMovesNoInertiaIsRefused) {
  const std::string u = good_urdf("");
  expect_rejected(generate(&u, "", "tip", "0"), {"r.urdf", "joint 'j2'", "moves no inertia", "armature", "locked_joints"});
  // An armature makes M regular again.
  EXPECT_EQ(generate(&u, "", "tip", "0.1").exit_code, 0);
}

TEST_F(Codegen, ZeroMassWithInertiaIsAccepted) {
  const std::string u = good_urdf("<inertial><mass value=\"0\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>");
  EXPECT_EQ(generate(&u).exit_code, 0);
}

TEST_F(Codegen, NegativeMass) {
  const std::string u = good_urdf("<inertial><mass value=\"-2\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>");
  expect_rejected(generate(&u), {"r.urdf", "link 'l2'", "<mass value=-2> is negative", "0 for a massless link"});
}

TEST_F(Codegen, InertiaNotPositiveDefinite) {
  const std::string u = good_urdf("<inertial><mass value=\"1\"/><inertia ixx=\"1\" iyy=\"-1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>");
  expect_rejected(generate(&u), {"r.urdf", "link 'l2'", "not positive semi-definite"});
}

TEST_F(Codegen, InertiaViolatesTriangleInequality) {
  const std::string u = good_urdf("<inertial><mass value=\"1\"/><inertia ixx=\"0.1\" iyy=\"0.1\" izz=\"0.3\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>");
  expect_rejected(generate(&u), {"r.urdf", "link 'l2'", "triangle inequality"});
}

TEST_F(Codegen, MissingEndEffectorFrame) {
  const std::string u = good_urdf();
  expect_rejected(generate(&u, "", "gripper"), {"robot.yaml", "ee_frame", "'gripper'", "tip"});
}

TEST_F(Codegen, ArmatureCountMismatch) {
  const std::string u = good_urdf();
  expect_rejected(generate(&u, "", "tip", "[0.1, 0.1, 0.1]"), {"robot.yaml", "'armature' has 3 values", "2 moving joints"});
}

TEST_F(Codegen, ConfigUnknownKey) {
  const std::string u = good_urdf();
  expect_rejected(generate(&u, "gravty: [0, 0, -9.81]\n"), {"robot.yaml", "unknown key 'gravty'"});
}

TEST_F(Codegen, ConfigBadGravity) {
  const std::string u = good_urdf();
  expect_rejected(generate(&u, "gravity: [0, -9.81]\n"), {"robot.yaml", "'gravity' must be a list of 3 numbers"});
}

TEST_F(Codegen, ConfigMissingKey) {
  write_text(dir_ / "robot.yaml", "name: r\nurdf: r.urdf\narmature: 0\n");
  const auto r = run_command(std::string(ROBOT_CODEGEN_EXE) + " --config " + (dir_ / "robot.yaml").string() + " --out " + (dir_ / "out").string());
  expect_rejected(r, {"robot.yaml", "missing key 'ee_frame'"});
}

// --- sub-chains, locked and mimic joints, limits -------------------------------------------------

// base -j1-> l1 -j2-> l2 -fixed-> tip, plus a finger pair on l2 (f2 mimics f1) and a side arm on l1.
std::string hand_urdf() {
  const std::string f = "<link name=\"f1\">" + kInertial + "</link><link name=\"f2\">" + kInertial + "</link>" +
                        "<link name=\"side\">" + kInertial + "</link>";
  return good_urdf(kInertial, "0 1 0", "revolute",
                   f + joint("fj1", "prismatic", "l2", "f1") + joint("side_j", "revolute", "l1", "side") +
                       "<joint name=\"fj2\" type=\"prismatic\"><parent link=\"l2\"/><child link=\"f2\"/><axis xyz=\"0 -1 0\"/>"
                       "<limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"1\"/><mimic joint=\"fj1\" multiplier=\"2\" offset=\"0.1\"/></joint>\n");
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST_F(Codegen, SubChainWithLockedAndMimicJoints) {
  const std::string u = hand_urdf();
  const auto r = generate(&u, "tip_link: tip\nlocked_joints: {fj1: 0.2, side_j: -0.5}\n");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string h = read_file(dir_ / "out/include/r/dynamics.hpp");
  EXPECT_NE(h.find("kNq = 2;"), std::string::npos) << h;
  EXPECT_NE(h.find("Locked: joint 'fj1' held at 0.2"), std::string::npos) << h;
  EXPECT_NE(h.find("Locked: joint 'side_j' held at -0.5"), std::string::npos) << h;
  EXPECT_NE(h.find("Mimic: joint 'fj2' mimics 'fj1' (multiplier 2, offset 0.1): locked with it at 0.5"), std::string::npos) << h;
  EXPECT_NE(h.find("Chain: from 'base' to 'tip'"), std::string::npos) << h;
}

TEST_F(Codegen, JointOffTheChainMustBeLocked) {
  const std::string u = hand_urdf();
  expect_rejected(generate(&u, "tip_link: tip\nlocked_joints: {fj1: 0.2}\n"),
                  {"r.urdf", "joint 'side_j'", "not on the chain from base_link 'base' to tip_link 'tip'", "locked_joints"});
}

TEST_F(Codegen, MimicOfAMovingJointFollowsIt) {
  const std::string u = hand_urdf();
  const auto r = generate(&u, "locked_joints: {side_j: 0}\n");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string h = read_file(dir_ / "out/include/r/dynamics.hpp");
  EXPECT_NE(h.find("kNq = 3;"), std::string::npos) << h;  // j1, j2, fj1; fj2 follows fj1
  EXPECT_NE(h.find("kNumBodies = 4;"), std::string::npos) << h;
  EXPECT_NE(h.find("Mimic: joint 'fj2' mimics 'fj1' (multiplier 2, offset 0.1): it follows it, q = 2 q_fj1 + 0.1"),
            std::string::npos) << h;
  EXPECT_NE(h.find("kMimicJointNames = {\"fj2\"}"), std::string::npos) << h;
  EXPECT_NE(h.find("kMimicMaster = {2}"), std::string::npos) << h;
  EXPECT_NE(h.find("namespace full"), std::string::npos) << h;
  EXPECT_NE(read_file(dir_ / "out/src/model_detail.hpp").find("kScale = {1.0, 1.0, 1.0, 2.0}"), std::string::npos);
}

// A mimic joint added to hand_urdf() on l2: <mimic> attributes and the joint's type.
std::string hand_with_mimic(const std::string& type, const std::string& mimic) {
  std::string u = hand_urdf();
  u.insert(u.rfind("</robot>"), "<link name=\"m\">" + kInertial + "</link><joint name=\"mj\" type=\"" + type +
                                    "\"><parent link=\"l2\"/><child link=\"m\"/><axis xyz=\"1 0 0\"/><limit lower=\"-1\" " +
                                    "upper=\"1\" effort=\"10\" velocity=\"1\"/>" + mimic + "</joint>\n");
  return u;
}

TEST_F(Codegen, BadMimicsAreRefused) {
  std::string u = hand_with_mimic("prismatic", "<mimic joint=\"fj2\" multiplier=\"3\" offset=\"0.5\"/>");
  expect_rejected(generate(&u, "locked_joints: {side_j: 0}\n"),
                  {"r.urdf", "joint 'mj'", "follows a joint that is itself a mimic (of 'fj1')",
                   "<mimic joint=\"fj1\" multiplier=\"6\" offset=\"0.8\"/>"});
  u = hand_with_mimic("prismatic", "<mimic joint=\"nothing\"/>");
  expect_rejected(generate(&u, "locked_joints: {side_j: 0}\n"), {"r.urdf", "joint 'mj'", "<mimic joint='nothing'> names no joint"});
  u = hand_with_mimic("prismatic", "<mimic joint=\"fj1\" multiplier=\"0\" offset=\"0.2\"/>");
  expect_rejected(generate(&u, "locked_joints: {side_j: 0}\n"), {"r.urdf", "joint 'mj'", "multiplier must be finite and non-zero", "fixed"});
  u = hand_with_mimic("revolute", "<mimic joint=\"fj1\"/>");
  expect_rejected(generate(&u, "locked_joints: {side_j: 0}\n"),
                  {"r.urdf", "joint 'mj'", "the joint is revolute but 'fj1' is prismatic", "same type"});
  u = hand_with_mimic("revolute", "<mimic joint=\"j1\"/>");  // j1 is above base_link l1
  expect_rejected(generate(&u, "base_link: l1\nlocked_joints: {side_j: 0}\n"),
                  {"r.urdf", "joint 'mj'", "<mimic joint='j1'> follows a joint that is not part of the model", "base_link 'l1'"});
  u = hand_urdf();
  expect_rejected(generate(&u, "locked_joints: {side_j: 0, fj2: 0.1}\n"),
                  {"r.urdf", "joint 'fj2'", "locks it, but its <mimic joint='fj1'> follows a joint that moves", "lock the master instead"});
}

// The mass check on the reduced M: a joint that moves nothing itself is fine when its mimic moves inertia.
TEST_F(Codegen, MimicCarriesItsMastersInertia) {
  std::string u = hand_urdf();
  u.replace(u.find("<link name=\"f1\">"), std::string("<link name=\"f1\">" + kInertial + "</link>").size(), "<link name=\"f1\"/>");
  const auto r = generate(&u, "locked_joints: {side_j: 0}\n", "tip", "0");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  fs::remove_all(dir_ / "out");
  u.replace(u.find("<link name=\"f2\">"), std::string("<link name=\"f2\">" + kInertial + "</link>").size(), "<link name=\"f2\"/>");
  expect_rejected(generate(&u, "locked_joints: {side_j: 0}\n", "tip", "0"),
                  {"r.urdf", "joint 'fj1'", "moves no inertia", "and the mimic joints that follow it", "M(0)[2][2] = 0"});
}

TEST_F(Codegen, MimicLockedAtAContradictingValueIsRefused) {
  const std::string u = hand_urdf();
  expect_rejected(generate(&u, "locked_joints: {fj1: 0.2, fj2: 0.0, side_j: 0}\n"), {"joint 'fj2'", "contradicts", "locked with it at 0.5"});
}

TEST_F(Codegen, LockedJointThatDoesNotExist) {
  const std::string u = good_urdf();
  expect_rejected(generate(&u, "locked_joints: {finger: 0}\n"), {"robot.yaml", "locked_joints.finger", "has no joint 'finger'"});
  expect_rejected(generate(&u, "locked_joints: {tipj: 0}\n"), {"robot.yaml", "locked_joints.tipj", "fixed already"});
}

TEST_F(Codegen, LockedValueOutsideTheLimits) {
  const std::string u = good_urdf();
  expect_rejected(generate(&u, "locked_joints: {j2: 1.5}\n"), {"r.urdf", "joint 'j2'", "locked at 1.5", "within the limits"});
}

TEST_F(Codegen, TipNotBelowTheBase) {
  const std::string u = hand_urdf();
  expect_rejected(generate(&u, "base_link: l2\ntip_link: l1\n"), {"robot.yaml", "tip_link", "'l1' is not below base_link 'l2'"});
  expect_rejected(generate(&u, "tip_link: nowhere\n"), {"robot.yaml", "tip_link", "'nowhere' is not a link"});
  expect_rejected(generate(&u, "base_link: nowhere\n"), {"robot.yaml", "base_link", "'nowhere' is not a link"});
}

TEST_F(Codegen, BaseLinkDropsWhatIsAboveIt) {
  const std::string u = good_urdf();
  const auto r = generate(&u, "base_link: l1\n");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string h = read_file(dir_ / "out/include/r/dynamics.hpp");
  EXPECT_NE(h.find("kNq = 1;"), std::string::npos);
  EXPECT_NE(h.find("world frame = link 'l1'"), std::string::npos);
  EXPECT_NE(h.find("Base: link 'l1'"), std::string::npos);
  fs::remove_all(dir_ / "out");
  expect_rejected(generate(&u, "base_link: l1\n", "base"), {"robot.yaml", "ee_frame", "below base_link 'l1'"});
}

TEST_F(Codegen, MovingJointWithoutVelocityOrEffortLimit) {
  const std::string no_limit = good_urdf(kInertial, "0 1 0", "continuous");
  std::string v = no_limit;
  const size_t at = v.find("<limit", v.find("name=\"j2\""));
  v.replace(at, v.find("/>", at) + 2 - at, "");
  expect_rejected(generate(&v), {"r.urdf", "joint 'j2'", "needs <limit effort=", "OCP bounds its torque and velocity"});
  std::string w = no_limit;
  const size_t at2 = w.find("<limit", w.find("name=\"j2\""));
  w.replace(at2, w.find("/>", at2) + 2 - at2, "<limit effort=\"0\" velocity=\"1\"/>");
  expect_rejected(generate(&w), {"r.urdf", "joint 'j2'", "effort=0", "must be positive"});
}

TEST_F(Codegen, ArmatureByJointName) {
  const std::string u = good_urdf();
  ASSERT_EQ(generate(&u, "", "tip", "{j1: 0.1, j2: 0.3}").exit_code, 0);
  EXPECT_NE(read_file(dir_ / "out/include/r/dynamics.hpp").find("kArmature = {0.1, 0.3}"), std::string::npos);
  fs::remove_all(dir_ / "out");
  expect_rejected(generate(&u, "", "tip", "{j1: 0.1}"), {"robot.yaml", "no value for the moving joint 'j2'"});
  expect_rejected(generate(&u, "", "tip", "{j1: 0.1, j2: 0.1, j9: 1}"), {"robot.yaml", "armature.j9", "not a moving joint"});
}

// The URDFs of ../shared/robot as they are: the Panda with its fingers locked or moving, the UR5.
TEST_F(Codegen, SharedPandaAndUr5AreAcceptedUnedited) {
  for (const char* r : {"panda", "ur5"}) {
    const auto out = run_command(std::string(ROBOT_CODEGEN_EXE) + " --config " + ROBOT_DIR + "/" + r + "/robot.yaml --out " +
                                 (dir_ / r).string());
    EXPECT_EQ(out.exit_code, 0) << out.output;
  }
  write_text(dir_ / "p.yaml", std::string("name: p\nurdf: ") + ROBOT_DIR + "/panda/panda.urdf\nee_frame: panda_hand_tcp\narmature: 0\n");
  const auto unlocked = run_command(std::string(ROBOT_CODEGEN_EXE) + " --config " + (dir_ / "p.yaml").string() + " --out " + (dir_ / "p").string());
  ASSERT_EQ(unlocked.exit_code, 0) << unlocked.output;  // the fingers move, the second following the first
  const std::string h = read_file(dir_ / "p/include/p/dynamics.hpp");
  EXPECT_NE(h.find("kNv = 8;"), std::string::npos);
  EXPECT_NE(h.find("Mimic: joint 'panda_finger_joint2' mimics 'panda_finger_joint1'"), std::string::npos);
}

}  // namespace
