// pinocchio-mimic-reference: a Pinocchio 3.7 reference file (the format of shared/reference/*_pinocchio_public.json,
// read by robot-dyncheck) for a URDF whose <mimic> joints follow a moving joint, loaded as Pinocchio's reduced
// model (pinocchio::urdf::buildModel(urdf, model, false, mimic = true): nq = nv = the joints that are no mimic).
//
//   pinocchio-mimic-reference --urdf FILE --ee-frame NAME [--armature X] [--samples N] [--seed S]
//                             [--label TEXT] --out FILE.json
//
// What Pinocchio 3.7 computes on the mimic model itself: frame placement and Jacobian, crba (M), rnea, nle,
// computeGeneralizedGravity. What it does not support with mimic joints (each asserts
// model.check(MimicChecker()): aba.hxx, rnea-derivatives.hxx, aba-derivatives.hxx), and how this file
// obtains it instead:
//   aba, Minv      : M^-1 (tau - nle) and M^-1 from Pinocchio's mimic-model M and nle (Eigen LDLT, dense);
//   drnea_dq/dv    : G^T computeRNEADerivatives(full model, G q + offset, G v, G a) G, the full model being
//                    the same URDF with mimic = false and G = d q_full / d q from the URDF's <mimic>s;
//   daba_dq/dv     : -Minv drnea_dq/dv (q, v, aba).
// Pinocchio 3.7's URDF parser builds a mimic joint whose axis is not +x, +y or +z with the default axis +x
// (JointModelMimic(TypeUnaligned()): stack-of-tasks/pinocchio#2761, fixed after 3.7 by #2763). The Panda's
// panda_finger_joint2 has axis 0 -1 0. The mimic model is therefore read from the same URDF with each such
// mimic written the equivalent way Pinocchio 3.7 parses correctly: axis -e -> +e, multiplier and offset
// negated (the same motion); any other unaligned mimic axis is refused. header.pinocchio_workaround
// lists what was rewritten.
// self_checks: Pinocchio's mimic model against the projected full model (M, rnea, Jacobian), aba(rnea(a))
// = a, and the derivatives against 4th-order central differences of Pinocchio's mimic-model rnea / aba.
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/parsers/urdf.hpp>
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Cholesky>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>
#include <string>

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using json = nlohmann::json;
namespace pin = pinocchio;

struct Options {
  std::string urdf, ee_frame, label, out;
  double armature = 0.0;
  int samples = 20;
  unsigned seed = 1;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) throw std::runtime_error("option " + a + " needs a value");
    const std::string v = argv[++i];
    if (a == "--urdf") o.urdf = v;
    else if (a == "--ee-frame") o.ee_frame = v;
    else if (a == "--armature") o.armature = std::stod(v);
    else if (a == "--samples") o.samples = std::stoi(v);
    else if (a == "--seed") o.seed = static_cast<unsigned>(std::stoul(v));
    else if (a == "--label") o.label = v;
    else if (a == "--out") o.out = v;
    else throw std::runtime_error("unknown option " + a);
  }
  if (o.urdf.empty() || o.ee_frame.empty() || o.out.empty()) throw std::runtime_error("--urdf, --ee-frame and --out are required");
  if (o.samples < 1) throw std::runtime_error("--samples must be positive");
  return o;
}

// The two models and the map between them: full joint k moves with q_full[k] = scale[k] q[coord[k]] + offset[k].
struct Models {
  pin::Model mimic, full;
  std::vector<std::string> rewritten;  // the mimic joints written with the opposite axis for Pinocchio
  std::vector<int> coord;
  std::vector<double> scale, offset;
  MatrixXd G;
};

