// Nonlinear MPC on the full dynamics, one FDDP solve per control tick (Kleff et al., ICRA 2021).
//
// The OCP (node step delta = node_dt, N nodes) is the paper's pick-and-place problem: state
// regularisation toward the posture q_ref (weights Q_q, Q_v), control regularisation around the
// gravity torque u - g(q) (weight R), the joint position/velocity barrier (weight B), and the
// task's end-effector position / velocity weights over time (task/task.hpp; the paper's eq. 12-16 are
// task/pick_place.hpp), written node by node (task_costs.hpp).
//
// Every tick is a real-time iteration (fddp.hpp), split at the command (controller.hpp):
//  feedback(t, x^)  measurement in -> command out, O(n m), no evaluation of the OCP:
//       x_s = x^ (closed loop, eq. 7-8) or x1* (open loop, eq. 5-6: the prepared trajectory's x_0,
//       the previous solution's prediction for this tick);
//       u*_0 = u_0 - k_0 - K_0 (x_s - x_0) with the gains of the last preparation (FddpSolver::
//       first_control; k_0, K_0 do not depend on x_s: with multiple shooting x_s only opens the gap f_0);
//       torque (gravity excluded: the robot adds g(q) itself, eq. 17-18):
//         closed loop  tau_cmd = u*_0 - g(q_g)                                   (eq. 18)
//         open loop    tau_cmd = u*_0 + Kp (q1* - q^) + Kd (v1* - v^) - g(q_g)   (eq. 17)
//       q_g is the configuration one control period ahead, q*(t + dt) = q_s + dt v*_1 with the plan's
//       velocity change, v*_1 ~ v_s + v_1 - v_0 (the integrator's q_1 = q_0 + delta v_1; GravityAt::Predicted,
//       as g(q1*) in eq. 18; in the open loop exactly x*(t + dt) of the plan), or the measured q
//       (GravityAt::Measured).
//  prepare()  after the command was sent, the rest of the iteration and the next one's first half:
//    1. the step: x0 <- x_s, the rollout of the prepared direction from it (its first control is u*_0;
//       FddpSolver::apply_direction; a line search unless full_step);
//    2. warm start for the next tick t + dt: the solution shifted by dt / delta of a node (interpolated,
//       FddpSolver::shift_warm_start(phi, ...)), its linearisation interpolated with it
//       (WarmStart::Interpolate) or recomputed (WarmStart::Exact); x0 <- the shifted x_0 (x1*);
//    3. the task's weights of node k at t + dt + k delta (task_costs.hpp);
//    4. max_iterations - 1 further FDDP iterations (default none);
//    5. derivatives and backward pass (FddpSolver::prepare_direction): k_0, K_0 for the next feedback.
//  Budget (iteration_cutoff_s > 0): the tick's compute, from the measurement on, is cut where it can be
//  once the budget has passed (between node derivatives, between backward nodes, before the line
//  search's extra trials; fddp.hpp). The next feedback then uses the best available policy: the
//  trajectory with the last complete feedback gains (no feedforward). Counted as a budget cut.
// Offset-free (MpcParams::observer.enabled, off by default): tau -= d, the joint-torque disturbance estimate
// (disturbance_observer.hpp; equivalent to the OCP with d as a constant torque in its dynamics and the
// control regularisation around g - d). The observer's update runs in prepare(), after the send, from the
// tick's measurement and the command applied over the last interval; feedback() only subtracts d.
// The command is (tau, g(q_g)) with tau = u*_0 (closed loop) or u*_0 + PD (open loop), so a robot that
// compensates gravity itself is sent tau - g(q_g) and a bus that carries the whole torque is sent tau.
// Bad input: a non-finite measurement gives TickStatus::Fallback for that tick (the caller's guard
// applies the damped hold; the solver is untouched and the preparation only moves the warm start on);
// a failed preparation (non-finite values, regularisation limit) or a non-finite torque gives Fallback
// at the next feedback, counted, and the preparation after it restarts cleanly from the quasi-static
// guess at the measured state. The robot is a parameter (any generated arm behind
// solver::RobotModel; generic over its joint count N, the names without N are the 7-joint ones). feedback() and prepare() allocate nothing; the solver's workspace is
// allocated once by the constructor.
#pragma once

#include <solver/fddp.hpp>
#include <solver/node_worker.hpp>
#include <task/task.hpp>
#include <chrono>
#include <cstdint>
#include <memory>

#include "control/controller.hpp"
#include "control/disturbance_observer.hpp"

namespace control {

namespace generic {

template <int N>
struct MpcParams {
  using VectorQ = solver::generic::VectorQ<N>;
  using VectorX = solver::generic::VectorX<N>;
  enum class Mode { ClosedLoop, OpenLoop };
  enum class GravityAt { Predicted, Measured };
  enum class WarmStart { Interpolate, Exact };

