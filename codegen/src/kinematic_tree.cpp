#include "kinematic_tree.hpp"

#include <console_bridge/console.h>
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "error.hpp"
#include "robot_config.hpp"

namespace codegen {
namespace {

// Collects urdfdom's console_bridge messages so that they can be reported with the file name.
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!messages.empty()) messages += "; ";
      messages += text;
    }
  }
  std::string messages;
};

struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Pose operator*(const Pose& o) const { return {R * o.R, R * o.p + p}; }
};

Pose to_pose(const urdf::Pose& u) {
  // From urdfdom's quaternion (built from rpy), the way Pinocchio's URDF parser does it.
  Pose t;
  double x, y, z, w;
  u.rotation.getQuaternion(x, y, z, w);
  t.R = Eigen::Quaterniond(w, x, y, z).toRotationMatrix();
  t.p = Eigen::Vector3d(u.position.x, u.position.y, u.position.z);
  return t;
}

bool finite(const Eigen::Matrix3d& m) { return m.allFinite(); }

// Rotation taking the body z axis onto the (unit) joint axis a.
Eigen::Matrix3d align_z_to(const Eigen::Vector3d& a) {
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  if ((a - z).norm() < 1e-15) return Eigen::Matrix3d::Identity();
  if ((a + z).norm() < 1e-15) return Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return Eigen::Quaterniond::FromTwoVectors(z, a).toRotationMatrix();
}

class TreeBuilder {
 public:
  TreeBuilder(const std::string& file, KinematicTree& tree) : file_(file), tree_(tree) {}

  [[noreturn]] void fail(const std::string& what) const { throw Error(file_ + ": " + what); }

  // Adds the inertial of `link` (pose `T` in the frame of body `body`) to that body.
  void merge_inertial(const urdf::Link& link, int body, const Pose& T, bool required) {
    if (!link.inertial) {
      if (required) fail("link '" + link.name + "' is moved by a joint but has no <inertial>");
      return;
    }
    const urdf::Inertial& in = *link.inertial;
    const double m = in.mass;
    if (!std::isfinite(m)) fail("link '" + link.name + "': <mass> is not a finite number");
    if (m <= 0.0) {
      std::ostringstream s;
      s << "link '" << link.name << "': <mass value=" << m << "> must be positive";
      fail(s.str());
    }
    Eigen::Matrix3d Ic;
    Ic << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    if (!finite(Ic)) fail("link '" + link.name + "': <inertia> has a non-finite entry");
    // Positive definite, and physically consistent up to round-off (triangle inequality).
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(Ic);
    const Eigen::Vector3d l = eig.eigenvalues();
    const double tol = 1e-9 * std::max(1e-12, l.cwiseAbs().maxCoeff());
    if (l.minCoeff() <= 0.0) {
      std::ostringstream s;
      s << "link '" << link.name << "': <inertia> is not positive definite (eigenvalues " << l[0] << ", " << l[1]
        << ", " << l[2] << ")";
      fail(s.str());
    }
    if (l[0] + l[1] < l[2] - tol) {
      std::ostringstream s;
      s << "link '" << link.name << "': <inertia> violates the triangle inequality (principal moments " << l[0]
        << " + " << l[1] << " < " << l[2] << ")";
      fail(s.str());
    }
    if (body < 0) return;  // fixed to the world: its inertia plays no role
    const Pose Ti = T * to_pose(in.origin);
    if (!finite(Ti.R) || !Ti.p.allFinite()) fail("link '" + link.name + "': <inertial><origin> is not finite");
    const Eigen::Matrix3d Ib = Ti.R * Ic * Ti.R.transpose();  // about the com, body axes
    const Eigen::Vector3d c = Ti.p;
    Body& b = tree_.bodies[static_cast<size_t>(body)];
    b.mass += m;
    b.h += m * c;
    b.I += Ib + m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  }