// The URDF text with every mimic joint on a negative unit axis written on the positive one.
std::string aligned_mimics(const std::string& path, std::vector<std::string>& rewritten) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS) throw std::runtime_error("cannot read " + path);
  tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  for (auto* j = robot ? robot->FirstChildElement("joint") : nullptr; j; j = j->NextSiblingElement("joint")) {
    tinyxml2::XMLElement* mimic = j->FirstChildElement("mimic");
    tinyxml2::XMLElement* axis = j->FirstChildElement("axis");
    if (!mimic) continue;
    double x = 1, y = 0, z = 0;
    if (axis && std::sscanf(axis->Attribute("xyz"), "%lf %lf %lf", &x, &y, &z) != 3) throw std::runtime_error("bad <axis>");
    const Eigen::Vector3d a = Eigen::Vector3d(x, y, z).normalized();
    if (a.cwiseAbs().maxCoeff() != 1.0) throw std::runtime_error(std::string("mimic joint ") + j->Attribute("name") + ": unaligned axis (Pinocchio 3.7 drops it)");
    if (a.sum() > 0) continue;
    axis->SetAttribute("xyz", (std::to_string(-a.x()) + " " + std::to_string(-a.y()) + " " + std::to_string(-a.z())).c_str());
    mimic->SetAttribute("multiplier", -mimic->DoubleAttribute("multiplier", 1.0));
    mimic->SetAttribute("offset", -mimic->DoubleAttribute("offset", 0.0));
    rewritten.push_back(j->Attribute("name"));
  }
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

Models load(const Options& o) {
  Models m;
  pin::urdf::buildModelFromXML(aligned_mimics(o.urdf, m.rewritten), m.mimic, false, true);
  pin::urdf::buildModel(o.urdf, m.full, false, false);
  if (m.mimic.nq != m.mimic.nv || m.full.nq != m.full.nv) throw std::runtime_error("only joints with nq = nv (no continuous joints)");
  const urdf::ModelInterfaceSharedPtr u = urdf::parseURDFFile(o.urdf);
  if (!u) throw std::runtime_error("urdfdom cannot read " + o.urdf);
  m.G = MatrixXd::Zero(m.full.nv, m.mimic.nv);
  for (pin::JointIndex j = 1; j < m.full.joints.size(); ++j) {
    const std::string& name = m.full.names[j];
    const urdf::JointConstSharedPtr uj = u->getJoint(name);
    const bool mimic = uj && uj->mimic;
    const std::string master = mimic ? uj->mimic->joint_name : name;
    if (!m.mimic.existJointName(master)) throw std::runtime_error("joint " + master + " is not in the mimic model");
    const int c = m.mimic.idx_vs[m.mimic.getJointId(master)];
    m.coord.push_back(c);
    m.scale.push_back(mimic ? uj->mimic->multiplier : 1.0);
    m.offset.push_back(mimic ? uj->mimic->offset : 0.0);
    m.G(m.full.idx_vs[j], c) = m.scale.back();
  }
  m.mimic.armature.setConstant(o.armature);
  m.full.armature = m.G * VectorXd::Constant(m.mimic.nv, o.armature);  // a mimic joint: none of its own
  for (int k = 0; k < m.full.nv; ++k)
    if (m.scale[static_cast<size_t>(k)] != 1.0 || m.offset[static_cast<size_t>(k)] != 0.0) m.full.armature[k] = 0.0;
  return m;
}

VectorXd full_q(const Models& m, const VectorXd& q) {
  VectorXd x(m.full.nq);
  for (int k = 0; k < m.full.nq; ++k) {
    const auto i = static_cast<size_t>(k);
    x[k] = m.scale[i] * q[m.coord[i]] + m.offset[i];
  }
  return x;
}

// What robot-dyncheck reads for one sample.
struct Sample {
  VectorXd q, v, tau, a, nle, g, rnea, aba;
  MatrixXd M, Minv, J, drnea_dq, drnea_dv, daba_dq, daba_dv;
  pin::SE3 ee;
};

MatrixXd symmetric(MatrixXd M) {
  M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
  return M;
}

VectorXd rnea_m(const Models& m, pin::Data& d, const VectorXd& q, const VectorXd& v, const VectorXd& a) {
  return pin::rnea(m.mimic, d, q, v, a);
}

