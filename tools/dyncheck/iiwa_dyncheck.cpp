// iiwa-dyncheck FILE.json: evaluates every quantity of a Pinocchio reference file with the
// generated iiwa14 dynamics and prints, per quantity, the maximum absolute and relative error
// (relative to max(1, |reference|)) over all samples. Exit 0 iff every error is <= 1e-9;
// 1 if some error is larger; 2 if the file is unreadable, malformed or for another model.
#include <shell/options.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iiwa14/dynamics.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace {

using iiwa14::kNv;
using nlohmann::json;

struct BadFile {
  std::string what;
};

const json& field(const json& obj, const std::string& key, const std::string& where) {
  if (!obj.is_object()) throw BadFile{where + " is not a JSON object"};
  const auto it = obj.find(key);
  if (it == obj.end()) throw BadFile{where + ": missing key '" + key + "'"};
  return *it;
}

double number(const json& x, const std::string& where) {
  if (!x.is_number()) throw BadFile{where + " is not a number"};
  const double d = x.get<double>();
  if (!std::isfinite(d)) throw BadFile{where + " is not finite"};
  return d;
}

// A rows x cols matrix (array of rows) or, with cols == 0, a vector of `rows` numbers.
Eigen::MatrixXd matrix(const json& x, int rows, int cols, const std::string& where) {
  if (!x.is_array() || static_cast<int>(x.size()) != rows) {
    throw BadFile{where + " must be an array of " + std::to_string(rows) + (cols ? " rows" : " numbers")};
  }
  Eigen::MatrixXd m(rows, cols ? cols : 1);
  for (int r = 0; r < rows; ++r) {
    const json& row = x[static_cast<size_t>(r)];
    if (cols == 0) {
      m(r, 0) = number(row, where + "[" + std::to_string(r) + "]");
      continue;
    }
    if (!row.is_array() || static_cast<int>(row.size()) != cols) {
      throw BadFile{where + "[" + std::to_string(r) + "] must be an array of " + std::to_string(cols) + " numbers"};
    }
    for (int c = 0; c < cols; ++c) m(r, c) = number(row[static_cast<size_t>(c)], where + "[" + std::to_string(r) + "][" + std::to_string(c) + "]");
  }
  return m;
}

struct Deviation {
  double abs = 0.0, rel = 0.0;
  int samples = 0;
  void add(const Eigen::MatrixXd& ours, const Eigen::MatrixXd& ref) {
    for (Eigen::Index i = 0; i < ref.size(); ++i) {
      const double e = std::fabs(ours.data()[i] - ref.data()[i]);
      abs = std::max(abs, std::isfinite(e) ? e : INFINITY);
      rel = std::max(rel, std::isfinite(e) ? e / std::max(1.0, std::fabs(ref.data()[i])) : INFINITY);
    }
    ++samples;
  }
};

void check_header(const json& h) {
  const json& nq = field(h, "nq", "header");
  if (!nq.is_number_integer() || nq.get<int>() != iiwa14::kNq) throw BadFile{"header.nq does not match the model (7)"};
  const json& names = field(h, "joint_names", "header");
  if (!names.is_array() || static_cast<int>(names.size()) != kNv) throw BadFile{"header.joint_names must list 7 joints"};
  for (int i = 0; i < kNv; ++i) {
    if (!names[static_cast<size_t>(i)].is_string() || names[static_cast<size_t>(i)].get<std::string>() != iiwa14::kJointNames[static_cast<size_t>(i)]) {
      throw BadFile{"header.joint_names[" + std::to_string(i) + "] does not match the model's joint '" +
                    std::string(iiwa14::kJointNames[static_cast<size_t>(i)]) + "'"};
    }
  }
  if (const auto it = h.find("armature"); it != h.end()) {
    const Eigen::MatrixXd a = matrix(*it, kNv, 0, "header.armature");
    for (int i = 0; i < kNv; ++i)
      if (std::fabs(a(i) - iiwa14::kArmature[static_cast<size_t>(i)]) > 1e-15) throw BadFile{"header.armature differs from the model's"};
  }
  if (const auto it = h.find("gravity"); it != h.end()) {
    const Eigen::MatrixXd g = matrix(*it, 3, 0, "header.gravity");
    for (int i = 0; i < 3; ++i)
      if (std::fabs(g(i) - iiwa14::kGravity[static_cast<size_t>(i)]) > 1e-15) throw BadFile{"header.gravity differs from the model's"};
  }
  if (const auto it = h.find("ee_frame"); it != h.end()) {
    if (!it->is_string() || it->get<std::string>() != iiwa14::kEeFrameName) throw BadFile{"header.ee_frame is not the model's end-effector frame"};
  }
}

