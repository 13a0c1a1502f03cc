// FDDP / box-FDDP: the solve loop and one function per phase, in the order an iteration runs them (the
// maths in fddp.hpp; set-up, updates, shifts and results in fddp_setup.cpp):
//   solve -> run -> compute_direction (compute_derivatives, backward_pass, update_expected_improvement)
//               -> line_search (try_step -> rollout, expected_improvement) -> regularisation, stop test
//   backward_pass = terminal value function, then per node compute_action_value, compute_gains
//                   (compute_box_gains), update_value_function.
#include <algorithm>
#include <chrono>
#include <cmath>

#include "fddp_workspace.hpp"
#include "node_pass.hpp"

namespace solver::generic {

using detail::bounded;
using detail::kAlphas;
using detail::kHuge;
using detail::kNumAlphas;

namespace {

using Clock = std::chrono::steady_clock;

template <int Nq>
inline void add_to_diagonal(MatrixP& M, double mu) noexcept {
  M.diagonal().template head<kNq<Nq>>().array() += mu;
  M.diagonal().template segment<kNv<Nq>>(kVOff).array() += mu;
}

// Crocoddyl's raiseIfNaN on a value function: NaN/Inf anywhere (through the sum) or a diagonal / gradient
// entry beyond 1e30 fails.
inline bool bounded_value(double Vsum, const MatrixP& V, const VectorP& v) noexcept {
  if (!std::isfinite(Vsum) || !detail::all_bounded<kNp>(v.data(), kHuge)) return false;
  const VectorP d = V.diagonal();
  return detail::all_bounded<kNp>(d.data(), kHuge);
}

// Adds the wall time of its scope to `sink` (µs) when enabled (SolverOptions::measure_phases), and keeps
// the longest single scope in `longest` when given.
class PhaseTimer {
 public:
  PhaseTimer(bool enabled, double& sink, double* longest = nullptr) noexcept
      : sink_(enabled ? &sink : nullptr), longest_(longest) {
    if (sink_ != nullptr) t0_ = Clock::now();
  }
  ~PhaseTimer() {
    if (sink_ == nullptr) return;
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0_).count();
    *sink_ += us;
    if (longest_ != nullptr && us > *longest_) *longest_ = us;
  }
  PhaseTimer(const PhaseTimer&) = delete;
  PhaseTimer& operator=(const PhaseTimer&) = delete;

 private:
  double* sink_;
  double* longest_;
  Clock::time_point t0_{};
};

// WorstPath::max_regularisation: whether a failed pass would still leave a value below reg_max to retry at.
inline bool regularisation_can_rise(double mu, const SolverOptions& o) noexcept {
  return std::min(mu * o.reg_increase_factor, o.reg_max) < o.reg_max;
}

// While infeasible: the gradient at the end of the gap, V_x += V_xx f, and the gap's expected-improvement
// terms V_x . f, f . V_xx f (Vf = V_xx f is kept for the line search). A closed gap (f = 0, as at most nodes
// of a shifted warm start) adds nothing.
inline void add_gap_terms(const VectorP& f, const MatrixP& V, VectorP& Vf, VectorP& v, ImprovementTerms& e) noexcept {
  if ((f.array() == 0.0).all()) {
    Vf.setZero();
    e.Vx_f = 0.0;
    e.f_Vxx_f = 0.0;
    return;
  }
  Vf.noalias() = V.lazyProduct(f);
  v += Vf;
  e.Vx_f = v.dot(f);
  e.f_Vxx_f = f.dot(Vf);
}

}  // namespace

// The action-value function of one node (Q_u lives in the workspace: box-FDDP edits it). R starts as
// Z A (fddp.hpp), the part of Fx^T V' Fx that does not depend on the gains.
template <int Nq>
struct FddpSolver<Nq>::ActionValue {
  VectorP Qx;
  MatrixPU<Nq> Qxu;
  MatrixU<Nq> Quu;
  MatrixP R;
  detail::Ldlt<Nq> f;       // Q_uu = L D L^T (FDDP's gains; not for box-FDDP's)
  bool factorised = false;  // Q_uu positive definite and f computed
};

// What try_step() found for one step length.
template <int Nq>
struct FddpSolver<Nq>::Trial {
  bool finite = false;
  bool accepted = false;
  double dV = 0.0, d1 = 0.0, d2 = 0.0, dVexp = 0.0;
};

// ================================================================================================
// The solve loop (Crocoddyl's SolverFDDP::solve)
// ================================================================================================