VectorXd aba_m(const Models& m, pin::Data& d, const VectorXd& q, const VectorXd& v, const VectorXd& tau) {
  const MatrixXd M = symmetric(pin::crba(m.mimic, d, q, pin::Convention::WORLD));
  const VectorXd n = pin::nonLinearEffects(m.mimic, d, q, v);
  return M.ldlt().solve(tau - n);
}

void evaluate(const Models& m, const Options& o, Sample& s) {
  pin::Data d(m.mimic), df(m.full);
  const pin::FrameIndex f = m.mimic.getFrameId(o.ee_frame);
  pin::forwardKinematics(m.mimic, d, s.q);
  pin::updateFramePlacement(m.mimic, d, f);
  s.ee = d.oMf[f];
  s.J = MatrixXd::Zero(6, m.mimic.nv);
  pin::computeFrameJacobian(m.mimic, d, s.q, f, pin::LOCAL_WORLD_ALIGNED, s.J);
  s.M = symmetric(pin::crba(m.mimic, d, s.q, pin::Convention::WORLD));
  s.Minv = s.M.ldlt().solve(MatrixXd::Identity(m.mimic.nv, m.mimic.nv));
  s.nle = pin::nonLinearEffects(m.mimic, d, s.q, s.v);
  s.g = pin::computeGeneralizedGravity(m.mimic, d, s.q);
  s.rnea = rnea_m(m, d, s.q, s.v, s.a);
  s.aba = s.M.ldlt().solve(s.tau - s.nle);
  const auto drnea = [&](const VectorXd& a, MatrixXd& dq, MatrixXd& dv) {
    MatrixXd Dq = MatrixXd::Zero(m.full.nv, m.full.nv), Dv = Dq, Da = Dq;
    pin::computeRNEADerivatives(m.full, df, full_q(m, s.q), m.G * s.v, m.G * a, Dq, Dv, Da);
    dq = m.G.transpose() * Dq * m.G;
    dv = m.G.transpose() * Dv * m.G;
  };
  drnea(s.a, s.drnea_dq, s.drnea_dv);
  MatrixXd Dq, Dv;
  drnea(s.aba, Dq, Dv);
  s.daba_dq = -s.Minv * Dq;
  s.daba_dv = -s.Minv * Dv;
}

json rows(const MatrixXd& M) {
  json r = json::array();
  for (int i = 0; i < M.rows(); ++i) {
    json row = json::array();
    for (int j = 0; j < M.cols(); ++j) row.push_back(M(i, j));
    r.push_back(row);
  }
  return r;
}

json vec(const VectorXd& v) {
  json r = json::array();
  for (int i = 0; i < v.size(); ++i) r.push_back(v[i]);
  return r;
}

// 4th-order central differences of f (vector -> vector) at x: column j = d f / d x_j.
template <class F>
MatrixXd fd4(F f, const VectorXd& x, double h) {
  const int n = static_cast<int>(x.size());
  MatrixXd D(f(x).size(), n);
  for (int j = 0; j < n; ++j) {
    VectorXd e = VectorXd::Zero(n);
    e[j] = h;
    D.col(j) = (-f(x + 2 * e) + 8 * f(x + e) - 8 * f(x - e) + f(x - 2 * e)) / (12 * h);
  }
  return D;
}

double max_rel(const MatrixXd& a, const MatrixXd& b) {
  return ((a - b).array().abs() / b.array().abs().max(1.0)).maxCoeff();
}

