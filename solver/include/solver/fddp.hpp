// FDDP: feasibility-driven differential dynamic programming (Mastalli et al., "Crocoddyl: An Efficient
// and Versatile Framework for Multi-Contact Optimal Control", ICRA 2020), and box-FDDP (Mastalli et al.,
// "A Feasibility-Driven Approach to Control-Limited DDP", 2022) when the problem has torque limits.
// Statically sized (kMaxHorizon), allocation-free solve(); conventions and numbers follow Crocoddyl 3.0.1.
//
// Notation: trajectory (x_k, u_k), gaps  f_0 = x0 - x_0,  f_{k+1} = f(x_k, u_k) - x_{k+1}.
// One iteration, as the functions of fddp.cpp run it (Crocoddyl's names in brackets):
//
// compute_direction [computeDirection]: compute_derivatives (unless the trajectory is unchanged), then
//   backward_pass, raising mu until it succeeds (a failed pass at reg_max: RegularisationLimit), then
//   update_expected_improvement.
//
// compute_derivatives [calcDiff]: at (x_k, u_k) evaluate l_k and f(x_k, u_k), the gaps, and the
//   linearisation Fx = Phi + E A, Fu = E B, Lx, Lu, Lxx, Lxu, Luu (node.hpp). While the trajectory is
//   infeasible the gaps are recomputed; on the first iteration after it became feasible they are zeroed.
//   Dynamics linearisations kept from the last rollout are not recomputed, and a node at the same point
//   as the node before it (bitwise; the quasi-static guess) copies that node's linearisation.
//
// backward_pass [backwardPass]: Riccati recursion with gaps and regularisation mu (preg), from
//   terminal_value_function:   V_N,xx = l_N,xx + mu I,   V_N,x = l_N,x + V_N,xx f_N
//   then per node t = N-1 .. 0:
//   compute_action_value:
//     Q_xx = l_xx + Fx^T V'_xx Fx      Q_x = l_x + Fx^T V'_x
//     Q_xu = l_xu + Fx^T V'_xx Fu      Q_u = l_u + Fu^T V'_x
//     Q_uu = l_uu + Fu^T V'_xx Fu + mu I
//     Structure: with W = E^T V' E, G = Phi^T V' E and Z = G + A^T W / 2,
//     Fx^T V' Fx = Phi^T V' Phi + Z A + (Z A)^T,  Fx^T V' Fu = (G + A^T W) B,  Fu^T V' Fu = B^T W B;
//     Phi, E only scale and add blocks, so a node costs a few 16xNxN and 16x16xN products (N joints).
//   compute_gains [computeGains]: k = Q_uu^-1 Q_u,  K = Q_uu^-1 Q_ux  (Q_uu not positive definite: the
//     pass fails). compute_box_gains (box-FDDP, once the trajectory is feasible): the box-QP on Q_uu, Q_u
//     with bounds u_lb - u_k <= du <= u_ub - u_k (box_qp.hpp), k = -du*, K = Q_uu,ff^-1 Q_ux on the free
//     controls (zero rows for the clamped ones), and the clamped entries of Q_u zeroed.
//   update_value_function [computeValueFunction]:
//     V_xx = Q_xx - Q_xu K + mu I (symmetric),   V_x = Q_x - K^T Q_u + V_xx f_k
//     and the node's expected-improvement terms Q_u.k, k.Q_uu k, V_x.f_k, f_k.V_xx f_k.
//
// update_expected_improvement [updateExpectedImprovement]:
//   dg = sum_k Q_u.k - [infeasible] sum_{k=0..N} V_x,k . f_k
//   dq = -sum_k k.Q_uu k + [infeasible] sum_{k=0..N} f_k . V_xx,k f_k
//
// line_search: try_step for alpha = 1, 1/2, ..., 1/512 until one is accepted.
//   try_step [tryStep]: rollout(alpha) [forwardPass], the feasibility-driven rollout
//     x^_0 = x0 - (1 - alpha) f_0,  x^_{k+1} = f(x^_k, u^_k) - (1 - alpha) f_{k+1}   (gaps closed by
//     alpha; a plain rollout when feasible or alpha = 1),   u^_k = u_k - alpha k_k - K_k (x^_k - x_k),
//     with box-FDDP u^_k clamped to the bounds. Non-finite values (or >= 1e30) reject the trial.
//     expected_improvement [expectedImprovement]: dv = -[infeasible] sum_k f_k . V_xx,k (x_k - x^_k),
//     d1 = dg + dv, d2 = dq - 2 dv,  dVexp = alpha (d1 + alpha d2 / 2),  dV = J - J^.
//     Accept: if dVexp >= 0: |d1| < th_grad or dV > th_acceptstep dVexp; else dV > th_acceptnegstep dVexp.
//   After accepting, was_feasible = is_feasible and is_feasible |= (alpha == 1).
//   The alpha = 1 rollout may linearise the dynamics on the way (reuse_rollout_derivatives; see
//   rollout_linearises in fddp.cpp for when it pays).
//
// update_regularisation [increase/decreaseRegularization]: mu starts at reg_min; mu /= 10 (>= reg_min)
//   when alpha > th_stepdec; mu *= 10 (<= reg_max) when alpha <= th_stepinc; reaching reg_max there ends
//   the solve (LineSearchFailed).
//
// stopping test [stoppingCriteria]: stop = |d1 + d2/2| of the last trial; converged when was_feasible and
//   stop < th_stop. Iterations are counted like Crocoddyl: `iterations` is the 0-based index of the
//   iteration whose test passed (n + 1 backward passes were done), or max_iterations.
//
// Policy: u = u_k - k_k - K_k (x - x_k) around the returned trajectory (feedforward(), feedback(); in
// MPC u0 = u_0 - k_0 - K_0 (x^ - x_0), one 7x14 product). Note the sign: Crocoddyl's k, K are ours
// negated (u = u_k + k_k + K_k (x - x_k) in acados' and the notation).
//
// Real-time iteration (RTI; Diehl et al. 2005, acados' SQP_RTI), adapted to multiple-shooting FDDP. The
// gains k_0, K_0 do not depend on x0: x0 only enters the gap f_0, which reaches V_0,x after node 0's
// gains are computed. So one iteration splits into
//   prepare_direction()  derivatives + backward pass at the current trajectory (before the measurement);
//   first_control(x^)    u_0 = u_0 - k_0 - K_0 (x^ - x_0): the feedback phase, O(n m), no evaluation;
//   apply_direction()    after set_x0(x^): the line search of the prepared direction (the alpha = 1
//                        rollout from x^ starts with exactly first_control(x^)).
// direction_ready() says whether the active policy's k belongs to the current trajectory (set by a
// complete backward pass, cleared by an accepted step, a shift or a new warm start); when it does not,
// first_control() and apply_direction() use the feedback gains alone (k = 0): the best available policy
// after a budget cut.
//
// Deadline (set_deadline): once it has passed, the work is cut where it can be: before each node of the
// derivative phase and of the backward pass (the policy of the last complete pass stays active), before
// the line search's trials with alpha < 1, and in the alpha = 1 rollout the remaining nodes are not
// linearised (they keep their last linearisation, or are linearised by the next derivative phase, which
// the deadline cuts too). The call then returns Timeout and SolveInfo::budget_cut is set; the trajectory
// is the last accepted one. The overrun is at most one node's work (derivatives, backward or
// linearisation) plus, in a rollout, the values of the remaining nodes.
//
// Two threads (set_node_worker): the derivative phase's node loop is split between the calling thread and
// a node worker, with the same results bit for bit (solver/src/node_pass.hpp). A worker that has not
// finished by the deadline (plus 20 us; 1 ms without a deadline) cuts the call as above
// (SolveInfo::worker_missed); its nodes are not taken over.
//
// Deliberate differences from Crocoddyl 3.0.1 (same numbers on every reference problem):
//  - when every line-search trial is non-finite the solve stops with NonFinite (Crocoddyl raises the
//    regularisation and carries on); a non-finite warm start or derivative is NonFinite too;
//  - gains come from an LDL^T inverse of Quu instead of Eigen's LLT solves (rounding-level change);
//  - the box-QP (box_qp.hpp) stops a solve whose line search makes no progress (Crocoddyl repeats it to
//    its iteration limit, with the same result) and reuses H_ff^-1 while the clamped set is unchanged;
//  - optional (SolverOptions): the dynamics derivatives of the alpha = 1 rollout are kept
//    (reuse_rollout_derivatives, default on), and box-FDDP's QP warm start can be made sign-correct
//    (box_qp_crocoddyl_warm_start = false; the default, true, is Crocoddyl's behaviour).
// Real-time contract: solve(), the phase functions and the setters never allocate, throw, print or
// lock. Invalid input returns InvalidInput and changes nothing; a non-finite evaluation returns
// NonFinite and keeps the last accepted trajectory and the last complete policy (k, K are double
// buffered: a backward pass only becomes visible when it finishes).
#pragma once