template <int Nq>
Status FddpSolver<Nq>::solve(std::span<const VectorX<Nq>> xs, std::span<const VectorU<Nq>> us, bool is_feasible,
                         int max_iterations) noexcept {
  if (worker_busy()) return Status::Timeout;
  if (!initialised_) return Status::NotInitialised;
  FddpWorkspace<Nq>& w = *ws_;
  const int N = w.problem.N;
  if (static_cast<int>(xs.size()) != N + 1 || static_cast<int>(us.size()) != N) return Status::InvalidInput;
  for (const VectorX<Nq>& x : xs)
    if (!x.allFinite()) return Status::InvalidInput;
  for (const VectorU<Nq>& u : us)
    if (!u.allFinite()) return Status::InvalidInput;
  if (max_iterations < -1) return Status::InvalidInput;
  // Copy into the trial buffers and make them current; swap back if the warm start does not evaluate.
  const int prev = w.cur;
  const bool prev_feasible = w.is_feasible;
  const int next = 1 - prev;
  for (int k = 0; k <= N; ++k) w.xs[next][static_cast<std::size_t>(k)] = xs[static_cast<std::size_t>(k)];
  for (int k = 0; k < N; ++k) w.us[next][static_cast<std::size_t>(k)] = us[static_cast<std::size_t>(k)];
  w.dyn_valid[next].fill(false);
  w.cur = next;
  w.direction_ready = false;
  w.is_feasible = is_feasible;
  w.was_feasible = false;
  w.full_step_accepted = true;
  begin_solve();
  if (!compute_derivatives()) {
    w.cur = prev;
    w.is_feasible = prev_feasible;
    return finish(w.cut ? Status::Timeout : Status::NonFinite, 0);
  }
  return run(max_iterations);
}

template <int Nq>
Status FddpSolver<Nq>::solve(int max_iterations) noexcept {
  if (worker_busy()) return Status::Timeout;
  if (!initialised_) return Status::NotInitialised;
  if (max_iterations < -1) return Status::InvalidInput;
  FddpWorkspace<Nq>& w = *ws_;
  w.is_feasible = false;
  w.was_feasible = false;
  begin_solve();
  if (!compute_derivatives()) return finish(w.cut ? Status::Timeout : Status::NonFinite, 0);
  return run(max_iterations);
}

// ================================================================================================
// Real-time iteration (fddp.hpp): the preparation, then, after set_x0(x^), the step
// ================================================================================================

// Derivatives and backward pass at the current trajectory, as the first half of an iteration of
// solve() from it (infeasible, mu from reg_min).
template <int Nq>
Status FddpSolver<Nq>::prepare_direction() noexcept {
  if (worker_busy()) return Status::Timeout;
  if (!initialised_) return Status::NotInitialised;
  FddpWorkspace<Nq>& w = *ws_;
  w.is_feasible = false;
  w.was_feasible = false;
  w.direction_ready = false;
  begin_solve();
  w.preg = w.options.reg_min;
  if (!compute_derivatives()) return finish(w.cut ? Status::Timeout : Status::NonFinite, 0);
  return finish(compute_direction(false), 0);
}

// The second half: the line search of the prepared direction from the current x0 (with
// accept_full_step the alpha = 1 rollout whenever it is finite), then the regularisation update. Without
// a prepared direction: the rollout of the feedback policy alone (k = 0), accepted when finite.
template <int Nq>
Status FddpSolver<Nq>::apply_direction() noexcept {
  if (worker_busy()) return Status::Timeout;
  if (!initialised_) return Status::NotInitialised;
  FddpWorkspace<Nq>& w = *ws_;
  begin_solve();
  if (!w.direction_ready) {
    ++w.info.forward_passes;
    w.steplength = 1.0;
    if (!rollout(1.0, rollout_linearises())) return finish(Status::NonFinite, 0);
    accept_trial();
    return finish(Status::Ok, 1);
  }
  int non_finite = 0;
  const Trial t = line_search(non_finite);
  if (non_finite == kNumAlphas) return finish(Status::NonFinite, 0);
  const bool regularisation_ok = update_regularisation();
  w.stop = std::abs(t.d1 + 0.5 * t.d2);
  if (w.cut && !t.accepted) return finish(Status::Timeout, 1);
  if (!regularisation_ok) return finish(Status::LineSearchFailed, 1);
  return finish(t.accepted ? Status::Ok : Status::MaxIterations, 1);
}

// Iterations, after compute_derivatives() at the starting trajectory succeeded.
template <int Nq>
Status FddpSolver<Nq>::run(int max_iterations) noexcept {
  FddpWorkspace<Nq>& w = *ws_;
  const SolverOptions& o = w.options;
  const int max_iter = max_iterations < 0 ? o.max_iterations : max_iterations;
  const Clock::time_point t0 = Clock::now();
  w.preg = o.reg_min;
  bool recalc = false;  // the derivatives at the starting trajectory are already there
  for (int iter = 0; iter < max_iter; ++iter) {
    if (const Status s = compute_direction(recalc); s != Status::Ok) return finish(s, iter);
    const double cost_before = w.cost;
    const double gap_before = w.is_feasible ? 0.0 : w.gap_norm;
    const double preg_used = w.preg;
    int non_finite = 0;
    const Trial t = line_search(non_finite);
    if (non_finite == kNumAlphas) return finish(Status::NonFinite, iter);
    if (w.cut && !t.accepted) return finish(Status::Timeout, iter + 1);
    recalc = t.accepted;
    if (!update_regularisation()) return finish(Status::LineSearchFailed, iter);
    w.stop = std::abs(t.d1 + 0.5 * t.d2);
    if (w.log_size < kMaxLoggedIterations) {
      w.log[static_cast<std::size_t>(w.log_size++)] = {cost_before, w.cost,    gap_before, w.steplength, t.dV,
                                                       t.dVexp,     preg_used, w.stop,     t.accepted,   w.was_feasible};
    }
    if (w.was_feasible && w.stop < o.stop_threshold) return finish(Status::Converged, iter);
    if (w.cut || (o.time_limit_s > 0.0 && std::chrono::duration<double>(Clock::now() - t0).count() > o.time_limit_s))
      return finish(Status::Timeout, iter + 1);
  }
  return finish(Status::MaxIterations, max_iter);
}

