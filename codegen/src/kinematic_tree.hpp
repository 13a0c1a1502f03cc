// The generator's input representation: a fixed-base kinematic tree of 1-DoF bodies.
//
// Every moving URDF joint becomes a body whose frame is the joint frame, rotated (at
// generation time) so that the joint axis is the body's local z axis. URDF links hung on
// fixed joints are merged into their parent body (inertia summed) and kept as frames.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace codegen {

enum class JointType { Revolute, Prismatic };

struct Body {
  std::string joint_name;   // the URDF joint that moves this body
  std::string link_name;    // the URDF link it drives
  JointType type = JointType::Revolute;
  bool continuous = false;  // URDF 'continuous': revolute without position limits
  int parent = -1;          // index of the parent body, -1 for the fixed base
  // Pose of the body frame in the parent body frame at q = 0 (joint origin and axis alignment).
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  // Inertia in the body frame, merged fixed children included: mass, first moment h = m c,
  // rotational inertia about the body-frame origin (not about the centre of mass).
  double mass = 0.0;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  double armature = 0.0;
  double lower = 0.0, upper = 0.0, velocity = 0.0, effort = 0.0;
  // A <mimic> joint that follows a moving joint of the model: q = mimic_multiplier q[mimic_master] +
  // mimic_offset (v and a scaled alike). It has no coordinate of its own; -1: an independent joint.
  int mimic_master = -1;
  double mimic_multiplier = 1.0, mimic_offset = 0.0;
};

// A URDF link frame: pose relative to its body frame (body -1: the fixed base).
struct TreeFrame {
  std::string name;
  int body = -1;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

struct KinematicTree {
  std::string robot_name;       // URDF robot name
  std::string base_link;        // the fixed base: the URDF root link or robot.yaml's base_link
  bool base_is_root = true;     // base_link is the URDF root
  // What the generated header must say about the model beyond the URDF (sub-chain, locked and mimic
  // joints, links left out), one sentence each; empty for a whole URDF with no locked joint.
  std::vector<std::string> notes;
  std::vector<Body> bodies;     // topological order: parent index < own index
  std::vector<TreeFrame> frames;    // one per URDF link, in body order
  int ee_frame = -1;            // index into frames
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.81);

  // True if body a is an ancestor of body b or b itself.
  bool supports(int a, int b) const {
    for (int k = b; k >= 0; k = parent(k)) {
      if (k == a) return true;
    }
    return false;
  }
  int parent(int i) const { return bodies[static_cast<size_t>(i)].parent; }  // -1 for the base
  int size() const { return static_cast<int>(bodies.size()); }
  bool is_mimic(int i) const { return bodies[static_cast<size_t>(i)].mimic_master >= 0; }
  bool has_mimic() const {
    for (int i = 0; i < size(); ++i)
      if (is_mimic(i)) return true;
    return false;
  }
  // The model's coordinates (q, v, a, tau): the bodies that are not mimics, in body order.
  std::vector<int> coordinate_bodies() const {
    std::vector<int> c;
    for (int i = 0; i < size(); ++i)
      if (!is_mimic(i)) c.push_back(i);
    return c;
  }
  // The coordinate that moves body i (its master's for a mimic).
  int coordinate(int i) const {
    const int b = is_mimic(i) ? bodies[static_cast<size_t>(i)].mimic_master : i;
    int c = 0;
    for (int k = 0; k < b; ++k) c += is_mimic(k) ? 0 : 1;
    return c;
  }
};

struct RobotConfig;

// Parses the URDF file with urdfdom and builds the tree. Throws codegen::Error with a
// message naming the file, the element and the problem.
KinematicTree build_tree(const std::string& urdf_path, const RobotConfig& config);
// The same from the URDF text; `name` stands for the file in messages (tests, fuzzing).
KinematicTree build_tree_from_xml(const std::string& xml, const std::string& name, const RobotConfig& config);

// Refuses a tree whose joint-space inertia M is singular at q = 0: a joint whose links (and those below
// them) carry no inertia about its axis and that has no armature (mass_check.cpp). `urdf_name` names
// the file in the message.
void check_mass_matrix(const KinematicTree& tree, const std::string& urdf_name);

}  // namespace codegen