// Pinocchio's mimic model against the projected full model, and the derivatives against differences.
void self_checks(const Models& m, const std::string& ee_frame, const Sample& s, std::map<std::string, double>& c) {
  pin::Data d(m.mimic), df(m.full);
  const auto keep = [&](const std::string& k, double e) { c[k] = std::max(c[k], e); };
  const VectorXd qf = full_q(m, s.q);
  const MatrixXd Mf = symmetric(pin::crba(m.full, df, qf, pin::Convention::WORLD));
  keep("max_abs_M_minus_Gt_Mfull_G", (s.M - m.G.transpose() * Mf * m.G).cwiseAbs().maxCoeff());
  keep("max_abs_rnea_minus_Gt_rnea_full", (s.rnea - m.G.transpose() * pin::rnea(m.full, df, qf, m.G * s.v, m.G * s.a)).cwiseAbs().maxCoeff());
  MatrixXd Jf = MatrixXd::Zero(6, m.full.nv);
  pin::computeFrameJacobian(m.full, df, qf, m.full.getFrameId(ee_frame), pin::LOCAL_WORLD_ALIGNED, Jf);
  keep("max_abs_J_minus_Jfull_G", (s.J - Jf * m.G).cwiseAbs().maxCoeff());
  keep("max_abs_aba_of_rnea_minus_a", (aba_m(m, d, s.q, s.v, s.rnea) - s.a).cwiseAbs().maxCoeff());
  keep("max_abs_M_Minv_minus_I", (s.M * s.Minv - MatrixXd::Identity(m.mimic.nv, m.mimic.nv)).cwiseAbs().maxCoeff());
  const double h = 1e-4;
  keep("max_rel_drnea_dq_minus_central_FD4_h1e-4", max_rel(s.drnea_dq, fd4([&](const VectorXd& x) { return rnea_m(m, d, x, s.v, s.a); }, s.q, h)));
  keep("max_rel_drnea_dv_minus_central_FD4_h1e-4", max_rel(s.drnea_dv, fd4([&](const VectorXd& x) { return rnea_m(m, d, s.q, x, s.a); }, s.v, h)));
  keep("max_rel_daba_dq_minus_central_FD4_h1e-4", max_rel(s.daba_dq, fd4([&](const VectorXd& x) { return aba_m(m, d, x, s.v, s.tau); }, s.q, h)));
  keep("max_rel_daba_dv_minus_central_FD4_h1e-4", max_rel(s.daba_dv, fd4([&](const VectorXd& x) { return aba_m(m, d, s.q, x, s.tau); }, s.v, h)));
}

json sample_json(const Sample& s) {
  return {{"q", vec(s.q)}, {"v", vec(s.v)}, {"tau", vec(s.tau)}, {"a", vec(s.a)},
          {"ee_position", vec(s.ee.translation())}, {"ee_rotation", rows(s.ee.rotation())},
          {"ee_jacobian_local_world_aligned", rows(s.J)}, {"M", rows(s.M)}, {"Minv", rows(s.Minv)},
          {"nle", vec(s.nle)}, {"gravity", vec(s.g)}, {"rnea", vec(s.rnea)}, {"aba", vec(s.aba)},
          {"drnea_dq", rows(s.drnea_dq)}, {"drnea_dv", rows(s.drnea_dv)}, {"daba_dq", rows(s.daba_dq)},
          {"daba_dv", rows(s.daba_dv)}};
}

