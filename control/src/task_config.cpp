#include "control/task_config.hpp"

#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>
#include <task/task_reader.hpp>

namespace control {

using task::ConfigError;
using task::Section;

namespace {

constexpr double kInf = 1e300;

}  // namespace

std::string target_reachability(const Eigen::Vector3d& p, const robots::Robot& robot) {
  // Shoulder: the origin of the link joint 2 moves (on its axis; the iiwa's A2); reach: shoulder to end
  // effector at q = 0 (the iiwa stretched upright), both from the robot's generated model.
  const Eigen::Vector3d& shoulder = robot.shoulder;
  const double reach = robot.reach;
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

// --- the robot the task is for (optional: the iiwa 14), which must be the program's; with joint_names
// (optional) the robot's joints in order.
void read_robot(Section& top, const robots::Robot& robot) {
  std::set<std::string> known;
  for (const robots::Robot& r : robots::all()) known.insert(r.name);
  const std::string name = top.choice("robot", known, "iiwa14");
  if (name != robot.name)
    top.fail("robot", "the task is for " + name + ", the program runs " + robot.name +
                          " (--robot); give a task file for " + robot.name);
  if (!top.has("joint_names")) return top.skip("joint_names");
  const std::vector<std::string> joints = top.words("joint_names");
  if (joints.size() != robot.joint_names.size())
    top.fail("joint_names", std::to_string(joints.size()) + " joints, " + robot.name + " has " +
                                std::to_string(robot.joint_names.size()));
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i] != robot.joint_names[i])
      top.fail("joint_names[" + std::to_string(i) + "]",
               "'" + joints[i] + "', " + robot.name + "'s joint " + std::to_string(i) + " is '" + robot.joint_names[i] + "'");
}

// --- initial state (within the URDF limits)
template <int kNq>
void read_initial_state(Section& top, const solver::generic::JointLimits<kNq>& lim, generic::JointState<kNq>& x) {
  Section init = top.child("initial_state");
  x.q = init.template vector<kNq>("q", -kInf, kInf);
  x.v = init.template vector<kNq>("v", -kInf, kInf);
  for (int i = 0; i < kNq; ++i) {
    const auto j = static_cast<std::size_t>(i);
    if (x.q(i) < lim.q_lower[j] || x.q(i) > lim.q_upper[j])
      init.fail("initial_state.q[" + std::to_string(i) + "]", "outside the joint's URDF limits");
    if (std::abs(x.v(i)) > lim.v_max[j])
      init.fail("initial_state.v[" + std::to_string(i) + "]", "above the joint's URDF velocity limit");
  }
  init.finish();
}

// --- OCP
template <int kNq>
void read_ocp(Section& top, const solver::generic::JointLimits<kNq>& lim, generic::MpcParams<kNq>& m) {
  Section ocp = top.child("ocp");
  m.horizon = static_cast<int>(ocp.integer("horizon", 1, solver::kMaxHorizon));
  m.node_dt = ocp.number("node_dt", 1e-4, 1.0);
  m.state_weight = ocp.number("state_weight", 0.0, 1e12);
  m.q_weight = ocp.number("q_weight", 0.0, 1e12);
  m.v_weight = ocp.number("v_weight", 0.0, 1e12);
  m.control_weight = ocp.number("control_weight", 0.0, 1e12);
  m.limits_weight = ocp.number("limits_weight", 0.0, 1e12);
  const double v_fraction = ocp.number_or("velocity_barrier_fraction", 0.1, 1.0, 1.0);
  ocp.finish();
  lim.state_box(m.state_lower, m.state_upper);
  m.state_lower.template tail<kNq>() *= v_fraction;
  m.state_upper.template tail<kNq>() *= v_fraction;
}

