// Parser of the reference problem files. Every check throws a FormatError carrying the key path; the
// public functions translate it (and nlohmann's own exceptions) into ProblemFile::error.
#include "solver/problem_json.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

namespace solver {

namespace {

using nlohmann::json;

struct FormatError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

[[noreturn]] void fail(const std::string& key, const std::string& what) {
  throw FormatError("key '" + key + "': " + what);
}

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

const json& member(const json& obj, const std::string& path, const char* key) {
  const auto it = obj.find(key);
  if (it == obj.end()) fail(join(path, key), "missing");
  return *it;
}

void check_object(const json& j, const std::string& path) {
  if (!j.is_object()) fail(path, "expected an object");
}

// Rejects keys the format does not define (typos would otherwise be silently ignored).
void check_keys(const json& obj, const std::string& path, std::initializer_list<const char*> allowed) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool ok = false;
    for (const char* a : allowed) ok = ok || it.key() == a;
    if (!ok) fail(join(path, it.key()), "unknown key");
  }
}

double number(const json& j, const std::string& path) {
  if (!j.is_number()) fail(path, "expected a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(path, "not finite");
  return v;
}

double nonneg(const json& j, const std::string& path) {
  const double v = number(j, path);
  if (v < 0.0) fail(path, "must be >= 0");
  return v;
}

int integer(const json& j, const std::string& path) {
  if (!j.is_number_integer()) fail(path, "expected an integer");
  const auto v = j.get<long long>();
  if (v < -1000000000LL || v > 1000000000LL) fail(path, "out of range");
  return static_cast<int>(v);
}

template <int n>
Eigen::Matrix<double, n, 1> vec(const json& j, const std::string& path) {
  if (!j.is_array()) fail(path, "expected an array of " + std::to_string(n) + " numbers");
  if (static_cast<int>(j.size()) != n)
    fail(path, "expected " + std::to_string(n) + " numbers, got " + std::to_string(j.size()));
  Eigen::Matrix<double, n, 1> v;
  for (int i = 0; i < n; ++i) v(i) = number(j[static_cast<std::size_t>(i)], path + "[" + std::to_string(i) + "]");
  return v;
}

// The object j[key] (nullptr if absent), checked to be an object with only the allowed keys; p is
// set to its key path.
const json* section(const json& j, const std::string& path, const char* key, std::initializer_list<const char*> allowed,
                    std::string& p) {
  const auto it = j.find(key);
  if (it == j.end()) return nullptr;
  p = join(path, key);
  check_object(*it, p);
  check_keys(*it, p, allowed);
  return &*it;
}

double weight(const json& term, const std::string& p) { return nonneg(member(term, p, "weight"), p + ".weight"); }

// lower[i] <= upper[i] for every i; p is the key path of both.
template <int n>
void check_bounds(const Eigen::Matrix<double, n, 1>& lower, const Eigen::Matrix<double, n, 1>& upper,
                  const std::string& p) {
  for (int i = 0; i < n; ++i)
    if (lower(i) > upper(i))
      fail(p + ".lower[" + std::to_string(i) + "]", "greater than upper[" + std::to_string(i) + "]");
}

// control_reg.reference: "gravity_q0", "gravity_q", "zero" or 7 numbers.
void parse_control_reference(const json& r, const std::string& p, NodeCosts& c) {
  if (!r.is_string()) {
    c.control_ref = ControlReference::Constant;
    c.control_ref_value = vec<kNu>(r, p);
    return;
  }
  const std::string s = r.get<std::string>();
  if (s == "gravity_q0") {
    c.control_ref = ControlReference::GravityQ0;
  } else if (s == "gravity_q") {
    c.control_ref = ControlReference::GravityQ;
  } else if (s == "zero") {
    c.control_ref = ControlReference::Constant;
    c.control_ref_value.setZero();
  } else {
    fail(p, "expected \"gravity_q0\", \"gravity_q\", \"zero\" or 7 numbers, got \"" + s + "\"");
  }
}

// Cost terms of the running or terminal node.
NodeCosts parse_costs(const json& j, const std::string& path, bool terminal, bool& has_target) {
  check_object(j, path);
  if (terminal && j.contains("control_reg")) fail(path + ".control_reg", "not allowed on the terminal node");
  check_keys(j, path, {"ee_position", "ee_velocity", "state_reg", "control_reg", "state_limits"});
  NodeCosts c;
  has_target = false;
  std::string p;
  if (const json* t = section(j, path, "ee_position", {"weight", "target"}, p)) {
    c.ee_position_weight = weight(*t, p);
    c.ee_position_target = vec<3>(member(*t, p, "target"), p + ".target");
    has_target = true;
  }
  if (const json* t = section(j, path, "ee_velocity", {"weight"}, p)) c.ee_velocity_weight = weight(*t, p);
  if (const json* t = section(j, path, "state_reg", {"weight", "q_ref", "v_ref", "q_weights", "v_weights"}, p)) {
    c.state_weight = weight(*t, p);
    c.state_ref.head<kNq>() = vec<kNq>(member(*t, p, "q_ref"), p + ".q_ref");
    c.state_ref.tail<kNv>() = vec<kNv>(member(*t, p, "v_ref"), p + ".v_ref");
    c.state_activation.head<kNq>() = vec<kNq>(member(*t, p, "q_weights"), p + ".q_weights");
    c.state_activation.tail<kNv>() = vec<kNv>(member(*t, p, "v_weights"), p + ".v_weights");
    if ((c.state_activation.array() < 0.0).any()) fail(p + ".q_weights/v_weights", "must be >= 0");
  }
  if (const json* t = section(j, path, "control_reg", {"weight", "reference"}, p)) {
    c.control_weight = weight(*t, p);
    parse_control_reference(member(*t, p, "reference"), p + ".reference", c);
  }
  if (const json* t = section(j, path, "state_limits", {"weight", "lower", "upper"}, p)) {
    c.limits_weight = weight(*t, p);
    c.limits_lower = vec<kNx>(member(*t, p, "lower"), p + ".lower");
    c.limits_upper = vec<kNx>(member(*t, p, "upper"), p + ".upper");
    check_bounds(c.limits_lower, c.limits_upper, p);
  }
  return c;
}

// per_node: N+1 objects of ee_position_weight / ee_position_target / ee_velocity_weight over the
// running (nodes 0..N-1) and terminal (node N) costs already set; *_target: whether those have a target.
void parse_per_node(const json& a, bool run_target, bool term_target, OcpProblem& pr) {
  if (!a.is_array()) fail("per_node", "expected an array of N+1 objects or null");
  if (static_cast<int>(a.size()) != pr.N + 1)
    fail("per_node", "expected N+1 = " + std::to_string(pr.N + 1) + " entries, got " + std::to_string(a.size()));
  for (int k = 0; k <= pr.N; ++k) {
    const std::string p = "per_node[" + std::to_string(k) + "]";
    const json& e = a[static_cast<std::size_t>(k)];
    check_object(e, p);
    check_keys(e, p, {"ee_position_weight", "ee_position_target", "ee_velocity_weight"});
    NodeCosts& c = pr.nodes[static_cast<std::size_t>(k)];
    bool has_target = k < pr.N ? run_target : term_target;
    if (const auto t = e.find("ee_position_target"); t != e.end()) {
      c.ee_position_target = vec<3>(*t, p + ".ee_position_target");
      has_target = true;
    }
    if (const auto w = e.find("ee_position_weight"); w != e.end()) {
      c.ee_position_weight = nonneg(*w, p + ".ee_position_weight");
      if (!has_target && c.ee_position_weight > 0.0)
        fail(p + ".ee_position_target", "missing: the node has no ee_position target");
    }
    if (const auto w = e.find("ee_velocity_weight"); w != e.end())
      c.ee_velocity_weight = nonneg(*w, p + ".ee_velocity_weight");
  }
}

void parse_solver(const json& s, SolverOptions& o) {
  check_object(s, "solver");
  check_keys(s, "solver", {"max_iterations", "stop_threshold", "initial_guess"});
  o.max_iterations = integer(member(s, "solver", "max_iterations"), "solver.max_iterations");
  if (o.max_iterations < 0) fail("solver.max_iterations", "must be >= 0");
  o.stop_threshold = number(member(s, "solver", "stop_threshold"), "solver.stop_threshold");
  if (o.stop_threshold <= 0.0) fail("solver.stop_threshold", "must be > 0");
  if (const auto g = s.find("initial_guess"); g != s.end()) {
    if (!g->is_string() || g->get<std::string>() != "quasi_static")
      fail("solver.initial_guess", "expected \"quasi_static\"");
  }
}

ProblemSpec parse_problem(const json& j) {
  check_object(j, "problem");
  ProblemSpec spec;
  spec.problem = std::make_unique<OcpProblem>();
  OcpProblem& pr = *spec.problem;
  const std::string root;
  check_keys(j, root, {"name", "dt", "N", "x0", "running", "terminal", "per_node", "torque_limits", "solver",
                       "expected", "comment", "description"});
  const json& N = member(j, root, "N");
  pr.N = integer(N, "N");
  if (pr.N < 1 || pr.N > kMaxHorizon)
    fail("N", "must be in [1, " + std::to_string(kMaxHorizon) + "], got " + std::to_string(pr.N));
  pr.dt = number(member(j, root, "dt"), "dt");
  if (pr.dt <= 0.0) fail("dt", "must be > 0");
  const json& x0 = member(j, root, "x0");
  check_object(x0, "x0");
  check_keys(x0, "x0", {"q", "v"});
  pr.x0.head<kNq>() = vec<kNq>(member(x0, "x0", "q"), "x0.q");
  pr.x0.tail<kNv>() = vec<kNv>(member(x0, "x0", "v"), "x0.v");

  bool run_target = false, term_target = false;
  const NodeCosts run = parse_costs(member(j, root, "running"), "running", false, run_target);
  const NodeCosts term = parse_costs(member(j, root, "terminal"), "terminal", true, term_target);
  pr.set_costs(run, term);
  if (const auto it = j.find("per_node"); it != j.end() && !it->is_null()) parse_per_node(*it, run_target, term_target, pr);

  if (const auto it = j.find("torque_limits"); it != j.end() && !it->is_null()) {
    check_object(*it, "torque_limits");
    check_keys(*it, "torque_limits", {"lower", "upper"});
    pr.has_torque_limits = true;
    pr.u_lower = vec<kNu>(member(*it, "torque_limits", "lower"), "torque_limits.lower");
    pr.u_upper = vec<kNu>(member(*it, "torque_limits", "upper"), "torque_limits.upper");
    check_bounds(pr.u_lower, pr.u_upper, "torque_limits");
  }

  parse_solver(member(j, root, "solver"), spec.options);

  if (const auto e = j.find("expected"); e != j.end() && e->is_object()) {
    if (const auto t = e->find("solve_us_median"); t != e->end() && !t->is_null()) {
      spec.reference_solve_us = number(*t, "expected.solve_us_median");
      if (spec.reference_solve_us <= 0.0) fail("expected.solve_us_median", "must be > 0");
    }
  }

  const ProblemError err = validate_problem(pr);
  if (err.field != nullptr)
    fail(err.node >= 0 ? "node " + std::to_string(err.node) + " " + err.field : std::string(err.field),
         "inconsistent value");
  return spec;
}

}  // namespace

