#include "control/mpc.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace control {

namespace {

using iiwa_solver::Status;
using Clock = std::chrono::steady_clock;

bool finite_positive(double v) { return std::isfinite(v) && v > 0.0; }
bool finite_nonneg(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

iiwa_solver::NodeCosts mpc_running_costs(const MpcParams& p) noexcept {
  using namespace iiwa_solver;
  NodeCosts run;
  run.state_weight = p.state_weight;
  run.state_ref.head<kNq>() = p.q_ref;
  run.state_ref.tail<kNv>().setZero();
  run.state_activation.head<kNq>().setConstant(p.q_weight);
  run.state_activation.tail<kNv>().setConstant(p.v_weight);
  run.control_weight = p.control_weight;
  run.control_ref = ControlReference::GravityQ;
  run.limits_weight = p.limits_weight;
  run.limits_lower = p.state_lower;
  run.limits_upper = p.state_upper;
  run.ee_velocity_pinocchio_dq = false;  // the exact derivative (Crocoddyl's is not, see costs.hpp)
  return run;
}

namespace {
// The OCP of the pick-and-place task at x0 (task weights are written per tick by apply_pick_place).
std::unique_ptr<iiwa_solver::OcpProblem> make_problem(const MpcParams& p, const iiwa_solver::VectorX& x0) {
  using namespace iiwa_solver;
  auto ocp = std::make_unique<OcpProblem>();
  ocp->N = p.horizon;
  ocp->dt = p.node_dt;
  ocp->x0 = x0;
  const NodeCosts run = mpc_running_costs(p);
  NodeCosts term = run;
  term.control_weight = 0.0;
  ocp->set_costs(run, term);
  return ocp;
}
}  // namespace

const char* validate(const MpcParams& p) noexcept {
  if (p.horizon < 1 || p.horizon > iiwa_solver::kMaxHorizon) return "horizon";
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
  const iiwa_solver::PickPlaceParams& t = p.task;
  if (!t.target_a.allFinite()) return "target_a";
  if (!t.target_b.allFinite()) return "target_b";
  if (!finite_positive(t.cycle_period)) return "cycle_period";
  if (!finite_positive(t.alpha)) return "alpha";
  if (!std::isfinite(t.beta)) return "beta";
  if (!finite_nonneg(t.epsilon)) return "epsilon";
  if (!finite_nonneg(t.weight_scale)) return "weight_scale";
  if (!p.kp.allFinite() || (p.kp.array() < 0.0).any()) return "kp";
  if (!p.kd.allFinite() || (p.kd.array() < 0.0).any()) return "kd";
  return nullptr;
}

MpcController::MpcController(const MpcParams& p, const iiwa_solver::RobotModel& robot) : p_(p), robot_(robot) {
  if (const char* bad = validate(p)) throw std::invalid_argument(std::string("MPC parameter '") + bad + "' is invalid");
  solver_ = std::make_unique<iiwa_solver::FddpSolver>(robot);
}

MpcController::~MpcController() = default;

const char* MpcController::name() const noexcept {
  return p_.mode == MpcParams::Mode::ClosedLoop ? "cl" : "ol";
}

bool MpcController::init(const JointState& x0) {
  if (!x0.q.allFinite() || !x0.v.allFinite()) return false;
  iiwa_solver::VectorX x;
  x << x0.q, x0.v;
  const auto ocp = make_problem(p_, x);
  iiwa_solver::SolverOptions o;
  o.max_iterations = 100;
  if (solver_->init(*ocp, o) != Status::Ok) return false;
  if (iiwa_solver::apply_pick_place(*solver_, p_.task, 0.0) != Status::Ok) return false;
  const Status s = solver_->solve(100);
  if (s == Status::NonFinite || s == Status::InvalidInput || s == Status::NotInitialised) return false;
  o.max_iterations = p_.max_iterations;
  o.time_limit_s = p_.iteration_cutoff_s;
  o.rollout_relinearise_nodes = p_.warm_start == MpcParams::WarmStart::Exact || p_.relinearise_nodes >= p_.horizon
                                    ? -1
                                    : p_.relinearise_nodes;
  o.accept_full_step = p_.full_step;
  if (solver_->set_options(o) != Status::Ok) return false;
  info_ = MpcTickInfo{};
  info_.x1_pred = x;
  t_prev_ = 0.0;
  started_ = false;
  need_reset_ = false;
  return true;
}

TickStatus MpcController::fallback(iiwa_solver::Status why, Command& cmd) noexcept {
  info_.solver_status = why;
  cmd.tau.setZero();
  cmd.gravity.setZero();
  info_.tau.setZero();
  need_reset_ = true;
  return TickStatus::Fallback;
}

TickStatus MpcController::feedback(double t, const JointState& measured, Command& cmd) noexcept {
  using namespace iiwa_solver;
  const Clock::time_point t0 = Clock::now();
  if (!measured.q.allFinite() || !measured.v.allFinite() || !std::isfinite(t)) return fallback(Status::InvalidInput, cmd);
  FddpSolver& s = *solver_;
  VectorX x_meas;
  x_meas << measured.q, measured.v;

  // 1. Warm start shifted by the elapsed fraction of a node (or restarted after a fallback).
  if (need_reset_) {
    s.set_x0(x_meas);
    s.set_quasi_static_guess();
    need_reset_ = false;
  } else if (started_) {
    double phi = (t - t_prev_) / p_.node_dt;
    phi = phi < 0.0 ? 0.0 : (phi > 1.0 ? 1.0 : phi);
    s.shift_warm_start(phi, p_.warm_start == MpcParams::WarmStart::Interpolate);
  }
  info_.x1_pred = s.xs()[0];
  started_ = true;
  t_prev_ = t;

  // 2. Weights at t + k delta;  3. the initial state.
  Status st = apply_pick_place(s, p_.task, t);
  if (st == Status::Ok)
    st = s.set_x0(p_.mode == MpcParams::Mode::ClosedLoop ? x_meas : VectorX(info_.x1_pred));
  if (st != Status::Ok) return fallback(st, cmd);

  // 4. Solve from the shifted trajectory (infeasible: x0 moved).
  st = s.solve(p_.max_iterations);
  info_.solver_status = st;
  info_.iterations = s.info().iterations;
  info_.forward_passes = s.info().forward_passes;
  info_.backward_passes = s.info().backward_passes;
  info_.cost = s.info().cost;
  if (st == Status::NonFinite || st == Status::InvalidInput || st == Status::NotInitialised) return fallback(st, cmd);

  // 5. The policy at the first node. When no step was accepted the trajectory still starts at the
  //    warm start, so the last feedback gain maps the measured state onto it.
  const auto xs = s.xs();
  VectorU u0 = s.us()[0];
  const VectorX dx0 = s.problem().x0 - xs[0];
  if (dx0.lpNorm<Eigen::Infinity>() > 0.0) u0 -= s.feedback(0) * dx0;
  info_.u0 = u0;

  const double a = p_.control_dt / p_.node_dt;
  const VectorX x_next = (1.0 - a) * xs[0] + a * xs[1];  // x*(t + dt)
  const VectorQ qg = p_.gravity_at == MpcParams::GravityAt::Predicted ? VectorQ(x_next.head<kNq>()) : measured.q;
  robot_.gravity(qg, cmd.gravity);

  VectorQ tau = u0;
  if (p_.mode == MpcParams::Mode::OpenLoop) {
    tau += p_.kp.cwiseProduct(info_.x1_pred.head<kNq>() - measured.q) +
           p_.kd.cwiseProduct(info_.x1_pred.tail<kNv>() - measured.v);
  }
  if (!tau.allFinite() || !cmd.gravity.allFinite()) return fallback(Status::NonFinite, cmd);
  info_.tau = tau;
  cmd.tau = tau;
  info_.solve_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return TickStatus::Ok;
}

}  // namespace control
