#include "closed_loop/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <control/mpc.hpp>
#include <control/tsid.hpp>
#include <iiwa_solver/iiwa_robot.hpp>
#include <iiwa_solver/node.hpp>
#include <sim/robot_sim.hpp>

namespace closed_loop {

namespace {

using Clock = std::chrono::steady_clock;

// TSID target: the target of the current half cycle (the pick-and-place weights' target at t).
Eigen::Vector3d tsid_target(double t, const void* user) {
  const auto* task = static_cast<const iiwa_solver::PickPlaceParams*>(user);
  const double half = 0.5 * task->cycle_period;
  const long h = static_cast<long>(std::floor(t / half));
  return (h % 2 == 0) ? task->target_a : task->target_b;
}

}  // namespace

bool ArrivalTracker::update(double t, const iiwa14::VectorQ& q, Arrival& out) noexcept {
  if (t + 0.5 * dt_ < static_cast<double>(next_) * half_) return false;
  iiwa14::Placement ee;
  iiwa14::ee_placement(q, ee);
  const char which = ((next_ - 1) % 2 == 0) ? 'a' : 'b';
  const Eigen::Vector3d& p = which == 'a' ? task_.target_a : task_.target_b;
  out = {t, which, 1e3 * (ee.translation - p).norm()};
  ++next_;
  return true;
}

Percentiles percentiles(std::vector<double> s) {
  Percentiles p;
  if (s.empty()) return p;
  std::sort(s.begin(), s.end());
  auto at = [&](double q) {
    const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(s.size())) - 1.0);
    return s[std::min(i, s.size() - 1)];
  };
  p.median = at(0.5);
  p.p99 = at(0.99);
  p.p999 = at(0.999);
  p.max = s.back();
  return p;
}

std::unique_ptr<control::Controller> make_controller(const control::TaskConfig& task, const std::string& name) {
  if (name == "cl" || name == "ol") {
    control::MpcParams p = task.mpc;
    p.mode = name == "cl" ? control::MpcParams::Mode::ClosedLoop : control::MpcParams::Mode::OpenLoop;
    return std::make_unique<control::MpcController>(p);
  }
  if (name == "tsid") return std::make_unique<control::TsidController>(task.tsid, &tsid_target, &task.mpc.task);
  throw control::ConfigError("unknown controller '" + name + "' (expected cl, ol or tsid)");
}

