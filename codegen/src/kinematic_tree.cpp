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
#include <optional>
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

std::string num(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

// Rotation taking the body z axis onto the (unit) joint axis a.
Eigen::Matrix3d align_z_to(const Eigen::Vector3d& a) {
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  if ((a - z).norm() < 1e-15) return Eigen::Matrix3d::Identity();
  if ((a + z).norm() < 1e-15) return Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return Eigen::Quaterniond::FromTwoVectors(z, a).toRotationMatrix();
}

// The child frame of a moving joint held at `value`, relative to the joint origin.
Pose joint_motion(const urdf::Joint& j, double value) {
  Eigen::Vector3d a(j.axis.x, j.axis.y, j.axis.z);
  Pose m;
  if (!a.allFinite() || a.norm() < 1e-12) return m;  // refused where the joint would move
  a.normalize();
  if (j.type == urdf::Joint::PRISMATIC) {
    m.p = value * a;
  } else {
    m.R = Eigen::AngleAxisd(value, a).toRotationMatrix();
  }
  return m;
}

// The <inertial>'s rotational inertia about its centre of mass, checked: a finite, non-negative mass
// (0: a massless link) and a finite, positive semi-definite tensor that obeys the triangle inequality
// (all zero: a point mass, or nothing at all). Throws naming the file and the link.
Eigen::Matrix3d checked_inertia(const std::string& file, const std::string& link, const urdf::Inertial& in) {
  const auto fail = [&](const std::string& what) { throw Error(file + ": link '" + link + "': " + what); };
  const double m = in.mass;
  if (!std::isfinite(m)) fail("<mass> is not a finite number");
  if (m < 0.0) {
    std::ostringstream s;
    s << "<mass value=" << m << "> is negative: write the mass in kg (0 for a massless link)";
    fail(s.str());
  }
  Eigen::Matrix3d Ic;
  Ic << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!finite(Ic)) fail("<inertia> has a non-finite entry");
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(Ic);
  const Eigen::Vector3d l = eig.eigenvalues();
  const double tol = 1e-9 * std::max(1e-12, l.cwiseAbs().maxCoeff());
  if (l.minCoeff() < -tol) {
    std::ostringstream s;
    s << "<inertia> is not positive semi-definite (eigenvalues " << l[0] << ", " << l[1] << ", " << l[2]
      << "): write the tensor about the centre of mass in kg m^2 (all zero for a point mass)";
    fail(s.str());
  }
  if (l[0] + l[1] < l[2] - tol) {
    std::ostringstream s;
    s << "<inertia> violates the triangle inequality (principal moments " << l[0] << " + " << l[1] << " < " << l[2]
      << "): no rigid body has it; check the tensor's entries";
    fail(s.str());
  }
  return Ic;
}

class TreeBuilder {
 public:
  TreeBuilder(const std::string& file, const RobotConfig& config, KinematicTree& tree)
      : file_(file), config_(config), tree_(tree) {}

  [[noreturn]] void fail(const std::string& what) const { throw Error(file_ + ": " + what); }

  // Adds the inertial of `link` (pose `T` in the frame of body `body`) to that body. A link without
  // <inertial>, with zero mass or a point mass adds what it has (as Pinocchio's parser does); whether
  // every joint still moves some inertia is checked on the whole tree (check_mass_matrix).
  void merge_inertial(const urdf::Link& link, int body, const Pose& T) {
    if (!link.inertial) return;
    const urdf::Inertial& in = *link.inertial;
    const Eigen::Matrix3d Ic = checked_inertia(file_, link.name, in);
    if (body < 0) return;  // fixed to the world: its inertia plays no role
    const Pose Ti = T * to_pose(in.origin);
    if (!finite(Ti.R) || !Ti.p.allFinite()) fail("link '" + link.name + "': <inertial><origin> is not finite");
    const Eigen::Matrix3d Ib = Ti.R * Ic * Ti.R.transpose();  // about the com, body axes
    const Eigen::Vector3d c = Ti.p;
    const double m = in.mass;
    Body& b = tree_.bodies[static_cast<size_t>(body)];
    b.mass += m;
    b.h += m * c;
    b.I += Ib + m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  }