template <int Nq>
void FddpSolver<Nq>::begin_solve() noexcept {
  FddpWorkspace<Nq>& w = *ws_;
  w.stop = 0.0;
  w.steplength = 0.0;
  w.log_size = 0;
  w.info.backward_passes = 0;
  w.info.forward_passes = 0;
  w.info.derivative_passes = 0;
  w.info.linearised_nodes = 0;
  w.info.derivatives_us = 0.0;
  w.info.backward_us = 0.0;
  w.info.forward_us = 0.0;
  w.info.line_search_us = 0.0;
  w.info.rollout_max_us = 0.0;
  w.info.budget_cut = false;
  w.info.worker_missed = false;
  w.cut = false;
}

template <int Nq>
Status FddpSolver<Nq>::finish(Status s, int iterations) noexcept {
  FddpWorkspace<Nq>& w = *ws_;
  w.info.status = s;
  w.info.iterations = iterations;
  w.info.cost = w.cost;
  w.info.stop = w.stop;
  w.info.preg = w.preg;
  w.info.steplength = w.steplength;
  w.info.is_feasible = w.is_feasible;
  w.info.gap_norm = w.gap_norm;
  return s;
}

// computeDirection: derivatives (unless current), then the backward pass, raising the regularisation
// until it succeeds (a pass cut by the deadline is not retried: Timeout).
template <int Nq>
Status FddpSolver<Nq>::compute_direction(bool recalc) noexcept {
  FddpWorkspace<Nq>& w = *ws_;
  w.direction_ready = false;
  while (true) {
    if (recalc && !compute_derivatives()) return w.cut ? Status::Timeout : Status::NonFinite;
    ++w.info.backward_passes;
    if (backward_pass()) break;
    if (w.cut) return Status::Timeout;
    recalc = false;
    increase_regularisation();
    if (w.preg == w.options.reg_max) return Status::RegularisationLimit;
  }
  update_expected_improvement();
  w.direction_ready = true;
  return Status::Ok;
}

// The step lengths 1, 1/2, ..., 1/512 until one is accepted. Returns the last finite trial (or an empty
// one) and counts the non-finite trials.
template <int Nq>
typename FddpSolver<Nq>::Trial FddpSolver<Nq>::line_search(int& non_finite) noexcept {
  FddpWorkspace<Nq>& w = *ws_;
  PhaseTimer timer(w.options.measure_phases, w.info.line_search_us);
  const bool linearise = rollout_linearises();
  Trial last;
  for (double alpha : kAlphas) {
    if (alpha != 1.0 && detail::past_deadline(w)) break;  // budget cut before the extra trials
    w.steplength = alpha;
    const Trial t = try_step(alpha, linearise && alpha == 1.0);
    if (!t.finite) {
      ++non_finite;
      continue;
    }
    last = t;
    if (t.accepted) {
      accept_trial();
      break;
    }
  }
  return last;
}

// Whether the alpha = 1 trial linearises the dynamics for the next iteration (reuse_rollout_derivatives):
// not when this iteration ends the solve (feasible and |dg + dq/2| < th_stop: the stopping value is known
// before the rollout), and, unless every full step is accepted (accept_full_step) or the rollout is what
// refreshes the linearisation (rollout_relinearise_nodes), only when the last accepted step was a full one:
// a rejected full step wastes the linearisation (box_public.json's box-n30: the full step is rejected in
// 25 of 38 iterations; 1141 linearisations per solve instead of 1651).
template <int Nq>
bool FddpSolver<Nq>::rollout_linearises() const noexcept {
  const FddpWorkspace<Nq>& w = *ws_;
  const SolverOptions& o = w.options;
  if (!o.reuse_rollout_derivatives) return false;
  if (w.is_feasible && std::abs(w.dg + 0.5 * w.dq) < o.stop_threshold) return false;
  return o.accept_full_step || o.rollout_relinearise_nodes >= 0 || w.full_step_accepted;
}