RunResult run(const control::TaskConfig& task, const RunOptions& options) {
  RunResult r;
  r.controller = options.controller;
  r.duration_s = options.duration_s;
  r.horizon = options.controller == "tsid" ? 0 : task.mpc.horizon;
  r.iterations = options.controller == "tsid" ? 0 : task.mpc.max_iterations;
  const double dt = task.sim.control_dt;
  const long ticks = std::lround(options.duration_s / dt);
  r.ticks = ticks;

  std::unique_ptr<control::Controller> ctrl = make_controller(task, options.controller);
  const auto* mpc = dynamic_cast<const control::MpcController*>(ctrl.get());
  sim::RobotSim robot(task.sim);
  if (task.has_push) robot.set_push(task.push);
  robot.reset(task.initial.q, task.initial.v);
  if (!ctrl->init(task.initial)) {
    r.status = "error";
    r.error = "the controller could not be initialised at the initial state";
    return r;
  }

  const iiwa_solver::RobotModel& model = iiwa_solver::iiwa14_robot();
  iiwa_solver::NodeCosts costs = control::mpc_running_costs(task.mpc);
  const iiwa_solver::PickPlaceParams& pp = task.mpc.task;
  ArrivalTracker arrivals(pp, dt);

  std::vector<double> solve_us;
  solve_us.reserve(static_cast<std::size_t>(ticks));
  if (options.keep_log) r.log.reserve(static_cast<std::size_t>(ticks));
  double vel_ratio_sum = 0.0, x1_err_sum = 0.0;
  long vel_hits = 0;
  double margin = 1e300;

  for (long i = 0; i < ticks; ++i) {
    const double t = static_cast<double>(i) * dt;
    const sim::Measurement& m = robot.measurement();
    const control::JointState x{m.q, m.v};
    iiwa14::VectorQ tau_cmd;
    const Clock::time_point c0 = Clock::now();
    const control::TickStatus st = ctrl->tick(t, x, tau_cmd);
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - c0).count();
    solve_us.push_back(us);
    if (st == control::TickStatus::Fallback) ++r.fallback_ticks;

    // Score: the OCP's running cost at t, at the measured state and the full torque.
    iiwa14::VectorQ g;
    iiwa14::gravity(m.q, g);
    const iiwa14::VectorQ u = tau_cmd + g;
    const iiwa_solver::PickPlaceWeights w = iiwa_solver::pick_place_weights(pp, t, task.mpc.node_dt);
    costs.ee_position_weight = w.position_weight;
    costs.ee_position_target = w.target;
    costs.ee_velocity_weight = w.velocity_weight;
    iiwa_solver::VectorX xm;
    xm << m.q, m.v;
    const double lc = iiwa_solver::running_cost(model, costs, dt, xm, u);
    r.running_cost += lc;

    const double x1e = mpc ? (xm - mpc->last_tick().x1_pred).norm() : 0.0;
    x1_err_sum += x1e;
    for (int j = 0; j < 7; ++j) {
      const auto jj = static_cast<std::size_t>(j);
      const double ratio = std::abs(robot.v()(j)) / iiwa14::kVelocityLimit[jj];
      vel_ratio_sum += ratio;
      r.max_velocity_ratio = std::max(r.max_velocity_ratio, ratio);
      if (ratio >= 1.0) ++vel_hits;
      margin = std::min({margin, iiwa14::kUpperPositionLimit[jj] - robot.q()(j),
                         robot.q()(j) - iiwa14::kLowerPositionLimit[jj]});
    }

    iiwa14::Placement ee;
    iiwa14::ee_placement(robot.q(), ee);
    if (options.keep_log) {
      TickRecord rec{};
      rec.t = t;
      for (int j = 0; j < 7; ++j) {
        rec.q[j] = robot.q()(j);
        rec.v[j] = robot.v()(j);
        rec.tau_cmd[j] = tau_cmd(j);
        rec.tau[j] = u(j);
      }
      const Eigen::Vector3d target = tsid_target(t, &pp);
      for (int k = 0; k < 3; ++k) {
        rec.ee[k] = ee.translation(k);
        rec.target[k] = target(k);
      }
      rec.position_weight = w.position_weight;
      rec.x1_error = x1e;
      rec.solve_us = us;
      rec.running_cost = lc;
      rec.iterations = mpc ? mpc->last_tick().iterations : 0;
      rec.forward_passes = mpc ? mpc->last_tick().forward_passes : 0;
      rec.backward_passes = mpc ? mpc->last_tick().backward_passes : 0;
      rec.fallback = st == control::TickStatus::Fallback ? 1 : 0;
      r.log.push_back(rec);
    }

    const sim::SimStatus ss = robot.step(tau_cmd);
    if (ss == sim::SimStatus::NonFinite) {
      r.status = "error";
      r.error = "the simulation diverged at t = " + std::to_string(t);
      r.ticks = i + 1;
      break;
    }
    // Arrivals: the state after this tick's step is the one at t + dt.
    if (Arrival a; arrivals.update(static_cast<double>(i + 1) * dt, robot.q(), a)) r.arrivals.push_back(a);
  }
  const double n = static_cast<double>(std::max(r.ticks, 1L));
  r.tracking_error_mean = x1_err_sum / n;
  r.velocity_saturation = vel_ratio_sum / (7.0 * n);
  r.velocity_limit_hits = static_cast<double>(vel_hits) / (7.0 * n);
  r.joint_limit_margin = margin;
  r.solve_us = percentiles(std::move(solve_us));
  if (r.status == "ok" && r.fallback_ticks > 0) r.status = "fallback";
  return r;
}

}  // namespace closed_loop