  // Depth-first over the URDF tree; children in urdfdom's (joint-name) order, as Pinocchio.
  void visit(const urdf::Link& link, int body, const Pose& T, bool driven) {
    if (!visited_.insert(link.name).second) fail("link '" + link.name + "' is reached twice: the structure has a loop");
    TreeFrame f;
    f.name = link.name;
    f.body = body;
    f.R = T.R;
    f.p = T.p;
    tree_.frames.push_back(f);
    merge_inertial(link, body, T, driven);

    std::vector<urdf::JointSharedPtr> joints = link.child_joints;
    std::sort(joints.begin(), joints.end(), [](const auto& a, const auto& b) { return a->name < b->name; });
    for (const auto& j : joints) {
      const urdf::LinkConstSharedPtr child = find_link(j->child_link_name, j->name);
      const Pose To = T * to_pose(j->parent_to_joint_origin_transform);
      if (!finite(To.R) || !To.p.allFinite()) fail("joint '" + j->name + "': <origin> is not finite");
      switch (j->type) {
        case urdf::Joint::FIXED:
          visit(*child, body, To, false);
          break;
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS:
        case urdf::Joint::PRISMATIC:
          add_body(*j, *child, body, To);
          break;
        case urdf::Joint::FLOATING:
          fail("joint '" + j->name + "': type 'floating' is not supported (fixed-base robots only)");
        case urdf::Joint::PLANAR:
          fail("joint '" + j->name + "': type 'planar' is not supported (1-DoF joints only)");
        default:
          fail("joint '" + j->name + "': unknown joint type");
      }
    }
  }

  void add_body(const urdf::Joint& j, const urdf::Link& child, int parent, const Pose& To) {
    const Eigen::Vector3d a(j.axis.x, j.axis.y, j.axis.z);
    if (!a.allFinite()) fail("joint '" + j.name + "': <axis> is not finite");
    if (a.norm() < 1e-12) fail("joint '" + j.name + "': <axis xyz> has zero length");
    const Eigen::Vector3d axis = a.normalized();
    const Eigen::Matrix3d Ra = align_z_to(axis);

    Body b;
    b.joint_name = j.name;
    b.link_name = child.name;
    b.type = j.type == urdf::Joint::PRISMATIC ? JointType::Prismatic : JointType::Revolute;
    b.continuous = j.type == urdf::Joint::CONTINUOUS;
    b.parent = parent;
    b.R = To.R * Ra;
    b.p = To.p;
    if (j.limits) {
      b.lower = j.limits->lower;
      b.upper = j.limits->upper;
      b.velocity = j.limits->velocity;
      b.effort = j.limits->effort;
    } else if (!b.continuous) {
      fail("joint '" + j.name + "': a " + std::string(b.type == JointType::Prismatic ? "prismatic" : "revolute") +
           " joint needs <limit>");
    }
    if (b.continuous) {
      b.lower = -INFINITY;
      b.upper = INFINITY;
    } else if (!(b.lower <= b.upper)) {
      fail("joint '" + j.name + "': <limit lower> is above <limit upper>");
    }
    if (!(b.velocity >= 0.0) || !(b.effort >= 0.0)) {
      fail("joint '" + j.name + "': <limit velocity/effort> must be non-negative");
    }
    tree_.bodies.push_back(b);
    const int idx = static_cast<int>(tree_.bodies.size()) - 1;
    Pose link_in_body;
    link_in_body.R = Ra.transpose();
    visit(child, idx, link_in_body, true);
  }

  urdf::LinkConstSharedPtr find_link(const std::string& name, const std::string& joint) {
    urdf::LinkConstSharedPtr l = model_->getLink(name);
    if (!l) fail("joint '" + joint + "': child link '" + name + "' does not exist");
    return l;
  }

  void run() {
    std::ifstream in(file_);
    if (!in) fail("cannot open the URDF file");
    std::stringstream ss;
    ss << in.rdbuf();
    run_xml(ss.str());
  }

  // The URDF text itself (file_ names it in messages).
  void run_xml(const std::string& xml) {
    {
      tinyxml2::XMLDocument doc;
      if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS) {
        fail("malformed XML at line " + std::to_string(doc.ErrorLineNum()) + ": " + doc.ErrorStr());
      }
      const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
      if (!robot) fail("malformed URDF: no <robot> root element");
      check_joint_graph(*robot);
    }