#include <chrono>
#include <memory>
#include <span>

#include "solver/problem.hpp"

namespace solver {

// The line search's step lengths 1, 1/2, ..., 1/512: at most this many trial rollouts per line search.
inline constexpr int kLineSearchTrials = 10;

// Timing analysis only (tools/wcet/): drives the solver's data-dependent loops to their bounds, so that
// the worst path is measured rather than waited for. Off by default (each costs one test of a flag
// where its loop decides); never on a robot.
struct WorstPath {
  // Every line-search trial but the last (alpha = 1/512) is rejected: kLineSearchTrials rollouts, and the
  // next derivative phase re-linearises every node (a short step keeps no rollout linearisation).
  bool reject_trials = false;
  // Every backward pass does all its nodes and then fails while the regularisation can still be raised
  // below reg_max: a direction costs max_backward_passes() passes. The regularisation limit after the
  // line search is then not taken as the end of the solve (the longest real tick had its direction one
  // level lower, at the tick before), so each forced tick runs both loops to their bounds.
  bool max_regularisation = false;
  // Every box-QP (box-FDDP only) runs box_qp_max_iterations iterations, each refactorising and trying
  // all kBoxQpLineSearchTrials step lengths (box_qp.hpp: BoxQpOptions::force_max_iterations).
  bool box_qp_max_iterations = false;
  bool any() const noexcept { return reject_trials || max_regularisation || box_qp_max_iterations; }
};

struct SolverOptions {
  int max_iterations = 100;
  double stop_threshold = 1e-9;  // th_stop
  double time_limit_s = 0.0;     // wall-clock budget of one solve(); 0 = none
  double reg_min = 1e-9;         // also the initial regularisation
  double reg_max = 1e9;
  double reg_increase_factor = 10.0;
  double reg_decrease_factor = 10.0;
  double th_acceptstep = 0.1;
  double th_acceptnegstep = 2.0;
  double th_stepdec = 0.5;
  double th_stepinc = 0.01;
  double th_grad = 1e-12;
  int box_qp_max_iterations = 100;
  double box_qp_th_grad = 1e-5;
  double box_qp_th_acceptstep = 0.1;
  // Crocoddyl 3.0.1 warm-starts the box-QP of node k with +k_k of the previous backward pass although the
  // QP variable is du = -k (true, the default: the reference results). The QP always takes a Newton step
  // before its stopping test (box_qp.hpp), so the sign costs QP iterations, not a wrong step. false
  // warm-starts with -k_prev (fewer QP iterations near convergence; a different point within
  // box_qp_th_grad, hence not Crocoddyl's iterates).
  bool box_qp_crocoddyl_warm_start = true;
  // Compute the dynamics derivatives (ABA derivatives) in the alpha = 1 trial rollout instead of plain
  // ABA, and keep them with the trajectory: when the trial is accepted the next derivative phase only
  // evaluates the cost terms, and shift_warm_start() keeps them too (all but the last node). Same
  // numbers (to rounding: the next state then comes from the derivatives routine); an accepted full step
  // saves one ABA per node, a rejected one wastes the linearisation (ABA derivatives cost ~2.5 ABA). So
  // the rollout linearises only when the last accepted step was a full one (or accept_full_step), and
  // never in the iteration whose stopping test is known to pass (feasible, |dg + dq/2| < th_stop).
  bool reuse_rollout_derivatives = true;
  // With reuse_rollout_derivatives: how many nodes the alpha = 1 rollout re-linearises exactly, -1 = all.
  // k >= 0: a window of k nodes that moves by k every rollout (round robin) is re-linearised; every other
  // node keeps the dynamics linearisation it had (A, B: an inexact-Newton step, as real-time iteration
  // schemes do), while f(x, u), the gaps and the cost are always exact. For MPC, where consecutive
  // trajectories differ by a fraction of a node, this trades a slightly older Jacobian for ~1 us per
  // node and tick. The first derivative phase after init() / a new warm start is always exact.
  int rollout_relinearise_nodes = -1;
  // Real-time iteration: accept the alpha = 1 trial whenever it is finite (the line search only runs
  // when it is not). In MPC the warm start is already near the optimum, but the measured x0 opens a
  // gap f_0, and closing it usually raises the cost (an infeasible trajectory can be cheaper than any
  // feasible one): the Armijo test then rejects every step while the gap keeps growing tick after tick
  // (some ticks run all 10 trials, several times the compute, and apply a stale policy). With this flag
  // every tick costs exactly one backward and one forward pass (a deterministic WCET).
  bool accept_full_step = false;
  // Time the phases of solve() (SolveInfo: derivatives_us, backward_us, forward_us; two clock reads per
  // phase call). For benchmarks and tools; off by default.
  bool measure_phases = false;
  WorstPath force;  // timing analysis only (see WorstPath)
};
// nullptr when valid, else the offending field.
const char* validate_options(const SolverOptions& o) noexcept;
// The most backward passes one direction can take: one per regularisation value below reg_max that
// compute_direction reaches from reg_min (mu *= reg_increase_factor after each failed pass; reaching
// reg_max ends it with RegularisationLimit). 18 for the defaults (1e-9 .. 1e8).
int max_backward_passes(const SolverOptions& o) noexcept;

struct SolveInfo {
  Status status = Status::NotInitialised;
  int iterations = 0;      // Crocoddyl's solver.iter
  double cost = 0.0;       // total cost of the returned trajectory
  double stop = 0.0;       // last stopping value |d1 + d2/2|
  double preg = 0.0;       // regularisation at the end
  double steplength = 0.0; // last step length tried
  bool is_feasible = false;
  double gap_norm = 0.0;   // max |f_k|_inf at the last derivative evaluation
  // Work of the last solve(): passes, and the dynamics linearisations (ABA derivatives, in the derivative
  // phase or in a rollout; at most N per pass).
  int backward_passes = 0;
  int forward_passes = 0;    // line-search trials (rollouts)
  int derivative_passes = 0; // compute_derivatives() calls, the one at the warm start included
  int linearised_nodes = 0;
  // Wall time of each phase in µs, summed over the solve (only with SolverOptions::measure_phases):
  // derivatives (compute_derivatives), backward (backward passes, box-QPs included), forward (rollouts,
  // the linearisations done there included). The rest of solve() is bookkeeping.
  double derivatives_us = 0.0;
  double backward_us = 0.0;
  double forward_us = 0.0;
  double line_search_us = 0.0;  // the line search (its rollouts and acceptance tests)
  double rollout_max_us = 0.0;  // the longest single rollout (one line-search trial)
  bool budget_cut = false;   // the deadline (set_deadline) cut the last call short
  bool worker_missed = false;  // the node worker missed its barrier: the call was cut (node_pass.hpp)
};

struct IterationRecord {
  double cost_before;  // cost of the trajectory the iteration started from
  double cost;         // cost after the iteration (accepted trial or unchanged)
  double gap_norm;     // max |f_k|_inf of the starting trajectory (0 if it was feasible)
  double steplength;
  double dV, dV_expected;
  double preg;         // regularisation used by the backward pass
  double stop;
  bool accepted;
  bool was_feasible;
};
inline constexpr int kMaxLoggedIterations = 512;

class NodeWorker;

namespace generic {

template <int Nq>
struct FddpWorkspace;

template <int Nq>
class FddpSolver {
 public:
  explicit FddpSolver(const RobotModel<Nq>& robot);  // allocates the whole workspace (once)
  ~FddpSolver();
  FddpSolver(const FddpSolver&) = delete;
  FddpSolver& operator=(const FddpSolver&) = delete;