  // Depth-first over the URDF tree; children in urdfdom's (joint-name) order, as Pinocchio.
  void visit(const urdf::Link& link, int body, const Pose& T) {
    if (!visited_.insert(link.name).second) fail("link '" + link.name + "' is reached twice: the structure has a loop");
    TreeFrame f;
    f.name = link.name;
    f.body = body;
    f.R = T.R;
    f.p = T.p;
    tree_.frames.push_back(f);
    merge_inertial(link, body, T);

    std::vector<urdf::JointSharedPtr> joints = link.child_joints;
    std::sort(joints.begin(), joints.end(), [](const auto& a, const auto& b) { return a->name < b->name; });
    for (const auto& j : joints) {
      const urdf::LinkConstSharedPtr child = find_link(j->child_link_name, j->name);
      const Pose To = T * to_pose(j->parent_to_joint_origin_transform);
      if (!finite(To.R) || !To.p.allFinite()) fail("joint '" + j->name + "': <origin> is not finite");
      switch (j->type) {
        case urdf::Joint::FIXED:
          visit(*child, body, To);
          break;
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS:
        case urdf::Joint::PRISMATIC:
          if (const std::optional<double> value = locked_value(*j)) {
            visit(*child, body, To * joint_motion(*j, *value));
          } else {
            add_body(*j, *child, body, To);
          }
          break;
        case urdf::Joint::FLOATING:
          fail("joint '" + j->name + "': type 'floating' is not supported (fixed-base robots only): make it 'fixed', " +
               "or choose a base_link below it in robot.yaml");
        case urdf::Joint::PLANAR:
          fail("joint '" + j->name + "': type 'planar' is not supported (1-DoF joints only): make it 'fixed', or " +
               "lock it out by choosing a base_link below it in robot.yaml");
        default:
          fail("joint '" + j->name + "': unknown joint type");
      }
    }
  }

  // The value a moving joint is held at (robot.yaml's locked_joints, or a mimic of a locked joint), or
  // none if it moves. Refuses a moving joint the model cannot have (off the base-tip chain, a mimic of a
  // moving joint, a locked value outside the limits).
  std::optional<double> locked_value(const urdf::Joint& j) {
    std::optional<double> value;
    const std::string yaml = config_.path;
    if (const auto it = config_.locked_joints.find(j.name); it != config_.locked_joints.end()) value = it->second;
    if (j.mimic) value = mimic_value(j, value);
    if (value) {
      check_locked_value(j, *value);
      used_locks_.insert(j.name);
      return value;
    }
    if (!config_.tip_link.empty() && chain_joints_.count(j.name) == 0) {
      fail("joint '" + j.name + "' moves link '" + j.child_link_name + "', which is not on the chain from base_link '" +
           tree_.base_link + "' to tip_link '" + config_.tip_link + "' (robot.yaml " + yaml +
           "): lock it there under locked_joints (" + j.name + ": value), or choose another tip_link");
    }
    return value;
  }

  // A <mimic> joint: q = multiplier q_master + offset. With a locked master it is locked with it (a value
  // given for the mimic joint itself must agree); with a moving master it moves with it (none returned;
  // the master is resolved after the traversal: resolve_mimics).
  std::optional<double> mimic_value(const urdf::Joint& j, std::optional<double> given) {
    const urdf::JointMimic& m = *j.mimic;
    const urdf::JointConstSharedPtr master = model_->getJoint(m.joint_name);
    check_mimic(j, master);
    const auto it = config_.locked_joints.find(m.joint_name);
    std::ostringstream s;
    s << "Mimic: joint '" << j.name << "' mimics '" << m.joint_name << "' (multiplier " << m.multiplier << ", offset "
      << m.offset << ")";
    if (it == config_.locked_joints.end()) {
      if (given) {
        fail("joint '" + j.name + "': robot.yaml (" + config_.path + ") locks it, but its <mimic joint='" + m.joint_name +
             "'> follows a joint that moves: lock the master instead (locked_joints: {" + m.joint_name +
             ": value}; the mimic is locked with it), or leave the joint out of locked_joints");
      }
      tree_.notes.push_back(s.str() + ": it follows it, q = " + num(m.multiplier) + " q_" + m.joint_name + " + " +
                            num(m.offset) + " (v, a scaled alike), and has no coordinate of its own.");
      return std::nullopt;
    }
    const double v = m.multiplier * it->second + m.offset;
    s << ": locked with it at " << v;
    if (given && std::fabs(*given - v) > 1e-12 * std::max(1.0, std::fabs(v))) {
      fail("joint '" + j.name + "': robot.yaml locks it at a value its <mimic> contradicts (" + s.str() +
           "): write that value, or leave the joint out of locked_joints");
    }
    tree_.notes.push_back(s.str() + ".");
    return v;
  }