  Mode mode = Mode::ClosedLoop;
  int horizon = 30;         // N
  double node_dt = 0.03;    // delta (s)
  double control_dt = 1e-3; // s, the tick period (for x*(t + dt))
  int max_iterations = 1;   // FDDP iterations per tick
  double iteration_cutoff_s = 0; // the tick's compute budget from the measurement on (0: none); see above
  GravityAt gravity_at = GravityAt::Predicted;
  WarmStart warm_start = WarmStart::Interpolate;
  // Nodes whose dynamics the accepted rollout re-linearises exactly per tick (-1: all); the others keep
  // their (interpolated) linearisation. See SolverOptions::rollout_relinearise_nodes.
  int relinearise_nodes = -1;
  // Accept the full FDDP step every tick (real-time iteration, SolverOptions::accept_full_step) or run
  // Crocoddyl's line search.
  bool full_step = true;
  // Timing analysis only (tools/wcet/): the solver's phase timers (MpcTickInfo's phase times) and its
  // worst-path forcing (solver::WorstPath); both off on a robot.
  bool measure_phases = false;
  solver::WorstPath force;

  // Costs (running nodes x delta; the terminal node has the same state terms, unscaled).
  VectorQ q_ref = VectorQ::Zero();  // posture of the state regularisation (the start posture)
  double state_weight = 1.0;
  double q_weight = 1e-2;           // Q for positions
  double v_weight = 1e-1;           // Q for velocities
  double control_weight = 1e-2;     // R, around g(q)
  double limits_weight = 50.0;      // B, barrier on the URDF position and velocity limits
  VectorX state_lower = VectorX::Constant(-1e300);  // the barrier's box: (q_lower, -v_max)
  VectorX state_upper = VectorX::Constant(1e300);   // (q_upper, v_max)

  // Open-loop PD (joint space).
  VectorQ kp = VectorQ::Zero();
  VectorQ kd = VectorQ::Zero();

  // Offset-free MPC: the joint-torque disturbance estimate (disturbance_observer.hpp) subtracted from the
  // command (off by default: the command is then the nominal MPC's, bit for bit). Its control_dt is
  // this control_dt.
  DisturbanceObserverParams<N> observer;
};

// nullptr when valid, else the offending field (e.g. "horizon").
template <int N>
const char* validate(const MpcParams<N>& p) noexcept;

// The running node's cost terms of the OCP without the task's weights (set_task_costs writes those);
// also what closed-loop runs use to score every controller on the same running cost.
template <int N>
solver::generic::NodeCosts<N> mpc_running_costs(const MpcParams<N>& p) noexcept;

// What one tick did (for logs and reports; feedback() and prepare() fill it).
template <int N>
struct MpcTickInfo {
  using VectorQ = solver::generic::VectorQ<N>;
  using VectorX = solver::generic::VectorX<N>;
  solver::Status solver_status = solver::Status::NotInitialised;  // the first failure, else the last
  int iterations = 0;
  int forward_passes = 0;   // line-search trials (1 when the full step was accepted)
  int backward_passes = 0;  // > iterations when the regularisation had to be raised
  bool budget_cut = false;  // the budget cut this tick's preparation
  double feedback_s = 0.0;  // wall time of feedback()
  double prepare_s = 0.0;   // wall time of prepare()
  double solve_s = 0.0;     // feedback_s + prepare_s
  // With MpcParams::measure_phases, the preparation's solver phases in µs, summed over its solver calls:
  // derivative phases, backward passes, line searches, and the longest single rollout (one trial).
  double derivatives_us = 0.0;
  double backward_us = 0.0;
  double line_search_us = 0.0;
  double rollout_max_us = 0.0;
  double cost = 0.0;        // OCP cost of the trajectory after the step
  VectorX x1_pred = VectorX::Zero();  // x1*: the previous solution's prediction for this tick
  VectorQ u0 = VectorQ::Zero();  // u*_0 (gravity included)
  VectorQ tau = VectorQ::Zero(); // the whole torque the policy asks for (Command::tau)
  // With the disturbance observer: the estimate d subtracted from this tick's tau, and the status of
  // the observer's last update (in the previous preparation).
  VectorQ disturbance = VectorQ::Zero();
  ObserverStatus observer_status = ObserverStatus::Waiting;
};

}  // namespace generic

// Counted over the controller's life (init() resets them).
struct MpcStats {
  std::uint64_t ticks = 0;             // feedback() calls
  std::uint64_t fallback_ticks = 0;    // feedback() returned Fallback
  std::uint64_t budget_cuts = 0;       // preparations cut by the budget
  std::uint64_t prepare_failures = 0;  // preparations that failed (non-finite, regularisation limit)
  std::uint64_t restarts = 0;          // restarts from the quasi-static guess after a failure
  std::uint64_t worker_misses = 0;     // solver calls cut because the node worker missed its barrier
};

namespace generic {

template <int N>
class MpcController final : public Controller<N> {
 public:
  using VectorQ = solver::generic::VectorQ<N>;
  using VectorX = solver::generic::VectorX<N>;
  using JointState = generic::JointState<N>;
  using Command = generic::Command<N>;
  using MpcParams = generic::MpcParams<N>;
  using MpcTickInfo = generic::MpcTickInfo<N>;
  using FddpSolver = solver::generic::FddpSolver<N>;
  using DisturbanceObserver = generic::DisturbanceObserver<N>;
  // Allocates the solver for `robot` (kept by reference: it must outlive the controller) and the task it
  // pursues; throws std::invalid_argument for invalid parameters or no task.
  MpcController(const MpcParams& p, const solver::generic::RobotModel<N>& robot, std::shared_ptr<const task::Task> task);
  ~MpcController() override;