  // Validates and copies the problem; resolves 'gravity_q0' references; sets the quasi-static guess.
  Status init(const OcpProblem<Nq>& problem, const SolverOptions& options = {}) noexcept;
  Status set_options(const SolverOptions& options) noexcept;

  // --- Updates between solves (validated; no allocation).
  Status set_x0(const VectorX<Nq>& x0) noexcept;
  Status set_node_costs(int k, const NodeCosts<Nq>& costs) noexcept;  // k in [0, N]
  Status set_ee_position(int k, double weight, const Vector3& target) noexcept;
  Status set_ee_velocity_weight(int k, double weight) noexcept;

  // --- Solving.
  // From the warm start (xs: N+1 states, us: N controls), Crocoddyl's solve(xs, us, maxiter, is_feasible).
  // max_iterations < 0: the options' value.
  Status solve(std::span<const VectorX<Nq>> xs, std::span<const VectorU<Nq>> us, bool is_feasible,
               int max_iterations = -1) noexcept;
  // From the current trajectory, as infeasible (e.g. after set_x0 in MPC).
  Status solve(int max_iterations = -1) noexcept;
  // xs = x0 repeated, us = g(q0) repeated (the reference files' 'quasi_static' guess).
  void set_quasi_static_guess() noexcept;
  // MPC warm start: x_k <- x_{k+1}, u_k <- u_{k+1}, the last node repeated.
  void shift_warm_start() noexcept;
  // MPC warm start by a fraction phi in [0, 1] of a node (the node grid moves with the control tick):
  //   x_k <- x_k + phi (x_{k+1} - x_k)  (k < N),   u_k <- u_k + phi (u_{k+1} - u_k)  (k < N - 1),
  // x_N and u_{N-1} held. With keep_linearisation the dynamics linearisation (A, B) and f(x_k, u_k) of
  // nodes 0..N-2 are interpolated the same way: a first-order approximation at the interpolated point
  // (the gaps it implies are the interpolated gaps), and so are the robot quantities the cost terms read
  // (end-effector position, Jacobian, velocity partials, g and dg/dq) where both nodes' are those of their
  // points (otherwise the cost linearisation computes them exactly); replaced by the exact values as soon as a rollout
  // (alpha = 1 with reuse_rollout_derivatives) or compute_derivatives() re-linearises the node; node
  // N - 1, and any node whose neighbour had no valid linearisation, is re-linearised exactly. Without
  // keep_linearisation every node is re-linearised exactly at the next derivative phase.
  // phi = 1 with keep_linearisation differs from shift_warm_start() only in re-linearising node N - 1.
  Status shift_warm_start(double phi, bool keep_linearisation) noexcept;
  // --- Real-time iteration (see above). prepare_direction: Ok, Timeout (budget cut: no new policy),
  // NonFinite, RegularisationLimit. apply_direction: Ok (a step was accepted), MaxIterations (none was,
  // the regularisation was raised), Timeout (cut before the extra trials), NonFinite (every trial),
  // LineSearchFailed (regularisation at its maximum).
  Status prepare_direction() noexcept;
  bool direction_ready() const noexcept;
  void first_control(const VectorX<Nq>& x, VectorU<Nq>& u) const noexcept;  // the policy at node 0
  Status apply_direction() noexcept;