  // What a <mimic> may follow: an existing joint of its own type that is no mimic itself, with a
  // multiplier other than 0.
  void check_mimic(const urdf::Joint& j, const urdf::JointConstSharedPtr& master) const {
    const urdf::JointMimic& m = *j.mimic;
    const std::string el = "joint '" + j.name + "': <mimic joint='" + m.joint_name + "'>";
    if (!master) fail(el + " names no joint of the file: name the joint it follows, or remove the <mimic>");
    if (master->mimic) {
      const urdf::JointMimic& mm = *master->mimic;
      fail(el + " follows a joint that is itself a mimic (of '" + mm.joint_name + "'): follow that joint directly, " +
           "<mimic joint=\"" + mm.joint_name + "\" multiplier=\"" + num(m.multiplier * mm.multiplier) + "\" offset=\"" +
           num(m.multiplier * mm.offset + m.offset) + "\"/>");
    }
    if (m.multiplier == 0.0 || !std::isfinite(m.multiplier) || !std::isfinite(m.offset)) {
      fail(el + " has multiplier " + num(m.multiplier) + " and offset " + num(m.offset) +
           ": the multiplier must be finite and non-zero (a joint held at the offset is fixed: make it type " +
           "'fixed' with that position in its <origin>, or lock it under locked_joints in robot.yaml)");
    }
    const auto kind = [](const urdf::Joint& x) {
      return x.type == urdf::Joint::PRISMATIC ? "prismatic" : x.type == urdf::Joint::CONTINUOUS ? "continuous"
             : x.type == urdf::Joint::REVOLUTE ? "revolute" : "other";
    };
    if (std::string(kind(j)) != kind(*master)) {
      fail(el + ": the joint is " + kind(j) + " but '" + m.joint_name + "' is " + kind(*master) +
           ": a mimic follows a joint of its own type; give both the same type, or remove the <mimic>");
    }
  }

  // Every moving mimic's master is a moving joint of the model (below base_link, on the chain, not locked).
  void resolve_mimics() {
    for (const auto& [body, j] : pending_mimics_) {
      const urdf::JointMimic& m = *j->mimic;
      int master = -1;
      for (int i = 0; i < tree_.size(); ++i)
        if (tree_.bodies[static_cast<size_t>(i)].joint_name == m.joint_name) master = i;
      if (master < 0) {
        fail("joint '" + j->name + "': <mimic joint='" + m.joint_name + "'> follows a joint that is not part of the " +
             "model (not below base_link '" + tree_.base_link + "'): lock both under locked_joints in robot.yaml (" +
             config_.path + "), or choose a base_link above '" + m.joint_name + "'");
      }
      Body& b = tree_.bodies[static_cast<size_t>(body)];
      b.mimic_master = master;
      b.mimic_multiplier = m.multiplier;
      b.mimic_offset = m.offset;
    }
  }

