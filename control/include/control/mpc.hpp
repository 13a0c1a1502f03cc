// Nonlinear MPC on the full dynamics, one FDDP solve per control tick (Kleff et al., ICRA 2021).
//
// The OCP (node step delta = node_dt, N nodes) is the paper's pick-and-place problem: state
// regularisation toward the posture q_ref (weights Q_q, Q_v), control regularisation around the
// gravity torque u - g(q) (weight R), the joint position/velocity barrier (weight B), and the
// time-varying end-effector position / velocity weights of eq. 12-16 (solver/pick_place.hpp).
//
// Every tick at time t (s since init):
//  1. warm start: the node grid moves with the tick, so the previous solution is shifted by the fraction
//     phi = (t - t_prev) / delta of a node (FddpSolver::shift_warm_start(phi, ...)): interpolated, not a
//     whole node every delta / dt ticks. The dynamics linearisation is interpolated with it
//     (WarmStart::Interpolate, refreshed by every accepted rollout) or recomputed (WarmStart::Exact).
//     After the shift, x_0 of the warm start is the previous solution's prediction for time t: x1*.
//  2. the cost weights are re-evaluated for node k at t + k delta;
//  3. x0 <- the measured state x^ (closed loop, eq. 7-8) or x1* (open loop, eq. 5-6);
//  4. max_iterations FDDP iterations (default 1); no new iteration starts once iteration_cutoff_s of
//     the tick has passed (anytime: the best accepted trajectory is used; a running iteration is not cut);
//  5. torque (gravity excluded: the robot adds g(q) itself, eq. 17-18):
//       closed loop  tau_cmd = u*_0 - g(q_g)                         (eq. 18)
//       open loop    tau_cmd = u*_0 + Kp (q1* - q^) + Kd (v1* - v^) - g(q_g)   (eq. 17)
//     u*_0 is the solution's first control (for the closed loop the optimal control at x^); q_g is the
//     solution's configuration one control period ahead, x*(t + dt) interpolated between x*_0 and x*_1
//     (GravityAt::Predicted, as g(q1*) in eq. 18), or the measured q (GravityAt::Measured).
// The command is (tau, g(q_g)) with tau = u*_0 (closed loop) or u*_0 + PD (open loop), so a robot that
// compensates gravity itself is sent tau - g(q_g) and a bus that carries the whole torque is sent tau.
// A non-finite measurement, a solver error or a non-finite torque gives TickStatus::Fallback (the
// caller's guard applies the damped hold); the next good tick resumes from a fresh quasi-static warm
// start. The robot is a parameter (any generated 7-DoF arm behind iiwa_solver::RobotModel).
// feedback() allocates nothing; the solver's workspace is allocated once by the constructor.
#pragma once

#include <iiwa_solver/fddp.hpp>
#include <iiwa_solver/pick_place.hpp>
#include <memory>

#include "control/controller.hpp"

namespace control {

struct MpcParams {
  enum class Mode { ClosedLoop, OpenLoop };
  enum class GravityAt { Predicted, Measured };
  enum class WarmStart { Interpolate, Exact };

  Mode mode = Mode::ClosedLoop;
  int horizon = 30;         // N
  double node_dt = 0.03;    // delta (s)
  double control_dt = 1e-3; // s, the tick period (for x*(t + dt))
  int max_iterations = 1;   // FDDP iterations per tick
  double iteration_cutoff_s = 0; // no new iteration starts after this much wall time of the tick (0: none)
  GravityAt gravity_at = GravityAt::Predicted;
  WarmStart warm_start = WarmStart::Interpolate;
  // Nodes whose dynamics the accepted rollout re-linearises exactly per tick (-1: all); the others keep
  // their (interpolated) linearisation. See SolverOptions::rollout_relinearise_nodes.
  int relinearise_nodes = -1;
  // Accept the full FDDP step every tick (real-time iteration, SolverOptions::accept_full_step) or run
  // Crocoddyl's line search.
  bool full_step = true;

  // Costs (running nodes x delta; the terminal node has the same state terms, unscaled).
  VectorQ q_ref = VectorQ::Zero();  // posture of the state regularisation (the start posture)
  double state_weight = 1.0;
  double q_weight = 1e-2;           // Q for positions
  double v_weight = 1e-1;           // Q for velocities
  double control_weight = 1e-2;     // R, around g(q)
  double limits_weight = 50.0;      // B, barrier on the URDF position and velocity limits
  iiwa_solver::VectorX state_lower = iiwa_solver::VectorX::Constant(-1e300);  // the barrier's box: (q_lower, -v_max)
  iiwa_solver::VectorX state_upper = iiwa_solver::VectorX::Constant(1e300);   // (q_upper, v_max)
  iiwa_solver::PickPlaceParams task;

  // Open-loop PD (joint space).
  VectorQ kp = VectorQ::Zero();
  VectorQ kd = VectorQ::Zero();
};

// nullptr when valid, else the offending field (e.g. "horizon").
const char* validate(const MpcParams& p) noexcept;

// The running node's cost terms of the OCP without the task weights (apply_pick_place sets those);
// also what closed-loop runs use to score every controller on the same running cost.
iiwa_solver::NodeCosts mpc_running_costs(const MpcParams& p) noexcept;

// What one tick did (for logs and reports; filled by every tick()).
struct MpcTickInfo {
  iiwa_solver::Status solver_status = iiwa_solver::Status::NotInitialised;
  int iterations = 0;
  int forward_passes = 0;   // line-search trials (1 when the full step was accepted)
  int backward_passes = 0;  // > iterations when the regularisation had to be raised
  double solve_s = 0.0;          // wall time of warm start + weights + solve + policy
  double cost = 0.0;             // OCP cost of the solution
  iiwa_solver::VectorX x1_pred = iiwa_solver::VectorX::Zero();  // x1*: the previous solution's prediction for this tick
  VectorQ u0 = VectorQ::Zero();  // u*_0 (gravity included)
  VectorQ tau = VectorQ::Zero(); // the whole torque the policy asks for (Command::tau)
};

class MpcController final : public Controller {
 public:
  // Allocates the solver for `robot` (kept by reference: it must outlive the controller); throws
  // std::invalid_argument for invalid parameters.
  MpcController(const MpcParams& p, const iiwa_solver::RobotModel& robot);
  ~MpcController() override;

  const char* name() const noexcept override;
  // Builds the OCP at x0 and solves it to convergence (up to 100 iterations) so that the first tick
  // starts from a good warm start, as on the robot before the controller is switched on.
  bool init(const JointState& x0) override;
  TickStatus feedback(double t, const JointState& measured, Command& cmd) noexcept override;

  const MpcTickInfo& last_tick() const noexcept { return info_; }
  const iiwa_solver::FddpSolver& solver() const noexcept { return *solver_; }
  const MpcParams& params() const noexcept { return p_; }

 private:
  TickStatus fallback(iiwa_solver::Status why, Command& cmd) noexcept;

  MpcParams p_;
  const iiwa_solver::RobotModel& robot_;
  std::unique_ptr<iiwa_solver::FddpSolver> solver_;
  MpcTickInfo info_;
  double t_prev_ = 0.0;
  bool started_ = false;
  bool need_reset_ = false;
};

}  // namespace control