// tryStep: the rollout with step length alpha, its cost reduction dV against the expected one dVexp, and
// the acceptance test.
template <int Nq>
typename FddpSolver<Nq>::Trial FddpSolver<Nq>::try_step(double alpha, bool linearise) noexcept {
  FddpWorkspace<Nq>& w = *ws_;
  const SolverOptions& o = w.options;
  Trial t;
  ++w.info.forward_passes;
  if (!rollout(alpha, linearise)) return t;
  t.finite = true;
  t.dV = w.cost - w.cost_try;
  expected_improvement(t.d1, t.d2);
  t.dVexp = alpha * (t.d1 + 0.5 * alpha * t.d2);
  t.accepted = (o.accept_full_step && alpha == 1.0) ||
               (t.dVexp >= 0.0 ? (std::abs(t.d1) < o.th_grad || t.dV > o.th_acceptstep * t.dVexp)
                               : (t.dV > o.th_acceptnegstep * t.dVexp));
  if (o.force.reject_trials) t.accepted = alpha == kAlphas[kNumAlphas - 1];  // WorstPath: every trial runs
  return t;
}

template <int Nq>
void FddpSolver<Nq>::accept_trial() noexcept {
  FddpWorkspace<Nq>& w = *ws_;
  w.was_feasible = w.is_feasible;
  w.is_feasible = w.was_feasible || w.steplength == 1.0;
  w.full_step_accepted = w.steplength == 1.0;
  w.cur = 1 - w.cur;
  w.cost = w.cost_try;
  w.direction_ready = false;  // the step consumed the feedforward
}

// After the line search: mu down after a long step, up after a short one; false when it hit reg_max.
template <int Nq>
bool FddpSolver<Nq>::update_regularisation() noexcept {
  FddpWorkspace<Nq>& w = *ws_;
  if (w.steplength > w.options.th_stepdec) decrease_regularisation();
  if (w.steplength <= w.options.th_stepinc) {
    increase_regularisation();
    if (w.preg == w.options.reg_max && !w.options.force.max_regularisation) return false;
  }
  return true;
}

template <int Nq>
void FddpSolver<Nq>::increase_regularisation() noexcept {
  FddpWorkspace<Nq>& w = *ws_;
  w.preg *= w.options.reg_increase_factor;
  if (w.preg > w.options.reg_max) w.preg = w.options.reg_max;
}

template <int Nq>
void FddpSolver<Nq>::decrease_regularisation() noexcept {
  FddpWorkspace<Nq>& w = *ws_;
  w.preg /= w.options.reg_decrease_factor;
  if (w.preg < w.options.reg_min) w.preg = w.options.reg_min;
}

// ================================================================================================
// Derivatives
// ================================================================================================

template <int Nq>
double FddpSolver<Nq>::calc() noexcept {
  if (worker_busy()) return ws_->cost;
  FddpWorkspace<Nq>& w = *ws_;
  const int N = w.problem.N;
  const auto& xs = w.xs[w.cur];
  const auto& us = w.us[w.cur];
  auto& xn = w.xnext[w.cur];
  double cost = 0.0;
  for (int k = 0; k < N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    cost += running_calc(robot_, w.problem.nodes[i], w.problem.dt, xs[i], us[i], xn[i]);
  }
  cost += terminal_calc(robot_, w.problem.nodes[static_cast<std::size_t>(N)], xs[static_cast<std::size_t>(N)]);
  w.cost = cost;
  return cost;
}

// Values, linearisation and gaps at the current trajectory. The node loop and its partition between the
// calling thread and the node worker: node_pass.cpp (a node's dynamics are linearised unless kept from
// the rollout, or copied from its predecessor at the same point: the quasi-static guess).
template <int Nq>
bool FddpSolver<Nq>::compute_derivatives() noexcept {
  if (worker_busy()) return false;
  FddpWorkspace<Nq>& w = *ws_;
  PhaseTimer timer(w.options.measure_phases, w.info.derivatives_us);
  ++w.info.derivative_passes;
  double cost = 0.0;
  double check = 0.0;  // NaN/Inf anywhere in the derivatives propagates into this sum
  if (!detail::node_pass(w, cost, check)) return false;  // budget cut (w.cut tells it from NonFinite)
  if (!std::isfinite(check) || !(cost < kHuge)) {
    w.dyn_valid[w.cur].fill(false);
    return false;
  }
  w.cost = cost;
  update_gaps();
  return true;
}

// Gaps: recomputed while infeasible, zeroed once when the trajectory became feasible.
template <int Nq>
void FddpSolver<Nq>::update_gaps() noexcept {
  FddpWorkspace<Nq>& w = *ws_;
  const int N = w.problem.N;
  if (!w.is_feasible) {
    const auto& xs = w.xs[w.cur];
    const auto& xn = w.xnext[w.cur];
    // The norm from the gap in registers, not from the padded copy just stored (its pieces would have
    // to reach memory before one wide load could read them back).
    const VectorX<Nq> f0 = w.problem.x0 - xs[0];
    pad<Nq>(f0, w.fs[0]);
    double gmax = f0.template lpNorm<Eigen::Infinity>();
    for (int k = 0; k < N; ++k) {
      const auto i = static_cast<std::size_t>(k);
      const VectorX<Nq> f = xn[i] - xs[i + 1];
      pad<Nq>(f, w.fs[i + 1]);
      gmax = std::max(gmax, f.template lpNorm<Eigen::Infinity>());
    }
    w.gap_norm = gmax;
  } else if (!w.was_feasible) {
    for (int k = 0; k <= N; ++k) w.fs[static_cast<std::size_t>(k)].setZero();
    w.gap_norm = 0.0;
  }
}