  void check_locked_value(const urdf::Joint& j, double value) const {
    if (j.type != urdf::Joint::CONTINUOUS && j.limits && (value < j.limits->lower || value > j.limits->upper)) {
      std::ostringstream s;
      s << "joint '" << j.name << "': locked at " << value << ", outside its <limit lower=" << j.limits->lower
        << " upper=" << j.limits->upper << ">: write a value within the limits under locked_joints in " << config_.path;
      fail(s.str());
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
    read_limits(j, b);
    tree_.bodies.push_back(b);
    const int idx = static_cast<int>(tree_.bodies.size()) - 1;
    if (j.mimic) pending_mimics_.emplace_back(idx, &j);
    Pose link_in_body;
    link_in_body.R = Ra.transpose();
    visit(child, idx, link_in_body);
  }

  // Position, velocity and effort limits: the OCP bounds every moving joint's velocity and torque, and the
  // position of every joint that is not continuous.
  void read_limits(const urdf::Joint& j, Body& b) const {
    const std::string kind = b.continuous ? "continuous" : b.type == JointType::Prismatic ? "prismatic" : "revolute";
    const std::string lock = " (or lock the joint under locked_joints in robot.yaml)";
    if (j.mimic) {  // it has no coordinate: its master's limits bound it, its own <limit> (if any) is not used
      b.lower = -INFINITY;
      b.upper = b.velocity = b.effort = INFINITY;
      return;
    }
    if (!j.limits) {
      fail("joint '" + j.name + "': a moving " + kind + " joint needs <limit" +
           (b.continuous ? "" : " lower=\"...\" upper=\"...\"") +
           " effort=\"...\" velocity=\"...\"/>: the OCP bounds its torque and velocity" + lock);
    }
    b.lower = j.limits->lower;
    b.upper = j.limits->upper;
    b.velocity = j.limits->velocity;
    b.effort = j.limits->effort;
    if (b.continuous) {
      b.lower = -INFINITY;
      b.upper = INFINITY;
    } else if (!(b.lower <= b.upper)) {
      fail("joint '" + j.name + "': <limit lower> is above <limit upper>");
    }
    if (!(b.velocity > 0.0) || !(b.effort > 0.0) || !std::isfinite(b.velocity) || !std::isfinite(b.effort)) {
      std::ostringstream s;
      s << "joint '" << j.name << "': <limit velocity=" << b.velocity << " effort=" << b.effort
        << "> must be positive and finite: the OCP bounds the velocity and torque of every moving joint" << lock;
      fail(s.str());
    }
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
    const urdf::LinkConstSharedPtr base = select_chain(root);
    visit(*base, -1, Pose{});
    resolve_mimics();
    check_locked_joints_exist();
    if (tree_.bodies.empty()) fail("the robot has no moving joint below link '" + base->name + "'");
  }

  // robot.yaml's base_link (default: the root) and, with tip_link, the joints on the way between them.
  urdf::LinkConstSharedPtr select_chain(const urdf::LinkConstSharedPtr& root) {
    urdf::LinkConstSharedPtr base = root;
    if (!config_.base_link.empty()) {
      base = model_->getLink(config_.base_link);
      if (!base) fail_config("key 'base_link': '" + config_.base_link + "' is not a link of " + file_);
    }
    tree_.base_link = base->name;
    tree_.base_is_root = base == root;
    if (!tree_.base_is_root) {
      tree_.notes.push_back("Base: link '" + base->name + "' (robot.yaml base_link) is the fixed world frame; the links "
                            "not below it (URDF root '" + root->name + "') are not part of the model.");
    }
    if (config_.tip_link.empty()) return base;
    urdf::LinkConstSharedPtr at = model_->getLink(config_.tip_link);
    if (!at) fail_config("key 'tip_link': '" + config_.tip_link + "' is not a link of " + file_);
    if (at == base) fail_config("key 'tip_link': '" + config_.tip_link + "' is the base_link itself: name a link below it");
    for (; at && at != base; at = at->getParent()) {
      if (!at->parent_joint) break;
      chain_joints_.insert(at->parent_joint->name);
    }
    if (at != base) {
      fail_config("key 'tip_link': link '" + config_.tip_link + "' is not below base_link '" + base->name + "' in " + file_ +
                  ": name a link of the subtree of '" + base->name + "', or another base_link");
    }
    tree_.notes.push_back("Chain: from '" + base->name + "' to '" + config_.tip_link +
                          "' (robot.yaml tip_link); a moving joint off it is locked or refused.");
    return base;
  }

  // Every locked joint of robot.yaml was met below the base, as a moving joint.
  void check_locked_joints_exist() const {
    for (const auto& [name, value] : config_.locked_joints) {
      if (used_locks_.count(name)) continue;
      const urdf::JointConstSharedPtr j = model_->getJoint(name);
      if (!j) fail_config("key 'locked_joints." + name + "': " + file_ + " has no joint '" + name + "': remove it or fix the name");
      if (j->type == urdf::Joint::FIXED) fail_config("key 'locked_joints." + name + "': joint '" + name + "' is fixed already: remove it");
      fail_config("key 'locked_joints." + name + "': joint '" + name + "' is not below base_link '" + tree_.base_link +
                  "': remove it");
    }
    for (const auto& name : used_locks_) {
      const auto it = config_.locked_joints.find(name);
      if (it == config_.locked_joints.end()) continue;  // a mimic: noted by mimic_value
      std::ostringstream s;
      s << "Locked: joint '" << name << "' held at " << it->second << " (robot.yaml locked_joints); its child links ride on its parent body.";
      tree_.notes.push_back(s.str());
    }
  }

  [[noreturn]] void fail_config(const std::string& what) const { throw Error(config_.path + ": " + what); }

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
  const RobotConfig& config_;
  KinematicTree& tree_;
  urdf::ModelInterfaceSharedPtr model_;
  std::set<std::string> visited_;
  std::set<std::string> chain_joints_;  // with a tip_link: the joints from base_link to it
  std::set<std::string> used_locks_;    // the locked joints met below the base
  std::vector<std::pair<int, const urdf::Joint*>> pending_mimics_;  // moving mimics: body, joint
};

}  // namespace