  // --- Deadline of the work in progress (steady_clock); cleared by clear_deadline().
  void set_deadline(std::chrono::steady_clock::time_point t) noexcept;
  void clear_deadline() noexcept;
  // Test hook (fault injection: a slow node): called with the node index before a node's dynamics are
  // linearised (derivative phase or rollout). nullptr removes it. Not for production use.
  using NodeHook = void (*)(int node, void* user) noexcept;
  void set_node_hook(NodeHook hook, void* user) noexcept;

  // --- A second thread for the derivative phase's node loop (node_worker.hpp; nullptr: one thread, the
  // default). The worker must be running; the results are bit for bit those of one thread. While the
  // worker still runs a job whose barrier it missed, every call that touches the nodes is refused:
  // Status calls return Timeout, info() says budget_cut, void calls do nothing. false: refused (busy, or
  // a worker that is not running).
  bool set_node_worker(NodeWorker* worker) noexcept;
  NodeWorker* node_worker() const noexcept;  // the one set (nullptr: one thread)
  bool node_worker_idle() const noexcept;

  // Forget the dynamics derivatives kept from the last rollout (call it when the RobotModel's behaviour
  // changed); the next derivative phase recomputes them.
  void invalidate_linearisation() noexcept;

  // --- Results.
  int horizon() const noexcept;
  const OcpProblem<Nq>& problem() const noexcept;
  const SolverOptions& options() const noexcept;
  const SolveInfo& info() const noexcept;
  std::span<const VectorX<Nq>> xs() const noexcept;
  std::span<const VectorU<Nq>> us() const noexcept;
  const VectorU<Nq>& feedforward(int k) const noexcept;  // k_k
  MatrixUX<Nq> feedback(int k) const noexcept;           // K_k (N x 2N)
  VectorX<Nq> gap(int k) const noexcept;                 // f_k from the last derivative evaluation
  std::span<const IterationRecord> iteration_log() const noexcept;  // records of the last solve()
  // The last line-search trial (forward_pass output), for tests and diagnostics.
  std::span<const VectorX<Nq>> trial_xs() const noexcept;
  std::span<const VectorU<Nq>> trial_us() const noexcept;