// ================================================================================================
// Backward pass
// ================================================================================================

// Riccati recursion from the terminal node with the current regularisation. The value function of the
// next node (P = V'_xx, p = V'_x) and of this one ping-pong between two buffers. false when Q_uu (or the
// box-QP's free block) is not positive definite or a value is not finite; the policy of the last
// complete pass then stays active.
template <int Nq>
bool FddpSolver<Nq>::backward_pass() noexcept {
  if (worker_busy()) return false;
  FddpWorkspace<Nq>& w = *ws_;
  PhaseTimer timer(w.options.measure_phases, w.info.backward_us);
  MatrixP V[2];
  VectorP p;
  int next = 0;
  if (!terminal_value_function(V[next], p)) return false;
  for (int t = w.problem.N - 1; t >= 0; --t) {
    if (detail::past_deadline(w)) return false;  // budget cut between nodes: the last complete policy stays
    ActionValue Q;
    compute_action_value(t, V[next], p, Q);
    if (!compute_gains(t, Q)) return false;
    if (!update_value_function(t, Q, V[next], V[1 - next], p)) return false;
    next = 1 - next;
  }
  // WorstPath: the pass did all its nodes; it fails as long as the regularisation can still be raised.
  if (w.options.force.max_regularisation && regularisation_can_rise(w.preg, w.options)) return false;
  w.active = 1 - w.active;
  return true;
}

// V_N,xx = l_N,xx + mu I,  V_N,x = l_N,x (+ V_N,xx f_N while infeasible).
template <int Nq>
bool FddpSolver<Nq>::terminal_value_function(MatrixP& V, VectorP& v) noexcept {
  FddpWorkspace<Nq>& w = *ws_;
  const auto n = static_cast<std::size_t>(w.problem.N);
  V = w.lin_T.Lxx;
  add_to_diagonal<Nq>(V, w.preg);
  v = w.lin_T.Lx;
  ImprovementTerms& e = w.terms[n];
  e = ImprovementTerms{};
  if (!w.is_feasible) add_gap_terms(w.fs[n], V, w.fVxx[n], v, e);
  return bounded_value(V.sum(), V, v);
}

// Q_x, Q_u, Q_xu, Q_uu (+ mu I) of node t from the next node's value function (P, p), with the structure
// Fx = Phi + E A, Fu = E B: PE = P E, W = E^T P E, G = Phi^T P E, Y = G + A^T W = Fx^T P E,
// Z = G + A^T W / 2 (E = [dt^2 I; dt I], Phi = [[I, dt I], [0, I]]); R = Z A.
template <int Nq>
void FddpSolver<Nq>::compute_action_value(int t, const MatrixP& P, const VectorP& p, ActionValue& Q) noexcept {
  FddpWorkspace<Nq>& w = *ws_;
  const auto i = static_cast<std::size_t>(t);
  const RunningLinearisation<Nq>& L = w.pool[static_cast<std::size_t>(w.slot[w.cur][i])];
  const double dt = w.problem.dt;
  const double dt2 = dt * dt;
  MatrixPU<Nq> PE;
  PE.noalias() = dt2 * P.template middleCols<kNq<Nq>>(0) + dt * P.template middleCols<kNv<Nq>>(kVOff);
  Eigen::Matrix<double, 8, kNu<Nq>> W8;
  W8.noalias() = dt2 * PE.template topRows<8>() + dt * PE.template bottomRows<8>();
  Eigen::Matrix<double, 8, kNu<Nq>> WB8, BtWB8;
  WB8.noalias() = W8.lazyProduct(L.B);  // rows Nu..7 are zero
  BtWB8.noalias() = L.Bt8.lazyProduct(WB8.template topRows<kNu<Nq>>());
  Q.Quu = L.Luu + BtWB8.template topRows<kNu<Nq>>();
  Q.Quu.diagonal().array() += w.preg;
  // Q_uu first: its factorisation's chain of dependent divisions runs during the products below.
  Q.factorised = !(w.box && w.is_feasible) && detail::ldlt(Q.Quu, Q.f);
  MatrixPU<Nq> G;
  G.template topRows<8>() = PE.template topRows<8>();
  G.template bottomRows<8>() = dt * PE.template topRows<8>() + PE.template bottomRows<8>();
  // Phi^T p and E^T p
  VectorP Phip;
  Phip.template head<8>() = p.template head<8>();
  Phip.template tail<8>() = dt * p.template head<8>() + p.template tail<8>();
  const VectorU<Nq> Ep = dt2 * p.template head<kNq<Nq>>() + dt * p.template segment<kNv<Nq>>(kVOff);

  MatrixPU<Nq> AtW;
  detail::gemm16xu<Nq, kNu<Nq>, false>(L.At, detail::col_major(W8.data(), 8), AtW.data());
  const MatrixPU<Nq> Y = G + AtW;
  const MatrixPU<Nq> Z = G + 0.5 * AtW;

  Q.Qx = L.Lx + Phip;
  Q.Qx.noalias() += L.At.lazyProduct(Ep);
  Eigen::Matrix<double, 8, 1> BtEp;
  BtEp.noalias() = L.Bt8.lazyProduct(Ep);
  w.Qu[i] = L.Lu + BtEp.template head<kNu<Nq>>();
  Q.Qxu = L.Lxu;
  detail::gemm16xu<Nq, kNu<Nq>, true>(Y, detail::col_major(L.B.data(), kNu<Nq>), Q.Qxu.data());
  detail::gemm16x16_padded<Nq, false>(Z, detail::transposed16(L.At), Q.R.data());  // At's padding rows are zero
}