namespace {

// The armature of every coordinate: one value for all, one per joint in order, or one per joint by name
// (a mimic joint has no coordinate and no armature: its rotor is its master's).
void assign_armature(KinematicTree& tree, const RobotConfig& config) {
  const std::vector<int> coords = tree.coordinate_bodies();
  const size_t n = coords.size();
  if (!config.armature_by_joint.empty()) {
    std::set<std::string> moving;
    for (int c : coords) {
      Body& b = tree.bodies[static_cast<size_t>(c)];
      const auto it = config.armature_by_joint.find(b.joint_name);
      if (it == config.armature_by_joint.end()) {
        throw Error(config.path + ": key 'armature': no value for the moving joint '" + b.joint_name +
                    "': give every moving joint one (0 for none)");
      }
      b.armature = it->second;
      moving.insert(b.joint_name);
    }
    for (const auto& [joint, value] : config.armature_by_joint) {
      if (!moving.count(joint)) {
        throw Error(config.path + ": key 'armature." + joint + "': not a moving joint of the model (a mimic joint has " +
                    "no armature of its own): remove it");
      }
    }
    return;
  }
  if (config.armature.size() != 1 && config.armature.size() != n) {
    throw Error(config.path + ": key 'armature' has " + std::to_string(config.armature.size()) +
                " values but the robot has " + std::to_string(n) + " moving joints" +
                (tree.has_mimic() ? " (mimic joints not counted)" : ""));
  }
  for (size_t i = 0; i < n; ++i) {
    tree.bodies[static_cast<size_t>(coords[i])].armature = config.armature.size() == 1 ? config.armature[0] : config.armature[i];
  }
}

// What build_tree and build_tree_from_xml share after the URDF was read: armature, EE frame, M's check.
KinematicTree finish_tree(KinematicTree tree, const std::string& urdf_name, const RobotConfig& config) {
  assign_armature(tree, config);
  for (size_t i = 0; i < tree.frames.size(); ++i) {
    if (tree.frames[i].name == config.ee_frame) tree.ee_frame = static_cast<int>(i);
  }
  if (tree.ee_frame < 0) {
    std::string names;
    for (const auto& f : tree.frames) names += (names.empty() ? "" : ", ") + f.name;
    throw Error(config.path + ": key 'ee_frame': frame '" + config.ee_frame + "' is not a link of " + urdf_name +
                (tree.base_is_root ? "" : " below base_link '" + tree.base_link + "'") + " (links: " + names + ")");
  }
  check_mass_matrix(tree, urdf_name);
  return tree;
}

}  // namespace

KinematicTree build_tree(const std::string& urdf_path, const RobotConfig& config) {
  KinematicTree tree;
  tree.gravity = config.gravity;
  TreeBuilder builder(urdf_path, config, tree);
  builder.run();
  return finish_tree(std::move(tree), urdf_path, config);
}

KinematicTree build_tree_from_xml(const std::string& xml, const std::string& name, const RobotConfig& config) {
  KinematicTree tree;
  tree.gravity = config.gravity;
  TreeBuilder builder(name, config, tree);
  builder.run_xml(xml);
  return finish_tree(std::move(tree), name, config);
}

}  // namespace codegen