  // --- The phases (public for benchmarks and tests; solve() composes them).
  // Cost of the current trajectory (values only: dynamics and costs per node).
  double calc() noexcept;
  // Values, gaps and linearisation at the current trajectory; false on a non-finite result.
  bool compute_derivatives() noexcept;
  // Riccati pass with the current regularisation (the policy and the expected-improvement terms; the
  // solve loop then sums them); false if Quu was not positive definite or a value non-finite.
  bool backward_pass() noexcept;
  // Trial rollout with step length alpha into the trial buffers (alpha = 1 linearises the dynamics when
  // reuse_rollout_derivatives is on); false if it became non-finite. The trial cost in *cost_try.
  bool forward_pass(double alpha, double* cost_try = nullptr) noexcept;

 private:
  struct ActionValue;
  struct Trial;

  bool initialised_ = false;
  const RobotModel<Nq>& robot_;
  std::unique_ptr<FddpWorkspace<Nq>> ws_;

  // The solve loop (fddp.cpp), in the order an iteration runs it.
  Status run(int max_iterations) noexcept;
  void begin_solve() noexcept;
  Status finish(Status s, int iterations) noexcept;
  Status compute_direction(bool recalc) noexcept;
  void update_gaps() noexcept;
  bool terminal_value_function(MatrixP& V, VectorP& v) noexcept;
  void compute_action_value(int t, const MatrixP& P, const VectorP& p, ActionValue& Q) noexcept;
  bool compute_gains(int t, const ActionValue& Q) noexcept;
  bool compute_box_gains(int t, const ActionValue& Q) noexcept;
  bool update_value_function(int t, ActionValue& Q, const MatrixP& P, MatrixP& V, VectorP& v) noexcept;
  void update_expected_improvement() noexcept;
  Trial line_search(int& non_finite) noexcept;
  bool rollout_linearises() const noexcept;
  Trial try_step(double alpha, bool linearise) noexcept;
  bool rollout(double alpha, bool linearise) noexcept;
  void close_gap(int t, double alpha, VectorX<Nq>& x) const noexcept;
  void trial_point(int t, double alpha, const VectorX<Nq>& xnext) noexcept;
  double trial_node(int t, bool exact, bool keep) noexcept;
  void expected_improvement(double& d1, double& d2) const noexcept;
  void accept_trial() noexcept;
  bool update_regularisation() noexcept;
  void increase_regularisation() noexcept;
  void decrease_regularisation() noexcept;
  // Set-up (fddp_setup.cpp).
  void resolve_references(NodeCosts<Nq>& c) const noexcept;
  bool worker_busy() noexcept;
};

}  // namespace generic

// The 7-joint robot.
using FddpSolver = generic::FddpSolver<7>;

}  // namespace solver
