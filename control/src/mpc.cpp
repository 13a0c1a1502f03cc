#include "control/mpc.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <vector>

#include "control/task_costs.hpp"

namespace control {

namespace {

using solver::Status;
using Clock = std::chrono::steady_clock;

bool finite_positive(double v) { return std::isfinite(v) && v > 0.0; }
bool finite_nonneg(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

namespace generic {

template <int N>
solver::generic::NodeCosts<N> mpc_running_costs(const MpcParams<N>& p) noexcept {
  solver::generic::NodeCosts<N> run;
  run.state_weight = p.state_weight;
  run.state_ref.template head<N>() = p.q_ref;
  run.state_ref.template tail<N>().setZero();
  run.state_activation.template head<N>().setConstant(p.q_weight);
  run.state_activation.template tail<N>().setConstant(p.v_weight);
  run.control_weight = p.control_weight;
  run.control_ref = solver::ControlReference::GravityQ;
  run.limits_weight = p.limits_weight;
  run.limits_lower = p.state_lower;
  run.limits_upper = p.state_upper;
  run.ee_velocity_pinocchio_dq = false;  // the exact derivative (Crocoddyl's is not, see costs.hpp)
  return run;
}

namespace {
// The OCP at x0 (the task's weights are written per tick by set_task_costs).
template <int N>
std::unique_ptr<solver::generic::OcpProblem<N>> make_problem(const MpcParams<N>& p, const solver::generic::VectorX<N>& x0) {
  auto ocp = std::make_unique<solver::generic::OcpProblem<N>>();
  ocp->N = p.horizon;
  ocp->dt = p.node_dt;
  ocp->x0 = x0;
  const solver::generic::NodeCosts<N> run = mpc_running_costs(p);
  solver::generic::NodeCosts<N> term = run;
  term.control_weight = 0.0;
  ocp->set_costs(run, term);
  return ocp;
}
}  // namespace

template <int N>
const char* validate(const MpcParams<N>& p) noexcept {
  if (p.horizon < 1 || p.horizon > solver::kMaxHorizon) return "horizon";
  if (!finite_positive(p.node_dt)) return "node_dt";
  if (!finite_positive(p.control_dt) || p.control_dt > p.node_dt) return "control_dt";
  if (p.max_iterations < 1) return "max_iterations";
  if (!finite_nonneg(p.iteration_cutoff_s)) return "iteration_cutoff_s";
  if (p.relinearise_nodes < -1) return "relinearise_nodes";
  if (!p.q_ref.allFinite()) return "q_ref";
  if (!finite_nonneg(p.state_weight)) return "state_weight";
  if (!finite_nonneg(p.q_weight)) return "q_weight";
  if (!finite_nonneg(p.v_weight)) return "v_weight";
  if (!finite_nonneg(p.control_weight)) return "control_weight";
  if (!finite_nonneg(p.limits_weight)) return "limits_weight";
  if (p.state_lower.hasNaN() || p.state_upper.hasNaN() || (p.state_lower.array() > p.state_upper.array()).any())
    return "state_limits";
  if (!p.kp.allFinite() || (p.kp.array() < 0.0).any()) return "kp";
  if (!p.kd.allFinite() || (p.kd.array() < 0.0).any()) return "kd";
  if (p.observer.enabled) {
    DisturbanceObserverParams<N> o = p.observer;
    o.control_dt = p.control_dt;
    if (validate(o)) return "disturbance_observer";
  }
  return nullptr;
}

template <int N>
MpcController<N>::MpcController(const MpcParams& p, const solver::generic::RobotModel<N>& robot,
                                std::shared_ptr<const task::Task> task)
    : p_(p), robot_(robot), task_(std::move(task)) {
  if (const char* bad = validate(p)) throw std::invalid_argument(std::string("MPC parameter '") + bad + "' is invalid");
  if (!task_) throw std::invalid_argument("the MPC needs a task");
  solver_ = std::make_unique<FddpSolver>(robot);
  if (p_.observer.enabled) {
    p_.observer.control_dt = p_.control_dt;
    observer_ = std::make_unique<DisturbanceObserver>(p_.observer, robot);
  }
}

template <int N>
MpcController<N>::~MpcController() = default;

template <int N>
const char* MpcController<N>::name() const noexcept {
  return p_.mode == MpcParams::Mode::ClosedLoop ? "cl" : "ol";
}

template <int N>
bool MpcController<N>::init(const JointState& x0) {
  solver::NodeWorker* const worker = solver_->node_worker();  // the start-up solve runs on one thread
  if (!solver_->set_node_worker(nullptr)) return false;        // a job it missed still runs
  const bool ok = solve_start(x0);
  return solver_->set_node_worker(worker) && ok;
}

template <int N>
bool MpcController<N>::solve_start(const JointState& x0) {
  if (!x0.q.allFinite() || !x0.v.allFinite()) return false;
  VectorX x;
  x << x0.q, x0.v;
  const auto ocp = make_problem(p_, x);
  solver::SolverOptions o;
  o.max_iterations = 100;
  solver_->clear_deadline();
  if (solver_->init(*ocp, o) != Status::Ok) return false;
  if (set_task_costs(*solver_, *task_, 0.0) != Status::Ok) return false;
  const Status s = solver_->solve(100);
  if (s == Status::NonFinite || s == Status::InvalidInput || s == Status::NotInitialised) return false;
  o.max_iterations = p_.max_iterations;
  o.rollout_relinearise_nodes = p_.warm_start == MpcParams::WarmStart::Exact || p_.relinearise_nodes >= p_.horizon
                                    ? -1
                                    : p_.relinearise_nodes;
  o.accept_full_step = p_.full_step;
  o.measure_phases = p_.measure_phases;
  o.force = p_.force;
  if (solver_->set_options(o) != Status::Ok) return false;
  // The first feedback's policy: the direction at the converged solution.
  if (solver_->prepare_direction() != Status::Ok) return false;
  info_ = MpcTickInfo{};
  info_.x1_pred = x;
  stats_ = MpcStats{};
  x_pred_ = x;
  x_start_ = x;
  x_meas_ = x;
  measurement_ok_ = false;
  commanded_ = false;
  policy_ok_ = true;
  need_reset_ = false;
  if (observer_) observer_->reset();
  return true;
}

template <int N>
void MpcController<N>::report(nlohmann::json& j) const {
  j["last_solver_status"] = solver::to_string(info_.solver_status);
  j["mpc_stats"] = {{"ticks", stats_.ticks}, {"fallback_ticks", stats_.fallback_ticks}, {"budget_cuts", stats_.budget_cuts},
                    {"prepare_failures", stats_.prepare_failures}, {"restarts", stats_.restarts},
                    {"worker_misses", stats_.worker_misses}};
  if (!observer_) return;
  const ObserverStats& o = observer_->stats();
  const VectorQ& d = observer_->estimate();
  j["disturbance_observer"] = {{"bandwidth", p_.observer.bandwidth}, {"delay_ticks", p_.observer.delay_ticks},
                               {"updates", o.updates}, {"waiting", o.waiting}, {"saturated", o.saturated},
                               {"non_finite", o.non_finite}, {"restarts", o.restarts},
                               {"estimate", std::vector<double>(d.data(), d.data() + d.size())}};
}

template <int N>
TickStatus MpcController<N>::fallback(solver::Status why, Command& cmd) noexcept {
  info_.solver_status = why;
  cmd.tau.setZero();
  cmd.gravity.setZero();
  info_.tau.setZero();
  ++stats_.fallback_ticks;
  commanded_ = false;
  info_.feedback_s = std::chrono::duration<double>(Clock::now() - tick_start_).count();
  return TickStatus::Fallback;
}

// The feedback phase: the prepared policy at the measured (closed loop) or predicted (open loop) state.
template <int N>
TickStatus MpcController<N>::feedback(double t, const JointState& measured, Command& cmd) noexcept {
  using namespace solver;
  tick_start_ = Clock::now();
  fed_back_ = true;
  ++stats_.ticks;
  info_.budget_cut = false;
  info_.prepare_s = 0.0;
  info_.x1_pred = x_pred_;
  measurement_ok_ = measured.q.allFinite() && measured.v.allFinite() && std::isfinite(t);
  if (!measurement_ok_) return fallback(Status::InvalidInput, cmd);
  t_ = t;
  x_meas_ << measured.q, measured.v;
  if (need_reset_ || !policy_ok_) return fallback(info_.solver_status, cmd);
  const FddpSolver& s = *solver_;
  x_start_ = p_.mode == MpcParams::Mode::ClosedLoop ? x_meas_ : x_pred_;
  VectorQ u0;
  s.first_control(x_start_, u0);
  info_.u0 = u0;

  // q(t + dt) = q_s + dt v_1 (the integrator: q_1 = q_0 + delta v_1), v_1 ~ v_s + (v_1 - v_0) of the plan.
  const auto xs = s.xs();
  const VectorQ qg = p_.gravity_at == MpcParams::GravityAt::Predicted
                         ? VectorQ(x_start_.template head<N>() + p_.control_dt * (x_start_.template tail<N>() + xs[1].template tail<N>() -
                                                                           xs[0].template tail<N>()))
                         : measured.q;
  robot_.gravity(qg, cmd.gravity);
  VectorQ tau = u0;
  if (p_.mode == MpcParams::Mode::OpenLoop) {
    tau += p_.kp.cwiseProduct(x_pred_.template head<N>() - measured.q) + p_.kd.cwiseProduct(x_pred_.template tail<N>() - measured.v);
  }
  if (observer_) {
    info_.disturbance = observer_->estimate();
    tau -= info_.disturbance;
  }
  if (!tau.allFinite() || !cmd.gravity.allFinite()) {
    need_reset_ = true;
    return fallback(Status::NonFinite, cmd);
  }
  info_.tau = tau;
  cmd.tau = tau;
  commanded_ = true;
  info_.feedback_s = std::chrono::duration<double>(Clock::now() - tick_start_).count();
  return TickStatus::Ok;
}

// The preparation phase (mpc.hpp): the step from x_s, the warm start and weights for t + dt, further
// iterations, the next policy; within the budget from the measurement on.
template <int N>
void MpcController<N>::prepare() noexcept {
  const Clock::time_point t0 = Clock::now();
  FddpSolver& s = *solver_;
  if (observer_) observe();
  if (!fed_back_) {  // the caller's guard kept the measurement from feedback(): no step this cycle
    tick_start_ = t0;
    measurement_ok_ = false;
    t_ += p_.control_dt;
    info_.budget_cut = false;
  }
  fed_back_ = false;
  if (p_.iteration_cutoff_s > 0.0)
    s.set_deadline(tick_start_ + std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(p_.iteration_cutoff_s)));
  else
    s.clear_deadline();
  info_.iterations = 0;
  info_.forward_passes = 0;
  info_.backward_passes = 0;
  if (p_.measure_phases) {
    info_.derivatives_us = info_.backward_us = info_.line_search_us = info_.rollout_max_us = 0.0;
  }
  const double t_next = t_ + p_.control_dt;
  bool ok = true;
  if (need_reset_) {
    ok = measurement_ok_ && restart(t_next);  // no usable measurement: wait for one
  } else {
    // Without a usable measurement there is no step: the warm start only moves on.
    if (measurement_ok_ && policy_ok_) ok = step();
    ok = ok && warm_start_next(t_next);
  }
  if (ok) prepare_policy();
  if (!ok && !(need_reset_ && !measurement_ok_)) {
    ++stats_.prepare_failures;
    need_reset_ = true;
    policy_ok_ = false;
  }
  s.clear_deadline();
  if (info_.budget_cut) ++stats_.budget_cuts;
  info_.prepare_s = std::chrono::duration<double>(Clock::now() - t0).count();
  info_.solve_s = info_.feedback_s + info_.prepare_s;
}

// The observer's update from this tick's measurement, then this tick's command; a tick without a known
// command (a fallback, the guard kept the measurement) restarts its differencing.
template <int N>
void MpcController<N>::observe() noexcept {
  if (fed_back_ && commanded_) {
    info_.observer_status = observer_->update(t_, x_meas_.template head<N>(), x_meas_.template tail<N>());
    observer_->record_command(info_.tau);
  } else {
    observer_->interrupt();
    info_.observer_status = ObserverStatus::Waiting;
  }
}

// Accounts the solver phase that just ran (its SolveInfo); false when it failed.
template <int N>
bool MpcController<N>::account(solver::Status st) noexcept {
  const solver::SolveInfo& i = solver_->info();
  info_.forward_passes += i.forward_passes;
  info_.backward_passes += i.backward_passes;
  info_.budget_cut = info_.budget_cut || i.budget_cut;
  if (i.worker_missed) ++stats_.worker_misses;
  if (p_.measure_phases) {
    info_.derivatives_us += i.derivatives_us;
    info_.backward_us += i.backward_us;
    info_.line_search_us += i.line_search_us;
    info_.rollout_max_us = std::max(info_.rollout_max_us, i.rollout_max_us);
  }
  return accept(st);
}

// false when a solver call failed (a budget cut, Timeout, is not a failure).
template <int N>
bool MpcController<N>::accept(solver::Status st) noexcept {
  using solver::Status;
  const bool failed = st == Status::NonFinite || st == Status::InvalidInput || st == Status::NotInitialised ||
                      st == Status::RegularisationLimit || st == Status::LineSearchFailed;
  info_.solver_status = st;
  return !failed;
}

// 1. x0 <- x_s and the prepared step from it.
template <int N>
bool MpcController<N>::step() noexcept {
  FddpSolver& s = *solver_;
  if (!accept(s.set_x0(x_start_))) return false;
  if (!account(s.apply_direction())) return false;
  ++info_.iterations;
  info_.cost = s.info().cost;
  return true;
}

// 2-4. The warm start for t_next: shift by dt / delta, x0 <- x1*, the weights, further iterations.
template <int N>
bool MpcController<N>::warm_start_next(double t_next) noexcept {
  FddpSolver& s = *solver_;
  const double phi = p_.control_dt / p_.node_dt;
  if (!accept(s.shift_warm_start(phi, p_.warm_start == MpcParams::WarmStart::Interpolate))) return false;
  x_pred_ = s.xs()[0];
  if (!accept(s.set_x0(x_pred_))) return false;
  if (!accept(set_task_costs(s, *task_, t_next))) return false;
  if (p_.max_iterations > 1 && !info_.budget_cut) {
    if (!account(s.solve(p_.max_iterations - 1))) return false;
    info_.iterations += s.info().iterations;
  }
  return true;
}

// After a failure: the quasi-static guess at the measured state, the weights for t_next.
template <int N>
bool MpcController<N>::restart(double t_next) noexcept {
  FddpSolver& s = *solver_;
  const VectorX& x = x_meas_;
  ++stats_.restarts;
  need_reset_ = false;
  x_pred_ = x;
  if (!accept(s.set_x0(x))) return false;
  s.set_quasi_static_guess();
  return accept(set_task_costs(s, *task_, t_next));
}

// 5. Derivatives and backward pass: the next feedback's k_0, K_0 (a budget cut keeps the last gains).
template <int N>
void MpcController<N>::prepare_policy() noexcept {
  FddpSolver& s = *solver_;
  const solver::Status st = s.prepare_direction();
  if (!account(st)) {
    ++stats_.prepare_failures;
    need_reset_ = true;
    policy_ok_ = false;
    return;
  }
  if (st == solver::Status::Ok) policy_ok_ = true;
}

#define CONTROL_MPC(n)                                                                         \
  template solver::generic::NodeCosts<n> mpc_running_costs<n>(const MpcParams<n>&) noexcept; \
  template const char* validate<n>(const MpcParams<n>&) noexcept;                            \
  template class MpcController<n>;
SOLVER_JOINT_COUNTS(CONTROL_MPC)
#undef CONTROL_MPC

}  // namespace generic

}  // namespace control