  const char* name() const noexcept override;
  // Builds the OCP at x0 and solves it to convergence (up to 100 iterations) so that the first tick
  // starts from a good warm start, as on the robot before the controller is switched on. The start-up
  // solve is not on the tick's clock and runs on the calling thread alone (a node worker is used from
  // the first tick on, so that a worker not yet scheduled, e.g. on a loaded machine, cannot fail it).
  bool init(const JointState& x0) override;
  TickStatus feedback(double t, const JointState& measured, Command& cmd) noexcept override;
  void prepare() noexcept override;
  bool last_budget_cut() const noexcept override { return info_.budget_cut; }
  // last_solver_status and mpc_stats {ticks, fallback_ticks, budget_cuts, prepare_failures, restarts};
  // with the observer, disturbance_observer {bandwidth, delay_ticks, updates, waiting, saturated,
  // non_finite, restarts, estimate}.
  void report(nlohmann::json& section) const override;

  const MpcTickInfo& last_tick() const noexcept { return info_; }
  const MpcStats& stats() const noexcept { return stats_; }
  // A second thread for the derivative phase's node loop (solver::FddpSolver::set_node_worker: the same
  // results bit for bit; it must outlive its use here; nullptr: one thread). false: refused.
  bool set_node_worker(solver::NodeWorker* worker) noexcept { return solver_->set_node_worker(worker); }
  // Test hook (fault injection): see FddpSolver::set_node_hook.
  void set_node_hook(typename FddpSolver::NodeHook hook, void* user) noexcept { solver_->set_node_hook(hook, user); }
  const FddpSolver& solver() const noexcept { return *solver_; }
  const MpcParams& params() const noexcept { return p_; }
  const DisturbanceObserver* observer() const noexcept { return observer_.get(); }
  const task::Task& task() const noexcept { return *task_; }

 private:
  bool solve_start(const JointState& x0);
  TickStatus fallback(solver::Status why, Command& cmd) noexcept;
  bool accept(solver::Status s) noexcept;   // false on a failure
  bool account(solver::Status s) noexcept;  // accept() after a solver phase, adding its work
  bool step() noexcept;
  bool warm_start_next(double t_next) noexcept;
  bool restart(double t_next) noexcept;
  void prepare_policy() noexcept;
  void observe() noexcept;

  MpcParams p_;
  const solver::generic::RobotModel<N>& robot_;
  std::shared_ptr<const task::Task> task_;
  std::unique_ptr<FddpSolver> solver_;
  std::unique_ptr<DisturbanceObserver> observer_;  // null when off
  MpcTickInfo info_;
  MpcStats stats_;
  // Between feedback() and prepare(): the tick's start, time and the state the step starts from.
  std::chrono::steady_clock::time_point tick_start_{};
  double t_ = 0.0;
  VectorX x_meas_ = VectorX::Zero();
  VectorX x_start_ = VectorX::Zero();
  bool measurement_ok_ = false;
  bool fed_back_ = false;    // feedback() ran since the last prepare()
  bool commanded_ = false;   // ... and returned Ok (its torque info_.tau was sent)
  VectorX x_pred_ = VectorX::Zero();  // the prepared x_0: x1* of the next tick
  bool policy_ok_ = false;   // a complete preparation since the last (re)start
  bool need_reset_ = false;  // the last preparation failed: restart at the next good measurement
};

}  // namespace generic

// The 7-joint names.
using MpcParams = generic::MpcParams<7>;
using MpcTickInfo = generic::MpcTickInfo<7>;
using MpcController = generic::MpcController<7>;
inline solver::NodeCosts mpc_running_costs(const MpcParams& p) noexcept { return generic::mpc_running_costs<7>(p); }
using generic::validate;

}  // namespace control