// computeGains: k = Q_uu^-1 Q_u, K^T = Q_xu Q_uu^-1, or box-FDDP's gains once the trajectory is feasible.
template <int Nq>
bool FddpSolver<Nq>::compute_gains(int t, const ActionValue& Q) noexcept {
  FddpWorkspace<Nq>& w = *ws_;
  if (w.box && w.is_feasible) return compute_box_gains(t, Q);
  const auto i = static_cast<std::size_t>(t);
  PolicyBuffer<Nq>& pol = w.policy[1 - w.active];
  if (!Q.factorised) return false;  // not positive definite (factorised by compute_action_value)
  MatrixU<Nq> Hinv;
  detail::ldlt_inverse(Q.f, Hinv);
  pol.k[i].noalias() = Hinv.lazyProduct(w.Qu[i]);
  detail::gemm16xu<Nq, kNu<Nq>, false>(Q.Qxu, detail::col_major(Hinv.data(), kNu<Nq>), pol.Kt[i].data());
  return true;
}

// box-FDDP: du* = argmin 1/2 du^T Q_uu du + Q_u^T du on u_lb - u_k <= du <= u_ub - u_k, warm-started from
// the previous pass (box_qp_crocoddyl_warm_start), k = -du*, K = Q_uu,ff^-1 Q_ux on the free controls,
// and Q_u's clamped entries zeroed (they do not count in the expected improvement).
template <int Nq>
bool FddpSolver<Nq>::compute_box_gains(int t, const ActionValue& Q) noexcept {
  FddpWorkspace<Nq>& w = *ws_;
  const auto i = static_cast<std::size_t>(t);
  PolicyBuffer<Nq>& pol = w.policy[1 - w.active];
  const VectorU<Nq>& k_prev = w.policy[w.active].k[i];
  if (!Q.Quu.allFinite()) return false;
  const VectorU<Nq>& u = w.us[w.cur][i];
  const VectorU<Nq> lb = w.problem.u_lower - u;
  const VectorU<Nq> ub = w.problem.u_upper - u;
  const VectorU<Nq> xinit = w.options.box_qp_crocoddyl_warm_start ? VectorU<Nq>(k_prev) : VectorU<Nq>(-k_prev);
  BoxQpSolution<Nq> sol;
  if (!box_qp_solve(Q.Quu, w.Qu[i], lb, ub, xinit, w.box_options, sol)) return false;
  pol.k[i] = -sol.x;
  for (int j = 0; j < kNu<Nq>; ++j)
    if (sol.clamped[static_cast<std::size_t>(j)]) w.Qu[i](j) = 0.0;
  detail::gemm16xu<Nq, kNu<Nq>, false>(Q.Qxu, detail::col_major(sol.Hff_inv.data(), kNu<Nq>), pol.Kt[i].data());  // symmetric
  return true;
}

// V = Q_xx - Q_xu K + mu I (symmetric by construction: with R = Z A - Kt Q_xu^T / 2,
// V = L_xx + Phi^T P Phi + R + R^T + mu I),  V_x = Q_x - K^T Q_u (+ V f while infeasible); P, p are the
// next node's value function on input, v becomes this node's gradient. Records the node's
// expected-improvement terms.
template <int Nq>
bool FddpSolver<Nq>::update_value_function(int t, ActionValue& Q, const MatrixP& P, MatrixP& V, VectorP& v) noexcept {
  FddpWorkspace<Nq>& w = *ws_;
  const auto i = static_cast<std::size_t>(t);
  const RunningLinearisation<Nq>& L = w.pool[static_cast<std::size_t>(w.slot[w.cur][i])];
  const PolicyBuffer<Nq>& pol = w.policy[1 - w.active];
  const VectorU<Nq>& k = pol.k[i];
  const MatrixPU<Nq>& Kt = pol.Kt[i];
  const VectorU<Nq>& Qu = w.Qu[i];
  const MatrixPU<Nq> Kh = -0.5 * Kt;
  detail::gemm16x16_padded<Nq, true>(Kh, detail::transposed16(Q.Qxu), Q.R.data());  // so are Q_xu's
  const double vsum = detail::assemble_value_function<Nq>(L.Lxx, P, Q.R, w.problem.dt, w.preg, V);
  v = Q.Qx;
  v.noalias() -= Kt.lazyProduct(Qu);

  ImprovementTerms& e = w.terms[i];
  VectorU<Nq> Quuk;
  Quuk.noalias() = Q.Quu.lazyProduct(k);
  e.Qu_k = Qu.dot(k);
  e.k_Quu_k = k.dot(Quuk);
  e.Vx_f = 0.0;
  e.f_Vxx_f = 0.0;
  if (!w.is_feasible) add_gap_terms(w.fs[i], V, w.fVxx[i], v, e);
  return bounded_value(vsum, V, v);
}

