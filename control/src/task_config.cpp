#include "control/task_config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <iiwa14/dynamics.hpp>
#include <set>
#include <sstream>

namespace control {

namespace {

// A YAML mapping being read: remembers its path for messages and which keys were used.
class Section {
 public:
  Section(const YAML::Node& node, std::string path, const std::string& source)
      : node_(node), path_(std::move(path)), source_(source) {
    if (!node_.IsMap()) fail(path_.empty() ? "the file" : path_, "must be a mapping");
  }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw ConfigError(source_ + ": key '" + key + "': " + what);
  }
  std::string key(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  bool has(const std::string& k) const { return static_cast<bool>(node_[k]); }

  YAML::Node get(const std::string& k) {
    used_.insert(k);
    const YAML::Node n = node_[k];
    if (!n) fail(key(k), "missing");
    return n;
  }

  double number(const std::string& k, double lo, double hi) { return checked_number(get(k), key(k), lo, hi); }
  double number_or(const std::string& k, double lo, double hi, double def) {
    return has(k) ? number(k, lo, hi) : (used_.insert(k), def);
  }

  long integer(const std::string& k, long lo, long hi) {
    const YAML::Node n = get(k);
    long v = 0;
    if (!n.IsScalar() || !YAML::convert<long>::decode(n, v)) fail(key(k), "must be an integer");
    if (v < lo || v > hi) fail(key(k), "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
    return v;
  }
  long integer_or(const std::string& k, long lo, long hi, long def) {
    return has(k) ? integer(k, lo, hi) : (used_.insert(k), def);
  }

  std::string choice(const std::string& k, const std::set<std::string>& allowed, const std::string& def) {
    if (!has(k)) {
      used_.insert(k);
      return def;
    }
    const YAML::Node n = get(k);
    if (!n.IsScalar() || !allowed.count(n.Scalar())) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(key(k), "must be one of " + list);
    }
    return n.Scalar();
  }

  template <int Size>
  Eigen::Matrix<double, Size, 1> vector(const std::string& k, double lo, double hi) {
    const YAML::Node n = get(k);
    if (!n.IsSequence() || n.size() != static_cast<std::size_t>(Size))
      fail(key(k), "must be a list of " + std::to_string(Size) + " numbers");
    Eigen::Matrix<double, Size, 1> v;
    for (int i = 0; i < Size; ++i)
      v(i) = checked_number(n[static_cast<std::size_t>(i)], key(k) + "[" + std::to_string(i) + "]", lo, hi);
    return v;
  }

  Section child(const std::string& k) { return Section(get(k), key(k), source_); }

  // A finite number in [lo, hi] at `full_key` (a scalar or a list element).
  double checked_number(const YAML::Node& n, const std::string& full_key, double lo, double hi) const {
    double v = 0.0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v)) fail(full_key, "must be a number");
    if (!std::isfinite(v)) fail(full_key, "must be finite, got " + n.Scalar());
    if (v < lo || v > hi) {
      std::ostringstream s;
      s << "must be in [" << lo << ", " << hi << "], got " << v;
      fail(full_key, s.str());
    }
    return v;
  }

  // Unknown keys are errors.
  void finish() const {
    for (const auto& kv : node_) {
      const std::string k = kv.first.as<std::string>();
      if (!used_.count(k)) fail(key(k), "unknown key");
    }
  }

 private:
  YAML::Node node_;
  std::string path_;
  const std::string& source_;
  std::set<std::string> used_;
};

constexpr double kInf = 1e300;

}  // namespace

std::string target_reachability(const Eigen::Vector3d& p) {
  // Shoulder: the A2 axis origin; reach: shoulder to end effector with the arm stretched (q = 0).
  std::array<iiwa14::Placement, iiwa14::kNumFrames> frames;
  iiwa14::link_placements(VectorQ::Zero(), frames);
  const Eigen::Vector3d shoulder = frames[3].translation;  // frame "L2" (joint A2)
  const double reach = (frames[iiwa14::kEeFrame].translation - shoulder).norm();
  std::ostringstream s;
  if (p.z() < 0.0) {
    s << "below the base plane (z = " << p.z() << " m)";
    return s.str();
  }
  const double d = (p - shoulder).norm();
  if (d > 0.95 * reach) {
    s << "out of reach: " << d << " m from the shoulder, the arm reaches " << reach << " m (95 % allowed)";
    return s.str();
  }
  return {};
}