// --- the disturbance observer of the offset-free MPC (optional subsection of mpc: off)
template <int kNq>
void read_observer(Section& mpc, generic::DisturbanceObserverParams<kNq>& o) {
  if (!mpc.has("disturbance_observer")) return mpc.skip("disturbance_observer");
  Section ds = mpc.child("disturbance_observer");
  o.enabled = ds.choice("enabled", {"true", "false"}, "false") == "true";
  o.bandwidth = ds.number("bandwidth", 1e-3, 1e4);
  o.delay_ticks = static_cast<int>(ds.integer("delay_ticks", 0, kObserverMaxDelayTicks));
  o.max_torque = ds.template vector<kNq>("max_torque", 1e-6, 1e4);
  ds.finish();
}

// --- MPC
template <int kNq>
void read_mpc(Section& top, generic::MpcParams<kNq>& m) {
  using MpcParams = generic::MpcParams<kNq>;
  Section mpc = top.child("mpc");
  m.max_iterations = static_cast<int>(mpc.integer("iterations", 1, 1000));
  m.iteration_cutoff_s = mpc.number("iteration_cutoff_us", 0.0, 1e7) * 1e-6;
  m.gravity_at = mpc.choice("gravity_at", {"predicted", "measured"}, "predicted") == "predicted"
                     ? MpcParams::GravityAt::Predicted
                     : MpcParams::GravityAt::Measured;
  m.warm_start = mpc.choice("warm_start", {"interpolate", "exact"}, "interpolate") == "interpolate"
                     ? MpcParams::WarmStart::Interpolate
                     : MpcParams::WarmStart::Exact;
  m.relinearise_nodes = static_cast<int>(mpc.integer_or("relinearise_nodes", -1, solver::kMaxHorizon, -1));
  m.full_step = mpc.choice("line_search", {"full_step", "armijo"}, "full_step") == "full_step";
  read_observer(mpc, m.observer);
  if (m.full_step && m.relinearise_nodes >= 0 && m.relinearise_nodes < m.horizon)
    mpc.fail("mpc.relinearise_nodes",
             "partial re-linearisation (" + std::to_string(m.relinearise_nodes) +
                 " nodes) needs mpc.line_search: armijo; with full steps it diverges (use -1)");
  mpc.finish();

  Section ol = top.child("open_loop");  // open-loop PD gains
  m.kp = ol.template vector<kNq>("kp", 0.0, 1e5);
  m.kd = ol.template vector<kNq>("kd", 0.0, 1e4);
  ol.finish();
}

// --- TSID baseline (optional section: defaults)
template <int kNq>
void read_tsid(Section& top, generic::TsidParams<kNq>& t) {
  if (!top.has("tsid")) return top.skip("tsid");
  Section ts = top.child("tsid");
  t.kp_task = ts.number("kp_task", 0.0, 1e6);
  t.kd_task = ts.number("kd_task", 0.0, 1e5);
  t.w_task = ts.number("w_task", 0.0, 1e12);
  t.kp_post = ts.number("kp_post", 0.0, 1e6);
  t.kd_post = ts.number("kd_post", 0.0, 1e5);
  t.w_post = ts.number("w_post", 0.0, 1e12);
  t.w_tau = ts.number("w_tau", 0.0, 1e12);
  ts.finish();
}

// --- command guard (optional section: defaults)
template <int kNq>
void read_guard(Section& top, safety::generic::GuardConfig<kNq>& g) {
  if (!top.has("guard")) return top.skip("guard");
  Section gs = top.child("guard");
  if (gs.has("torque_limit")) g.torque_limit = gs.template vector<kNq>("torque_limit", 1e-3, 1e6);
  else gs.skip("torque_limit");
  g.torque_rate_limit = gs.number_or("torque_rate_limit", 1.0, 1e9, g.torque_rate_limit);
  g.position_margin = gs.number_or("position_margin", 0.0, 1.0, g.position_margin);
  g.velocity_factor = gs.number_or("velocity_factor", 1.0, 100.0, g.velocity_factor);
  g.hold_damping = gs.number_or("hold_damping", 0.0, 1e4, g.hold_damping);
  g.min_hold_cycles = static_cast<int>(gs.integer_or("min_hold_cycles", 1, 1000000, g.min_hold_cycles));
  gs.finish();
}

}  // namespace