// updateExpectedImprovement: dg = sum Q_u.k - [infeasible] sum V_x.f,  dq = -sum k.Q_uu k + [infeasible]
// sum f.V_xx f, summed from the terminal node down, in the order the backward pass visits the nodes.
template <int Nq>
void FddpSolver<Nq>::update_expected_improvement() noexcept {
  FddpWorkspace<Nq>& w = *ws_;
  const int N = w.problem.N;
  const bool infeasible = !w.is_feasible;
  double dg = 0.0, dq = 0.0;
  if (infeasible) {
    dg -= w.terms[static_cast<std::size_t>(N)].Vx_f;
    dq += w.terms[static_cast<std::size_t>(N)].f_Vxx_f;
  }
  for (int t = N - 1; t >= 0; --t) {
    const ImprovementTerms& e = w.terms[static_cast<std::size_t>(t)];
    dg += e.Qu_k;
    dq -= e.k_Quu_k;
    if (infeasible) {
      dg -= e.Vx_f;
      dq += e.f_Vxx_f;
    }
  }
  w.dg = dg;
  w.dq = dq;
}

// ================================================================================================
// Forward pass
// ================================================================================================

template <int Nq>
bool FddpSolver<Nq>::forward_pass(double alpha, double* cost_try) noexcept {
  if (worker_busy()) return false;
  const bool ok = rollout(alpha, ws_->options.reuse_rollout_derivatives && alpha == 1.0);
  if (ok && cost_try != nullptr) *cost_try = ws_->cost_try;
  return ok;
}

// The feasibility-driven rollout into the trial buffers (fddp.hpp), linearising the dynamics on the way
// when asked (all nodes, or the rollout_relinearise_nodes window). false on a non-finite trial.
template <int Nq>
bool FddpSolver<Nq>::rollout(double alpha, bool linearise) noexcept {
  FddpWorkspace<Nq>& w = *ws_;
  PhaseTimer timer(w.options.measure_phases, w.info.forward_us, &w.info.rollout_max_us);
  const int N = w.problem.N;
  const int trial = 1 - w.cur;
  auto& xt = w.xs[trial];
  auto& valid = w.dyn_valid[trial];
  // Re-linearisation window (all nodes, or relin nodes from relin_start, cyclic).
  const int relin = w.options.rollout_relinearise_nodes;
  const bool partial = linearise && relin >= 0 && relin < N;
  const int win_begin = partial ? w.relin_start % N : 0;
  // Node 0 is always re-linearised: its feedback gain acts on the measurement in MPC.
  auto in_window = [&](int t) noexcept { return !partial || t == 0 || ((t - win_begin + N) % N) < relin; };
  if (partial) w.relin_start = (win_begin + relin) % N;

  double cost = 0.0;
  w.dv_try = 0.0;
  const VectorX<Nq>* xnext = &w.problem.x0;
  for (int t = 0; t < N; ++t) {
    const auto i = static_cast<std::size_t>(t);
    trial_point(t, alpha, *xnext);
    // Past the deadline the remaining nodes keep their last linearisation (or get none: the next
    // derivative phase linearises them).
    const bool old_valid = w.dyn_valid[w.cur][i];
    const bool exact = linearise && (in_window(t) || !old_valid) && !detail::past_deadline(w);
    cost += trial_node(t, exact, linearise && old_valid);
    if (!(cost < kHuge) || !bounded<Nq>(w.xnext[trial][i])) {
      for (int j = t; j < N; ++j) valid[static_cast<std::size_t>(j)] = false;
      return false;
    }
    xnext = &w.xnext[trial][i];
  }
  VectorX<Nq>& xN = xt[static_cast<std::size_t>(N)];
  xN = *xnext;
  const bool closes_gap = !w.is_feasible && alpha != 1.0;
  if (closes_gap) close_gap(N, alpha, xN);
  if (!w.is_feasible) {
    VectorP dx;
    detail::pad_difference<Nq>(closes_gap ? xN : *xnext, w.xs[w.cur][static_cast<std::size_t>(N)], dx);
    w.dv_try += w.fVxx[static_cast<std::size_t>(N)].dot(dx);
  }
  cost += terminal_calc(robot_, w.problem.nodes[static_cast<std::size_t>(N)], xN);
  if (!(cost < kHuge)) return false;
  w.cost_try = cost;
  return true;
}