namespace {

void apply_override(YAML::Node root, const std::string& assignment, const std::string& source) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError(source + ": override '" + assignment + "': expected key=value");
  const std::string path = assignment.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw ConfigError(source + ": override '" + assignment + "': value is not valid YAML");
  }
  std::vector<std::string> parts;
  for (std::size_t b = 0;;) {
    const auto dot = path.find('.', b);
    parts.push_back(path.substr(b, dot == std::string::npos ? std::string::npos : dot - b));
    if (dot == std::string::npos) break;
    b = dot + 1;
  }
  // Walk with a node stack: yaml-cpp's assignment rebinds, so keep every level alive.
  std::vector<YAML::Node> nodes{root};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = nodes.back()[parts[i]];
    if (!next || !next.IsMap())
      throw ConfigError(source + ": override '" + assignment + "': no section '" + parts[i] + "'");
    nodes.push_back(next);
  }
  if (!nodes.back()[parts.back()])
    throw ConfigError(source + ": override '" + assignment + "': no key '" + path + "' in the file");
  nodes.back()[parts.back()] = value;
}

}  // namespace

TaskConfig parse_task_config(const std::string& text, const std::string& source,
                             const std::vector<std::string>& overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source + ": not valid YAML: " + e.what());
  }
  if (!root || root.IsNull()) throw ConfigError(source + ": empty file");
  if (!root.IsMap()) throw ConfigError(source + ": the file must be a mapping");
  for (const std::string& o : overrides) apply_override(root, o, source);
  TaskConfig c;
  c.source = source;
  try {
    Section top(root, "", source);
    c.duration_s = top.number_or("duration_s", 1e-3, 1e6, 10.0);

    // --- task (paper eq. 12-16)
    Section task = top.child("task");
    iiwa_solver::PickPlaceParams& pp = c.mpc.task;
    pp.target_a = task.vector<3>("target_a", -10, 10);
    pp.target_b = task.vector<3>("target_b", -10, 10);
    for (const char* k : {"target_a", "target_b"}) {
      const std::string why = target_reachability(std::string(k) == "target_a" ? pp.target_a : pp.target_b);
      if (!why.empty()) task.fail(task.key(k), why);
    }
    pp.cycle_period = task.number("cycle_period", 1e-2, 1e4);
    pp.alpha = task.number("alpha", 1e-6, 1e3);
    pp.beta = task.number("beta", 0.0, 1e4);
    pp.epsilon = task.number("epsilon", 0.0, 1e6);
    pp.weight_scale = task.number("weight_scale", 0.0, 1e12);
    task.finish();

    // --- initial state (within the URDF limits)
    Section init = top.child("initial_state");
    c.initial.q = init.vector<7>("q", -kInf, kInf);
    c.initial.v = init.vector<7>("v", -kInf, kInf);
    for (int i = 0; i < 7; ++i) {
      const auto j = static_cast<std::size_t>(i);
      if (c.initial.q(i) < iiwa14::kLowerPositionLimit[j] || c.initial.q(i) > iiwa14::kUpperPositionLimit[j])
        init.fail("initial_state.q[" + std::to_string(i) + "]", "outside the joint's URDF limits");
      if (std::abs(c.initial.v(i)) > iiwa14::kVelocityLimit[j])
        init.fail("initial_state.v[" + std::to_string(i) + "]", "above the joint's URDF velocity limit");
    }
    init.finish();

    // --- OCP
    Section ocp = top.child("ocp");
    MpcParams& m = c.mpc;
    m.horizon = static_cast<int>(ocp.integer("horizon", 1, iiwa_solver::kMaxHorizon));
    m.node_dt = ocp.number("node_dt", 1e-4, 1.0);
    m.state_weight = ocp.number("state_weight", 0.0, 1e12);
    m.q_weight = ocp.number("q_weight", 0.0, 1e12);
    m.v_weight = ocp.number("v_weight", 0.0, 1e12);
    m.control_weight = ocp.number("control_weight", 0.0, 1e12);
    m.limits_weight = ocp.number("limits_weight", 0.0, 1e12);
    ocp.finish();
    m.q_ref = c.initial.q;

    // --- MPC
    Section mpc = top.child("mpc");
    m.max_iterations = static_cast<int>(mpc.integer("iterations", 1, 1000));
    m.time_budget_s = mpc.number("time_budget_us", 0.0, 1e7) * 1e-6;
    m.gravity_at = mpc.choice("gravity_at", {"predicted", "measured"}, "predicted") == "predicted"
                       ? MpcParams::GravityAt::Predicted
                       : MpcParams::GravityAt::Measured;
    m.warm_start = mpc.choice("warm_start", {"interpolate", "exact"}, "interpolate") == "interpolate"
                       ? MpcParams::WarmStart::Interpolate
                       : MpcParams::WarmStart::Exact;
    m.relinearise_nodes = static_cast<int>(mpc.integer_or("relinearise_nodes", -1, iiwa_solver::kMaxHorizon, -1));
    m.full_step = mpc.choice("line_search", {"full_step", "armijo"}, "full_step") == "full_step";
    if (m.full_step && m.relinearise_nodes >= 0 && m.relinearise_nodes < m.horizon)
      mpc.fail("mpc.relinearise_nodes",
               "partial re-linearisation (" + std::to_string(m.relinearise_nodes) +
                   " nodes) needs mpc.line_search: armijo; with full steps it diverges (use -1)");
    m.hold_damping = mpc.number_or("hold_damping", 0.0, 1e4, 5.0);
    mpc.finish();

    // --- open-loop PD gains
    Section ol = top.child("open_loop");
    m.kp = ol.vector<7>("kp", 0.0, 1e5);
    m.kd = ol.vector<7>("kd", 0.0, 1e4);
    ol.finish();

    // --- TSID baseline (optional section: defaults)
    if (top.has("tsid")) {
      Section ts = top.child("tsid");
      TsidParams& t = c.tsid;
      t.kp_task = ts.number("kp_task", 0.0, 1e6);
      t.kd_task = ts.number("kd_task", 0.0, 1e5);
      t.w_task = ts.number("w_task", 0.0, 1e12);
      t.kp_post = ts.number("kp_post", 0.0, 1e6);
      t.kd_post = ts.number("kd_post", 0.0, 1e5);
      t.w_post = ts.number("w_post", 0.0, 1e12);
      t.w_tau = ts.number("w_tau", 0.0, 1e12);
      ts.finish();
    }
    c.tsid.q_ref = c.initial.q;
    c.tsid.hold_damping = m.hold_damping;

    // --- simulated robot (optional section: the ideal robot)
    if (top.has("sim")) {
      Section s = top.child("sim");
      sim::SimConfig& sc = c.sim;
      sc.control_dt = s.number_or("control_dt", 1e-5, 0.1, 1e-3);
      sc.substeps = static_cast<int>(s.integer_or("substeps", 1, 1000, 10));
      sc.integrator = s.choice("integrator", {"rk4", "semi_implicit_euler"}, "rk4") == "rk4"
                          ? sim::Integrator::RK4
                          : sim::Integrator::SemiImplicitEuler;
      sc.position_noise = s.number_or("position_noise", 0.0, 1.0, 0.0);
      sc.encoder_resolution = s.number_or("encoder_resolution", 0.0, 1.0, 0.0);
      sc.velocity_cutoff_hz = s.number_or("velocity_cutoff_hz", 0.0, 1e5, 0.0);
      sc.velocity_noise = s.number_or("velocity_noise", 0.0, 10.0, 0.0);
      sc.command_delay_ticks = static_cast<int>(s.integer_or("command_delay_ticks", 0, 1, 0));
      sc.seed = static_cast<std::uint64_t>(s.integer_or("seed", 0, 1L << 62, 1));
      s.finish();
    }
    c.sim.hold_damping = m.hold_damping;
    m.control_dt = c.sim.control_dt;
    if (m.control_dt > m.node_dt) top.fail("sim.control_dt", "must not exceed ocp.node_dt");

    // --- push (optional)
    if (top.has("push")) {
      Section p = top.child("push");
      c.has_push = true;
      c.push.start = p.number("start", 0.0, 1e6);
      c.push.duration = p.number("duration", 0.0, 1e3);
      c.push.force = p.vector<3>("force", -1e4, 1e4);
      p.finish();
    }
    top.finish();
  } catch (const YAML::Exception& e) {
    throw ConfigError(source + ": " + e.what());
  }
  if (const char* bad = validate(c.mpc)) throw ConfigError(source + ": invalid MPC parameter '" + bad + "'");
  return c;
}

TaskConfig load_task_config(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot read the file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_task_config(ss.str(), path, overrides);
}

}  // namespace control