// Every quantity of one sample x (at: its place in the file) against the generated dynamics.
void check_sample(const json& x, const std::string& at, std::map<std::string, Deviation>& errors) {
  const auto vec = [&](const char* key) { return matrix(field(x, key, at), kNv, 0, at + "." + key); };
  const auto mat = [&](const char* key, int r, int c) { return matrix(field(x, key, at), r, c, at + "." + key); };
  const iiwa14::VectorQ q = vec("q"), v = vec("v"), tau = vec("tau"), a = vec("a");

  iiwa14::Placement oMee;
  iiwa14::ee_placement(q, oMee);
  errors["ee_position"].add(oMee.translation, matrix(field(x, "ee_position", at), 3, 0, at + ".ee_position"));
  errors["ee_rotation"].add(oMee.rotation, mat("ee_rotation", 3, 3));
  iiwa14::Matrix6Q J;
  iiwa14::ee_jacobian(q, oMee, J);
  errors["ee_jacobian_local_world_aligned"].add(J, mat("ee_jacobian_local_world_aligned", 6, kNv));

  iiwa14::MatrixQ M, Minv, d1, d2;
  iiwa14::VectorQ out;
  iiwa14::crba(q, M);
  errors["M"].add(M, mat("M", kNv, kNv));
  iiwa14::minv(q, Minv);
  errors["Minv"].add(Minv, mat("Minv", kNv, kNv));
  iiwa14::nle(q, v, out);
  errors["nle"].add(out, vec("nle"));
  iiwa14::gravity(q, out);
  errors["gravity"].add(out, vec("gravity"));
  iiwa14::rnea(q, v, a, out);
  errors["rnea"].add(out, vec("rnea"));
  iiwa14::aba(q, v, tau, out);
  errors["aba"].add(out, vec("aba"));
  iiwa14::rnea_derivatives(q, v, a, d1, d2);
  errors["drnea_dq"].add(d1, mat("drnea_dq", kNv, kNv));
  errors["drnea_dv"].add(d2, mat("drnea_dv", kNv, kNv));
  iiwa14::aba_derivatives(q, v, tau, out, d1, d2, Minv);
  errors["daba_dq"].add(d1, mat("daba_dq", kNv, kNv));
  errors["daba_dv"].add(d2, mat("daba_dv", kNv, kNv));
  errors["aba_derivatives.ddq"].add(out, vec("aba"));
  errors["aba_derivatives.Minv"].add(Minv, mat("Minv", kNv, kNv));
  iiwa14::gravity_derivatives(q, out, d1);
  errors["gravity_derivatives.g"].add(out, vec("gravity"));
  iiwa14::NodeData node;
  iiwa14::node_derivatives(q, v, tau, node);
  errors["node_derivatives.ddq"].add(node.ddq, vec("aba"));
  errors["node_derivatives.daba_dq"].add(node.dddq_dq, mat("daba_dq", kNv, kNv));
  errors["node_derivatives.daba_dv"].add(node.dddq_dv, mat("daba_dv", kNv, kNv));
  errors["node_derivatives.Minv"].add(node.Minv, mat("Minv", kNv, kNv));
  errors["node_derivatives.gravity"].add(node.g, vec("gravity"));
  errors["node_derivatives.ee_position"].add(node.ee.translation, matrix(field(x, "ee_position", at), 3, 0, at + ".ee_position"));
  errors["node_derivatives.ee_rotation"].add(node.ee.rotation, mat("ee_rotation", 3, 3));
  errors["node_derivatives.ee_jacobian"].add(node.ee_jacobian, mat("ee_jacobian_local_world_aligned", 6, kNv));
}

json read_document(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw BadFile{"cannot open the file"};
  try {
    return json::parse(in);
  } catch (const json::parse_error& e) {
    throw BadFile{std::string("malformed JSON: ") + e.what()};
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"iiwa-dyncheck: compare the generated iiwa14 dynamics with a reference file (Pinocchio format)"};
  std::string path;
  double tol = 1e-9;
  app.add_option("file", path, "reference JSON file (e.g. ../shared/reference/iiwa14_pinocchio_public.json)")->required();
  app.add_option("--tolerance", tol, "largest accepted absolute or relative error")->check(CLI::PositiveNumber);
  if (const auto rc = shell::parse_command_line(app, argc, argv)) return shell::code(*rc);

  std::map<std::string, Deviation> errors;
  const std::vector<std::string> order = {"ee_position", "ee_rotation", "ee_jacobian_local_world_aligned", "M", "Minv",
                                          "nle", "gravity", "rnea", "aba", "drnea_dq", "drnea_dv", "daba_dq", "daba_dv",
                                          "aba_derivatives.ddq", "aba_derivatives.Minv", "gravity_derivatives.g",
                                          "node_derivatives.ddq", "node_derivatives.daba_dq", "node_derivatives.daba_dv",
                                          "node_derivatives.Minv", "node_derivatives.gravity", "node_derivatives.ee_position",
                                          "node_derivatives.ee_rotation", "node_derivatives.ee_jacobian"};
  try {
    const json doc = read_document(path);
    check_header(field(doc, "header", "the file"));
    const json& samples = field(doc, "samples", "the file");
    if (!samples.is_array() || samples.empty()) throw BadFile{"'samples' must be a non-empty array"};
    for (size_t s = 0; s < samples.size(); ++s) {
      check_sample(samples[s], "samples[" + std::to_string(s) + "]", errors);
    }
  } catch (const BadFile& e) {
    std::fprintf(stderr, "iiwa-dyncheck: %s: %s\n", path.c_str(), e.what.c_str());
    return shell::code(shell::ExitCode::BadUsage);
  }

  bool ok = true;
  std::printf("%-34s %8s %12s %12s  %s\n", "quantity", "samples", "max_abs", "max_rel", "verdict");
  for (const auto& name : order) {
    const Deviation& e = errors[name];
    const bool pass = e.abs <= tol && e.rel <= tol;
    ok = ok && pass;
    std::printf("%-34s %8d %12.3e %12.3e  %s\n", name.c_str(), e.samples, e.abs, e.rel, pass ? "ok" : "FAIL");
  }
  std::printf("%s: every error %s %.1e\n", ok ? "PASS" : "FAIL", ok ? "<=" : "must be <=", tol);
  return shell::code(ok ? shell::ExitCode::Ok : shell::ExitCode::Failed);
}