// x^_t = x_next - (1 - alpha) f_t (the gap is not closed by a full step or on a feasible trajectory).
template <int Nq>
void FddpSolver<Nq>::close_gap(int t, double alpha, VectorX<Nq>& x) const noexcept {
  const VectorP& f = ws_->fs[static_cast<std::size_t>(t)];
  const double gap_scale = alpha - 1.0;
  x.template head<kNq<Nq>>() += gap_scale * f.template head<kNq<Nq>>();
  x.template tail<kNv<Nq>>() += gap_scale * f.template segment<kNv<Nq>>(kVOff);
}

// The trial point of node t: x^_t from the previous node's f(x^, u^), u^_t = u_t - alpha k_t - K_t (x^_t - x_t),
// clamped to the torque limits (box-FDDP).
template <int Nq>
void FddpSolver<Nq>::trial_point(int t, double alpha, const VectorX<Nq>& xnext) noexcept {
  FddpWorkspace<Nq>& w = *ws_;
  const auto i = static_cast<std::size_t>(t);
  const int trial = 1 - w.cur;
  const PolicyBuffer<Nq>& pol = w.policy[w.active];
  VectorX<Nq>& x = w.xs[trial][i];
  x = xnext;
  const bool closes_gap = !w.is_feasible && alpha != 1.0;
  if (closes_gap) close_gap(t, alpha, x);
  VectorP dx;  // x^ - x, from xnext where that is x^ (not from the copy just stored)
  detail::pad_difference<Nq>(closes_gap ? x : xnext, w.xs[w.cur][i], dx);
  if (!w.is_feasible) w.dv_try += w.fVxx[i].dot(dx);
  VectorU<Nq>& u = w.us[trial][i];
  u = w.us[w.cur][i] - (w.direction_ready ? alpha : 0.0) * pol.k[i];  // k = 0 without a prepared direction
  u.noalias() -= pol.Kt[i].transpose().lazyProduct(dx);
  if (w.box) u = u.cwiseMax(w.problem.u_lower).cwiseMin(w.problem.u_upper);
}

// Cost and f(x^, u^) of trial node t; with `exact` its dynamics linearised there, else, when the rollout
// linearises (`keep`), the accepted node's A, B kept for the trial point (inexact, see SolverOptions).
template <int Nq>
double FddpSolver<Nq>::trial_node(int t, bool exact, bool keep) noexcept {
  FddpWorkspace<Nq>& w = *ws_;
  const auto i = static_cast<std::size_t>(t);
  const int trial = 1 - w.cur;
  const VectorX<Nq>& x = w.xs[trial][i];
  const VectorU<Nq>& u = w.us[trial][i];
  const NodeCosts<Nq>& c = w.problem.nodes[i];
  const double dt = w.problem.dt;
  RunningLinearisation<Nq>& to = w.pool[static_cast<std::size_t>(w.slot[trial][i])];
  w.dyn_valid[trial][i] = exact || keep;
  if (exact) {
    detail::node_hook(w, t);
    running_linearise_dynamics(robot_, dt, x, u, w.xnext[trial][i], to);
    ++w.info.linearised_nodes;
    return running_cost(robot_, c, dt, x, u, &to);  // the kinematics of the same robot pass
  }
  if (keep) {
    const RunningLinearisation<Nq>& from = w.pool[static_cast<std::size_t>(w.slot[w.cur][i])];
    to.At = from.At;
    to.B = from.B;
    to.Bt8 = from.Bt8;
  }
  return running_calc(robot_, c, dt, x, u, w.xnext[trial][i]);
}

// expectedImprovement: the gap terms of the trial, dv = -[infeasible] sum_k V_xx,k f_k . (x_k - x^_k), which
// the rollout summed as it went (dv_try, the same terms with x^_k - x_k).
template <int Nq>
void FddpSolver<Nq>::expected_improvement(double& d1, double& d2) const noexcept {
  const FddpWorkspace<Nq>& w = *ws_;
  const double dv = w.is_feasible ? 0.0 : w.dv_try;
  d1 = w.dg + dv;
  d2 = w.dq - 2.0 * dv;
}

// The class is instantiated once, in fddp_setup.cpp, with the members defined there; here every public
// member defined in this file (the phases too: the benchmarks call them on their own), and with them the
// private ones they call.
#define SOLVER_INSTANTIATE(Nq)                                                                           \
  template Status FddpSolver<Nq>::solve(std::span<const VectorX<Nq>>, std::span<const VectorU<Nq>>, bool, \
                                        int) noexcept;                                                   \
  template Status FddpSolver<Nq>::solve(int) noexcept;                                                   \
  template Status FddpSolver<Nq>::prepare_direction() noexcept;                                          \
  template Status FddpSolver<Nq>::apply_direction() noexcept;                                            \
  template double FddpSolver<Nq>::calc() noexcept;                                                       \
  template bool FddpSolver<Nq>::compute_derivatives() noexcept;                                          \
  template bool FddpSolver<Nq>::backward_pass() noexcept;                                                \
  template bool FddpSolver<Nq>::forward_pass(double, double*) noexcept;
SOLVER_JOINT_COUNTS(SOLVER_INSTANTIATE)
#undef SOLVER_INSTANTIATE

}  // namespace solver::generic