json header(const Models& m, const Options& o, int argc, char** argv) {
  json names = json::array(), mimics = json::array();
  for (pin::JointIndex j = 1; j < m.mimic.joints.size(); ++j)
    if (m.mimic.joints[j].nv() > 0) names.push_back(m.mimic.names[j]);
  for (int k = 0; k < m.full.nv; ++k) {
    const auto i = static_cast<size_t>(k);
    if (m.scale[i] == 1.0 && m.offset[i] == 0.0 && names[static_cast<size_t>(m.coord[i])] == m.full.names[i + 1]) continue;
    mimics.push_back({{"joint", m.full.names[i + 1]}, {"master", names[static_cast<size_t>(m.coord[i])]},
                      {"multiplier", m.scale[i]}, {"offset", m.offset[i]}});
  }
  std::string command;
  for (int i = 0; i < argc; ++i) command += (i ? " " : "") + std::string(argv[i]);
  return {{"robot", o.label.empty() ? o.urdf : o.label}, {"urdf", o.urdf},
          {"generator", "Pinocchio " PINOCCHIO_VERSION " (C++, double precision): pinocchio::urdf::buildModel(urdf, model, false, mimic = true)"},
          {"command", command},
          {"nq", m.mimic.nq}, {"nv", m.mimic.nv}, {"joint_names", names}, {"mimic_joints", mimics},
          {"ee_frame", o.ee_frame}, {"armature", vec(m.mimic.armature)}, {"gravity", vec(m.mimic.gravity.linear())},
          {"matrix_layout", "every matrix is a JSON array of rows (row-major): X[i][j] is row i, column j"},
          {"from_pinocchio_mimic_model", "ee_position, ee_rotation, ee_jacobian_local_world_aligned (LOCAL_WORLD_ALIGNED), M (crba), nle, gravity, rnea"},
          {"not_supported_by_pinocchio_with_mimic",
           "aba, computeMinverse, computeRNEADerivatives, computeABADerivatives assert model.check(MimicChecker()) in Pinocchio 3.7; "
           "here aba = M^-1 (tau - nle) and Minv = M^-1 from Pinocchio's mimic-model M and nle (Eigen LDLT); "
           "drnea_dq/dv = G^T computeRNEADerivatives(full model: the URDF with mimic = false; q_full = G q + offset, G v, G a) G; "
           "daba_dq/dv = -Minv drnea_dq/dv(q, v, aba); checked against 4th-order differences of the mimic model (self_checks)"},
          {"pinocchio_workaround", {{"joints", m.rewritten},
                                    {"what", "Pinocchio 3.7's URDF parser gives a mimic joint whose axis is not +x/+y/+z the axis +x "
                                             "(stack-of-tasks/pinocchio#2761, fixed after 3.7 by #2763): the mimic model was read from the "
                                             "URDF with these joints' axis -e written +e and multiplier, offset negated (the same motion); "
                                             "the full model (mimic = false) from the URDF as it is"}}},
          {"sampling", "std::mt19937_64 seed " + std::to_string(o.seed) + ", std::uniform_real_distribution<double>(0,1) mapped affinely, per sample q, v, tau, a (nv each): "
                       "q in [lowerPositionLimit, upperPositionLimit], v in [-2,2], tau in [-50,50], a in [-5,5]"}};
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options o = parse(argc, argv);
    const Models m = load(o);
    if (!m.mimic.existFrame(o.ee_frame)) throw std::runtime_error("no frame " + o.ee_frame);
    std::mt19937_64 rng(o.seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const auto draw = [&](int n, const VectorXd& lo, const VectorXd& hi) {
      VectorXd x(n);
      for (int i = 0; i < n; ++i) x[i] = lo[i] + (hi[i] - lo[i]) * u(rng);
      return x;
    };
    const int n = m.mimic.nv;
    json samples = json::array();
    std::map<std::string, double> checks;
    for (int k = 0; k < o.samples; ++k) {
      Sample s;
      s.q = draw(n, m.mimic.lowerPositionLimit, m.mimic.upperPositionLimit);
      s.v = draw(n, VectorXd::Constant(n, -2), VectorXd::Constant(n, 2));
      s.tau = draw(n, VectorXd::Constant(n, -50), VectorXd::Constant(n, 50));
      s.a = draw(n, VectorXd::Constant(n, -5), VectorXd::Constant(n, 5));
      evaluate(m, o, s);
      self_checks(m, o.ee_frame, s, checks);
      samples.push_back(sample_json(s));
    }
    json h = header(m, o, argc, argv);
    h["self_checks"] = checks;
    std::ofstream out(o.out);
    out << json{{"header", h}, {"samples", samples}}.dump(1) << "\n";
    for (const auto& [k, v] : checks) std::printf("%-45s %.3e\n", k.c_str(), v);
    return out ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pinocchio-mimic-reference: %s\n", e.what());
    return 2;
  }
}
