#include "closed_loop/closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <safety/command_guard.hpp>
#include <control/controller_factory.hpp>
#include <control/mpc.hpp>
#include <solver/iiwa_robot.hpp>
#include <solver/node.hpp>
#include <loop/cycle.hpp>
#include <loop/cycle_log.hpp>
#include <loop/sim_transport.hpp>
#include <rt/cycle_stats.hpp>

namespace closed_loop {

namespace generic {

namespace {

// The running score of a run: everything but the arrivals and the log.
struct Score {
  double vel_ratio_sum = 0.0, x1_err_sum = 0.0, margin = 1e300;
  long vel_hits = 0;
  std::vector<std::int64_t> compute_ns;
  std::vector<std::int64_t> latency_ns;
};

// The robot a task was read for (robots/registry.hpp; the iiwa 14 for a TaskConfig made in code).
template <int N>
const robots::Robot& robot_of(const control::generic::TaskConfig<N>& task) {
  return task.robot ? *task.robot : robots::iiwa14();
}

// The OCP's running cost at t, at the measured state and the whole torque u the robot applied.
template <int N>
double running_cost(const control::generic::TaskConfig<N>& task, solver::generic::NodeCosts<N>& costs, double t,
                    double dt, const solver::generic::VectorX<N>& xm, const solver::generic::VectorQ<N>& u) {
  const task::EeObjective w = task.task->objective(t, task.mpc.node_dt);
  costs.ee_position_weight = w.position_weight;
  costs.ee_position_target = w.target;
  costs.ee_velocity_weight = w.velocity_weight;
  return solver::generic::running_cost<N>(*robot_of(task).template arm<N>().model, costs, dt, xm, u);
}

template <int N>
void score_limits(const sim::generic::RobotSim<N>& robot, RunResult<N>& r, Score& s) {
  const solver::generic::JointLimits<N>& lim = robot.robot().template arm<N>().limits;
  for (int j = 0; j < N; ++j) {
    const auto jj = static_cast<std::size_t>(j);
    const double ratio = std::abs(robot.v()(j)) / lim.v_max[jj];
    s.vel_ratio_sum += ratio;
    r.max_velocity_ratio = std::max(r.max_velocity_ratio, ratio);
    if (ratio >= 1.0) ++s.vel_hits;
    s.margin = std::min({s.margin, lim.q_upper[jj] - robot.q()(j), robot.q()(j) - lim.q_lower[jj]});
  }
}

template <int N>
TickRecord<N> log_record(const control::generic::TaskConfig<N>& task, const loop::generic::CycleRecord<N>& c,
                         const loop::generic::Measurement<N>& m, const control::generic::MpcController<N>* mpc,
                         double t, const solver::generic::VectorQ<N>& u, double x1e, double lc) {
  TickRecord<N> rec{};
  rec.cycle = c;
  for (int j = 0; j < N; ++j) rec.tau_applied[j] = u(j);
  solver::Vector3 ee;
  robot_of(task).template arm<N>().model->ee_position(m.x.q, ee);
  const Eigen::Vector3d target = task.task->target(t);
  for (int k = 0; k < 3; ++k) {
    rec.ee[k] = ee(k);
    rec.target[k] = target(k);
  }
  rec.position_weight = task.task->objective(t, task.mpc.node_dt).position_weight;
  rec.x1_error = x1e;
  rec.running_cost = lc;
  rec.iterations = mpc ? mpc->last_tick().iterations : 0;
  rec.forward_passes = mpc ? mpc->last_tick().forward_passes : 0;
  rec.backward_passes = mpc ? mpc->last_tick().backward_passes : 0;
  return rec;
}

// Scores cycle i: the running cost at the measurement the cycle used (before the step) and the whole
// torque u the robot applied; the tracking error; the limits; the log record.
template <int N>
void score_cycle(const control::generic::TaskConfig<N>& task, const sim::generic::RobotSim<N>& robot,
                 const loop::generic::CycleRecord<N>& c, const loop::generic::Measurement<N>& m,
                 const control::generic::MpcController<N>* mpc, long i, bool robot_adds_gravity, bool keep_log,
                 solver::generic::NodeCosts<N>& costs, RunResult<N>& r, Score& s) {
  const double dt = task.control_period_s, t = static_cast<double>(i) * dt;
  s.compute_ns.push_back(c.sample.compute_ns);
  if (c.commanded) s.latency_ns.push_back(c.ready_ns);
  solver::generic::VectorQ<N> g, u;
  robot.robot().template arm<N>().model->gravity(m.x.q, g);
  for (int j = 0; j < N; ++j) u(j) = c.tau_sent[j] + (robot_adds_gravity ? g(j) : 0.0);
  solver::generic::VectorX<N> xm;
  xm << m.x.q, m.x.v;
  const double lc = running_cost(task, costs, t, dt, xm, u);
  r.running_cost += lc;
  const double x1e = mpc ? (xm - mpc->last_tick().x1_pred).norm() : 0.0;
  s.x1_err_sum += x1e;
  score_limits(robot, r, s);
  if (keep_log) r.log.push_back(log_record(task, c, m, mpc, t, u, x1e, lc));
}

template <int N>
void finish(const loop::CycleCounters& cc, const safety::generic::GuardCounters<N>& gc, Score& s, RunResult<N>& r) {
  const double n = static_cast<double>(std::max(r.ticks, 1L));
  r.tracking_error_mean = s.x1_err_sum / n;
  r.velocity_saturation = s.vel_ratio_sum / (N * n);
  r.velocity_limit_hits = static_cast<double>(s.vel_hits) / (N * n);
  r.joint_limit_margin = s.margin;
  const rt::LatencySummary t = rt::summarize_exact(std::move(s.compute_ns));
  r.solve_us = {t.p50_us, t.p99_us, t.p999_us, t.max_us};
  const rt::LatencySummary l = rt::summarize_exact(std::move(s.latency_ns));
  r.latency_us = {l.p50_us, l.p99_us, l.p999_us, l.max_us};
  r.budget_cuts = static_cast<long>(cc.budget_cuts);
  r.fallback_ticks = static_cast<long>(cc.fallback_ticks);
  r.guard_trips = static_cast<long>(gc.trips);
  r.guard_limited = static_cast<long>(gc.clamped_cycles + gc.rate_limited_cycles);
  if (r.outcome == Outcome::Ok && (r.fallback_ticks > 0 || gc.hold_cycles > 0)) r.outcome = Outcome::Fallback;
}

template <int N>
sim::generic::SimConfig<N> arm_config(const shell::generic::ProgramTask<N>& pt, const RunOptions<N>& o) {
  sim::generic::SimConfig<N> sc = pt.sim.config;
  sc.safety.mode = o.safety_stop ? sim::SafetyMode::Enforce : sim::SafetyMode::Observe;
  return sc;
}

template <int N>
safety::generic::GuardConfig<N> guard_config(const control::generic::TaskConfig<N>& task, bool robot_adds_gravity) {
  safety::generic::GuardConfig<N> gc = task.guard;
  gc.robot_adds_gravity = robot_adds_gravity;
  return gc;
}

// The simulated arm of a run, its transport and the command guard.
template <int N>
struct SimRig {
  sim::generic::RobotSim<N> robot;
  loop::generic::SimTransport<N> transport;
  safety::generic::CommandGuard<N> guard;
  SimRig(const shell::generic::ProgramTask<N>& pt, const RunOptions<N>& o, const solver::generic::RobotModel<N>& model)
      : robot(arm_config(pt, o)),
        transport(robot, pt.task.initial, pt.sim.velocity_cutoff_hz),
        guard(guard_config(pt.task, transport.robot_adds_gravity()), robot.robot().template arm<N>().limits, model) {
    if (pt.sim.has_push) robot.set_push(pt.sim.push);
  }
};

// Why the arm has left any physical meaning (empty if it has not): the integration diverged, a joint
// runs at more than kRunawayRatio times its velocity limit, or the score is no longer finite.
constexpr double kRunawayRatio = 10.0;
template <int N>
std::string unstable(const SimRig<N>& rig, double running_cost) {
  if (rig.transport.sim_faults() > 0) return "the integration diverged (non-finite state)";
  const robots::Robot& arm = rig.robot.robot();
  for (int j = 0; j < N; ++j) {
    const auto jj = static_cast<std::size_t>(j);
    const double ratio = std::abs(rig.robot.v()(j)) / arm.arm<N>().limits.v_max[jj];
    if (!(ratio <= kRunawayRatio))
      return "joint " + arm.joint_names[jj] + " at " + std::to_string(ratio) + " x its velocity limit";
  }
  if (!std::isfinite(running_cost)) return "the running cost is not finite";
  return {};
}

// The ticks of a run, as fast as possible (every cycle starts at its deadline), scored as they come.
template <int N>
void run_ticks(const control::generic::TaskConfig<N>& task, SimRig<N>& rig, loop::generic::ControlCycle<N>& cycle,
               const control::generic::MpcController<N>* mpc, bool keep_log, RunResult<N>& r, Score& s) {
  const double dt = task.control_period_s;
  const solver::generic::RobotModel<N>& model = *rig.robot.robot().template arm<N>().model;
  task::ArrivalTracker arrivals(*task.task, dt);
  solver::generic::NodeCosts<N> costs = control::generic::mpc_running_costs(task.mpc);
  for (long i = 0; i < r.ticks; ++i) {
    rt::WakeResult w;
    w.deadline_ns = w.wake_ns = w.next_deadline_ns = rt::monotonic_ns();
    const loop::generic::CycleRecord<N>& c = cycle.run(w);
    score_cycle(task, rig.robot, c, cycle.measurement(), mpc, i, rig.transport.robot_adds_gravity(), keep_log, costs, r, s);
    if (const std::string why = unstable(rig, r.running_cost); !why.empty()) {
      r.outcome = Outcome::Failed;
      r.error = "the plant went unstable at t = " + std::to_string(static_cast<double>(i) * dt) + " s: " + why;
      r.ticks = i + 1;
      break;
    }
    // Arrivals: the state after this cycle's step is the one at t + dt.
    if (const double t_next = static_cast<double>(i + 1) * dt; arrivals.due(t_next)) {
      solver::Vector3 p;
      model.ee_position(rig.robot.q(), p);
      r.arrivals.push_back(arrivals.arrive(t_next, p));
    }
  }
}

}  // namespace

template <int N>
RunResult<N> run(const shell::generic::ProgramTask<N>& pt, const RunOptions<N>& options) {
  const control::generic::TaskConfig<N>& task = pt.task;
  const control::ControllerKind kind =
      options.controller_instance ? control::ControllerKind::Tsid : control::controller_kind(options.controller);
  RunResult<N> r;
  r.controller = options.controller;
  r.duration_s = options.duration_s;
  r.horizon = kind == control::ControllerKind::Tsid ? 0 : task.mpc.horizon;
  r.iterations = kind == control::ControllerKind::Tsid ? 0 : task.mpc.max_iterations;
  r.ticks = std::lround(options.duration_s / task.control_period_s);
  std::unique_ptr<control::generic::Controller<N>> owned;
  const solver::generic::RobotModel<N>& model = *robot_of(task).template arm<N>().model;
  if (!options.controller_instance) owned = control::make_controller(task, kind, model);
  control::generic::Controller<N>* ctrl = options.controller_instance ? options.controller_instance : owned.get();
  SimRig<N> rig(pt, options, model);
  r.safety_mode = rig.robot.config().safety.mode;
  loop::generic::Measurement<N> first;
  std::string error;
  if (!rig.transport.start(0, first, error) || !ctrl->init(task.initial)) {
    r.outcome = Outcome::Error;
    r.error = error.empty() ? "the controller could not be initialised at the initial state" : error;
    return r;
  }
  loop::generic::ControlCycle<N> cycle(rig.transport, *ctrl, rig.guard, first);
  Score s;
  s.compute_ns.reserve(static_cast<std::size_t>(r.ticks));
  s.latency_ns.reserve(static_cast<std::size_t>(r.ticks));
  if (options.keep_log) r.log.reserve(static_cast<std::size_t>(r.ticks));
  run_ticks(task, rig, cycle, dynamic_cast<const control::generic::MpcController<N>*>(ctrl), options.keep_log, r, s);
  finish(cycle.counters(), rig.guard.counters(), s, r);
  r.safety = rig.robot.safety().counters();
  r.safety_stopped = rig.robot.safety_stopped();
  if (r.safety_stopped && r.outcome != Outcome::Error) r.outcome = Outcome::SafetyStop;
  r.controller_report = nlohmann::json::object();
  ctrl->report(r.controller_report);
  return r;
}

template <int N>
std::string log_csv(const RunResult<N>& r) {
  std::string out = loop::cycle_log_header(N);
  for (int j = 1; j <= N; ++j) out += ",tau_applied" + std::to_string(j);
  out += ",ee_x,ee_y,ee_z,target_x,target_y,target_z,position_weight,x1_error,running_cost,iterations,forward_passes,"
         "backward_passes\n";
  out.reserve(out.size() + r.log.size() * 640);
  char buf[64];
  auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, ",%.9g", v);
    out += buf;
  };
  for (const TickRecord<N>& t : r.log) {
    loop::generic::format_cycle<N>(t.cycle, out);
    for (int j = 0; j < N; ++j) num(t.tau_applied[j]);
    for (int k = 0; k < 3; ++k) num(t.ee[k]);
    for (int k = 0; k < 3; ++k) num(t.target[k]);
    num(t.position_weight);
    num(t.x1_error);
    num(t.running_cost);
    std::snprintf(buf, sizeof buf, ",%d,%d,%d\n", t.iterations, t.forward_passes, t.backward_passes);
    out += buf;
  }
  return out;
}

#define CLOSED_LOOP_RUN(n)                                                                             \
  template RunResult<n> run<n>(const shell::generic::ProgramTask<n>&, const RunOptions<n>&); \
  template std::string log_csv<n>(const RunResult<n>&);
SOLVER_JOINT_COUNTS(CLOSED_LOOP_RUN)
#undef CLOSED_LOOP_RUN

}  // namespace generic

const char* to_string(Outcome s) noexcept {
  static constexpr const char* kNames[] = {"ok", "fallback", "safety_stop", "error", "failed"};
  const auto i = static_cast<std::size_t>(s);
  return i < std::size(kNames) ? kNames[i] : "unknown";
}

}  // namespace closed_loop