ProblemFile parse_problem_text(const std::string& text) {
  ProblemFile out;
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {
    out.error = std::string("invalid JSON: ") + e.what();
    return out;
  }
  try {
    if (!root.is_object()) throw FormatError("the top level must be an object with a 'problems' array");
    if (const auto f = root.find("format"); f != root.end()) {
      if (!f->is_string() || f->get<std::string>().rfind("iiwa-ocp-problems/1", 0) != 0)
        throw FormatError("key 'format': expected \"iiwa-ocp-problems/1\"");
    }
    const auto probs = root.find("problems");
    if (probs == root.end() || !probs->is_array()) throw FormatError("key 'problems': missing or not an array");
    if (probs->empty()) throw FormatError("key 'problems': empty");
  } catch (const FormatError& e) {
    out.error = e.what();
    return out;
  }
  const json& probs = root["problems"];
  std::set<std::string> names;
  for (std::size_t i = 0; i < probs.size(); ++i) {
    const json& pj = probs[i];
    std::string label = "problem #" + std::to_string(i);
    try {
      if (pj.is_object() && pj.contains("name")) {
        if (!pj["name"].is_string() || pj["name"].get<std::string>().empty())
          throw FormatError("key 'name': expected a non-empty string");
        label = "problem '" + pj["name"].get<std::string>() + "'";
      } else if (pj.is_object()) {
        throw FormatError("key 'name': missing");
      }
      ProblemSpec spec = parse_problem(pj);
      spec.name = pj["name"].get<std::string>();
      if (!names.insert(spec.name).second) throw FormatError("key 'name': duplicate problem name");
      out.problems.push_back(std::move(spec));
    } catch (const FormatError& e) {
      out.error = label + ": " + e.what();
      out.problems.clear();
      return out;
    } catch (const json::exception& e) {
      out.error = label + ": " + e.what();
      out.problems.clear();
      return out;
    }
  }
  return out;
}

ProblemFile read_problem_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    ProblemFile out;
    out.error = "cannot open '" + path + "'";
    return out;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_problem_text(ss.str());
}

}  // namespace solver