    CapturingHandler handler;
    console_bridge::useOutputHandler(&handler);
    model_ = urdf::parseURDF(xml);
    console_bridge::restorePreviousOutputHandler();
    if (!model_) {
      fail("invalid URDF: " + (handler.messages.empty() ? std::string("urdfdom rejected the file") : handler.messages));
    }
    tree_.robot_name = model_->getName();
    const urdf::LinkConstSharedPtr root = model_->getRoot();
    if (!root) fail("no root link");
    tree_.base_link = root->name;
    visit(*root, -1, Pose{}, false);
    if (tree_.bodies.empty()) fail("the robot has no moving joint");
  }

  // Checked on the XML, before urdfdom sees it: urdfdom accepts a link with two parent joints, and it
  // links its tree with shared pointers, so a loop in the joint graph (a link that is the child of
  // two joints or its own ancestor) would also leak the whole model.
  void check_joint_graph(const tinyxml2::XMLElement& robot) const {
    std::map<std::string, std::pair<std::string, std::string>> parent_of;  // child link -> (joint, parent link)
    for (const auto* j = robot.FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
      const auto* p = j->FirstChildElement("parent");
      const auto* c = j->FirstChildElement("child");
      if (!j->Attribute("name") || !p || !c || !p->Attribute("link") || !c->Attribute("link")) continue;  // urdfdom names it
      const std::string name = j->Attribute("name"), child = c->Attribute("link");
      const auto [it, fresh] = parent_of.emplace(child, std::pair{name, std::string(p->Attribute("link"))});
      if (!fresh) {
        fail("link '" + child + "' is the child of two joints ('" + it->second.first + "' and '" + name +
             "'): the kinematic structure has a loop, only trees are supported");
      }
    }
    for (const auto& [link, joint_parent] : parent_of) {
      std::string at = link;
      for (std::size_t up = 0; parent_of.count(at) != 0; ++up) {
        at = parent_of.at(at).second;
        if (at == link || up > parent_of.size()) {
          fail("joint '" + joint_parent.first + "': link '" + link +
               "' is its own ancestor or hangs below a loop: only trees are supported");
        }
      }
    }
  }

 private:
  std::string file_;
  KinematicTree& tree_;
  urdf::ModelInterfaceSharedPtr model_;
  std::set<std::string> visited_;
};

}  // namespace

namespace {
// What build_tree and build_tree_from_xml share after the URDF was read: armature and EE frame.
KinematicTree finish_tree(KinematicTree tree, const std::string& urdf_name, const RobotConfig& config) {
  const size_t n = tree.bodies.size();
  if (config.armature.size() != 1 && config.armature.size() != n) {
    throw Error(config.path + ": key 'armature' has " + std::to_string(config.armature.size()) +
                " values but the robot has " + std::to_string(n) + " moving joints");
  }
  for (size_t i = 0; i < n; ++i) tree.bodies[i].armature = config.armature.size() == 1 ? config.armature[0] : config.armature[i];

  for (size_t i = 0; i < tree.frames.size(); ++i) {
    if (tree.frames[i].name == config.ee_frame) tree.ee_frame = static_cast<int>(i);
  }
  if (tree.ee_frame < 0) {
    std::string names;
    for (const auto& f : tree.frames) names += (names.empty() ? "" : ", ") + f.name;
    throw Error(config.path + ": key 'ee_frame': frame '" + config.ee_frame + "' is not a link of " + urdf_name +
                " (links: " + names + ")");
  }
  return tree;
}

}  // namespace

KinematicTree build_tree(const std::string& urdf_path, const RobotConfig& config) {
  KinematicTree tree;
  tree.gravity = config.gravity;
  TreeBuilder builder(urdf_path, tree);
  builder.run();
  return finish_tree(std::move(tree), urdf_path, config);
}

KinematicTree build_tree_from_xml(const std::string& xml, const std::string& name, const RobotConfig& config) {
  KinematicTree tree;
  tree.gravity = config.gravity;
  TreeBuilder builder(name, tree);
  builder.run_xml(xml);
  return finish_tree(std::move(tree), name, config);
}

}  // namespace codegen