namespace generic {

template <int N>
TaskConfig<N> read_task_config(Section& top, const std::string& source, const robots::Robot& robot) {
  if (robot.dof != N || !robot.has_model())
    throw std::invalid_argument("read_task_config<" + std::to_string(N) + ">: robot '" + robot.name + "' has " +
                                std::to_string(robot.dof) + " joints");
  const solver::generic::JointLimits<N>& limits = robot.arm<N>().limits;
  TaskConfig<N> c;
  c.source = source;
  c.robot = &robot;
  try {
    read_robot(top, robot);
    c.duration_s = top.number_or("duration_s", 1e-3, 1e6, 10.0);
    c.task = task::read_task(top, [&robot](const Eigen::Vector3d& p) { return target_reachability(p, robot); });
    read_initial_state(top, limits, c.initial);
    read_ocp(top, limits, c.mpc);
    c.mpc.q_ref = c.initial.q;
    c.tsid.q_ref = c.initial.q;
    read_mpc(top, c.mpc);
    read_tsid(top, c.tsid);
    read_guard(top, c.guard);
    const double period = top.number_or("control_period", 1e-5, 0.1, 1e-3);
    if (!set_control_period(c, period)) top.fail("control_period", "must not exceed ocp.node_dt");
  } catch (const YAML::Exception& e) {
    throw ConfigError(source + ": " + e.what());
  }
  if (const char* bad = validate(c.mpc)) throw ConfigError(source + ": invalid MPC parameter '" + bad + "'");
  return c;
}

template <int N>
bool set_control_period(TaskConfig<N>& task, double period_s) noexcept {
  if (!(period_s > 0.0) || !std::isfinite(period_s) || period_s > task.mpc.node_dt) return false;
  task.control_period_s = period_s;
  task.mpc.control_dt = period_s;
  task.guard.period_s = period_s;
  return true;
}

// The controller's sections of a whole document; the simulator's (sim, plant, push) are accepted unread.
template <int N>
TaskConfig<N> read_controller_sections(const task::ConfigDocument& doc, const robots::Robot& robot) {
  try {
    Section top = doc.top();
    TaskConfig<N> c = read_task_config<N>(top, doc.source(), robot);
    top.skip("sim");  // the simulated robot's sections (apps/shell/program_task.hpp)
    top.skip("plant");
    top.skip("push");
    top.finish();
    return c;
  } catch (const YAML::Exception& e) {
    throw ConfigError(doc.source() + ": " + e.what());
  }
}

template <int N>
TaskConfig<N> parse_task_config(const std::string& text, const std::string& source,
                                const std::vector<std::string>& overrides, const robots::Robot& robot) {
  return read_controller_sections<N>(task::ConfigDocument(text, source, overrides), robot);
}

template <int N>
TaskConfig<N> load_task_config(const std::string& path, const std::vector<std::string>& overrides,
                               const robots::Robot& robot) {
  return read_controller_sections<N>(task::ConfigDocument::from_file(path, overrides), robot);
}

#define CONTROL_TASK_CONFIG(n)                                                                                    \
  template TaskConfig<n> read_task_config<n>(Section&, const std::string&, const robots::Robot&);                 \
  template TaskConfig<n> read_controller_sections<n>(const task::ConfigDocument&, const robots::Robot&);          \
  template TaskConfig<n> parse_task_config<n>(const std::string&, const std::string&,                            \
                                              const std::vector<std::string>&, const robots::Robot&);            \
  template TaskConfig<n> load_task_config<n>(const std::string&, const std::vector<std::string>&,                \
                                             const robots::Robot&);                                              \
  template bool set_control_period<n>(TaskConfig<n>&, double) noexcept;
SOLVER_JOINT_COUNTS(CONTROL_TASK_CONFIG)
#undef CONTROL_TASK_CONFIG

}  // namespace generic

}  // namespace control
