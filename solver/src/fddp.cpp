// FDDP / box-FDDP (maths in fddp.hpp). Reads top-down: workspace, setup, the solve loop, then one
// function per phase: compute_derivatives, backward_pass (+ gains), forward_pass, expected_improvement.
#include "iiwa_solver/fddp.hpp"

#include <Eigen/Cholesky>
#include <chrono>
#include <cmath>

#include "iiwa_solver/box_qp.hpp"
#include "iiwa_solver/node.hpp"
#include "kernels.hpp"

namespace iiwa_solver {

namespace {

constexpr int kNumAlphas = 10;
constexpr double kAlphas[kNumAlphas] = {1.0,       0.5,        0.25,        0.125,        0.0625,
                                        0.03125,   0.015625,   0.0078125,   0.00390625,   0.001953125};
constexpr double kHuge = 1e30;  // Crocoddyl's raiseIfNaN threshold

using Clock = std::chrono::steady_clock;

inline void add_to_diagonal(MatrixP& M, double mu) noexcept {
  M.diagonal().head<kNq>().array() += mu;
  M.diagonal().segment<kNv>(kVOff).array() += mu;
}

// Crocoddyl's raiseIfNaN on a value function: NaN/Inf anywhere (through the sum) or a diagonal / gradient
// entry beyond 1e30 fails.
inline bool bounded(double Vsum, const MatrixP& V, const VectorP& v) noexcept {
  if (!std::isfinite(Vsum) || !detail::all_bounded<kNp>(v.data(), kHuge)) return false;
  const VectorP d = V.diagonal();
  return detail::all_bounded<kNp>(d.data(), kHuge);
}
inline bool bounded(const VectorX& x) noexcept {
  for (int i = 0; i < kNx; ++i)
    if (!(std::abs(x(i)) < kHuge)) return false;
  return true;
}

inline VectorP padded(const VectorX& x) noexcept {
  VectorP p;
  pad(x, p);
  return p;
}

}  // namespace

struct PolicyBuffer {
  std::array<VectorU, kMaxHorizon> k;
  std::array<MatrixPU, kMaxHorizon> Kt;  // K^T in the padded layout (u = u_k - k - Kt^T dx)
};

struct FddpWorkspace {
  OcpProblem problem;
  SolverOptions options;
  SolveInfo info;
  BoxQpOptions box_options;

  // Trajectories, double-buffered: [cur] is the accepted one, [1 - cur] the line-search trial.
  std::array<VectorX, kMaxHorizon + 1> xs[2];
  std::array<VectorU, kMaxHorizon> us[2];
  std::array<VectorX, kMaxHorizon> xnext[2];  // f(x_k, u_k) of each buffer
  int cur = 0;

  // Node linearisations live in a pool addressed through slot[buffer][node], so that the trial rollout
  // can linearise the dynamics next to the accepted trajectory, and a shift only moves indices.
  // dyn_valid[buffer][node]: the slot's dynamics part (A, B, xnext) belongs to (xs, us)[buffer][node].
  std::array<RunningLinearisation, 2 * kMaxHorizon> pool;
  std::array<int, kMaxHorizon> slot[2];
  std::array<bool, kMaxHorizon> dyn_valid[2];
  TerminalLinearisation lin_T;
  std::array<VectorP, kMaxHorizon + 1> fs;  // gaps (padded)

  PolicyBuffer policy[2];  // [active] is the last complete backward pass
  int active = 0;
  std::array<VectorU, kMaxHorizon> Qu;
  std::array<VectorU, kMaxHorizon> Quuk;
  std::array<VectorP, kMaxHorizon + 1> fVxx;  // V_xx,k f_k (for the line-search expectation)

  double cost = 0.0, cost_try = 0.0;
  double preg = 0.0;
  double dg = 0.0, dq = 0.0;  // updateExpectedImprovement terms
  double stop = 0.0, steplength = 0.0, gap_norm = 0.0;
  bool is_feasible = false, was_feasible = false;
  bool box = false;
  int relin_start = 0;  // first node of the rollout's re-linearisation window

  std::array<IterationRecord, kMaxLoggedIterations> log;
  int log_size = 0;
};

const char* validate_options(const SolverOptions& o) noexcept {
  auto finite = [](double v) { return std::isfinite(v); };
  if (o.max_iterations < 0) return "max_iterations";
  if (!finite(o.stop_threshold) || o.stop_threshold <= 0.0) return "stop_threshold";
  if (!finite(o.time_limit_s) || o.time_limit_s < 0.0) return "time_limit_s";
  if (!finite(o.reg_min) || o.reg_min <= 0.0) return "reg_min";
  if (!finite(o.reg_max) || o.reg_max < o.reg_min) return "reg_max";
  if (!finite(o.reg_increase_factor) || o.reg_increase_factor <= 1.0) return "reg_increase_factor";
  if (!finite(o.reg_decrease_factor) || o.reg_decrease_factor <= 1.0) return "reg_decrease_factor";
  if (!finite(o.th_acceptstep) || o.th_acceptstep <= 0.0 || o.th_acceptstep > 1.0) return "th_acceptstep";
  if (!finite(o.th_acceptnegstep) || o.th_acceptnegstep < 0.0) return "th_acceptnegstep";
  if (!finite(o.th_stepdec) || o.th_stepdec <= 0.0 || o.th_stepdec > 1.0) return "th_stepdec";
  if (!finite(o.th_stepinc) || o.th_stepinc < kAlphas[kNumAlphas - 1] || o.th_stepinc >= 1.0)
    return "th_stepinc";
  if (!finite(o.th_grad) || o.th_grad < 0.0) return "th_grad";
  if (o.rollout_relinearise_nodes < -1) return "rollout_relinearise_nodes";
  if (o.box_qp_max_iterations < 1) return "box_qp_max_iterations";
  if (!finite(o.box_qp_th_grad) || o.box_qp_th_grad < 0.0) return "box_qp_th_grad";
  if (!finite(o.box_qp_th_acceptstep) || o.box_qp_th_acceptstep <= 0.0 || o.box_qp_th_acceptstep >= 1.0)
    return "box_qp_th_acceptstep";
  return nullptr;
}

// ================================================================================================
// Setup and updates
// ================================================================================================

FddpSolver::FddpSolver(const RobotModel& robot) : robot_(robot), ws_(std::make_unique<FddpWorkspace>()) {
  for (int b = 0; b < 2; ++b) {
    for (int k = 0; k < kMaxHorizon; ++k) {
      ws_->slot[b][static_cast<std::size_t>(k)] = b * kMaxHorizon + k;
      ws_->dyn_valid[b][static_cast<std::size_t>(k)] = false;
    }
  }
  for (auto& pol : ws_->policy) {
    for (auto& k : pol.k) k.setZero();
    for (auto& K : pol.Kt) K.setZero();
  }
  for (auto& f : ws_->fs) f.setZero();
  for (auto& f : ws_->fVxx) f.setZero();
}

FddpSolver::~FddpSolver() = default;

void FddpSolver::resolve_references(NodeCosts& c) const noexcept {
  if (c.control_ref == ControlReference::GravityQ0) {
    const VectorQ q0 = ws_->problem.x0.head<kNq>();
    robot_.gravity(q0, c.control_ref_value);
    c.control_ref = ControlReference::Constant;
  }
}

Status FddpSolver::init(const OcpProblem& problem, const SolverOptions& options) noexcept {
  if (validate_problem(problem).field != nullptr || validate_options(options) != nullptr)
    return Status::InvalidInput;
  FddpWorkspace& w = *ws_;
  w.problem = problem;
  w.options = options;
  for (int k = 0; k <= problem.N; ++k) resolve_references(w.problem.nodes[static_cast<std::size_t>(k)]);
  w.box = problem.has_torque_limits;
  w.box_options = {options.box_qp_max_iterations, options.box_qp_th_acceptstep, options.box_qp_th_grad, 0.0};
  for (auto& pol : w.policy) {
    for (auto& k : pol.k) k.setZero();
    for (auto& K : pol.Kt) K.setZero();
  }
  for (auto& f : w.fs) f.setZero();
  w.dyn_valid[0].fill(false);
  w.dyn_valid[1].fill(false);
  w.info = SolveInfo{};
  w.log_size = 0;
  w.is_feasible = false;
  w.was_feasible = false;
  initialised_ = true;
  set_quasi_static_guess();
  return Status::Ok;
}

Status FddpSolver::set_options(const SolverOptions& options) noexcept {
  if (validate_options(options) != nullptr) return Status::InvalidInput;
  ws_->options = options;
  ws_->box_options = {options.box_qp_max_iterations, options.box_qp_th_acceptstep, options.box_qp_th_grad, 0.0};
  return Status::Ok;
}

Status FddpSolver::set_x0(const VectorX& x0) noexcept {
  if (!initialised_) return Status::NotInitialised;
  if (!x0.allFinite()) return Status::InvalidInput;
  ws_->problem.x0 = x0;
  return Status::Ok;
}

Status FddpSolver::set_node_costs(int k, const NodeCosts& costs) noexcept {
  if (!initialised_) return Status::NotInitialised;
  if (k < 0 || k > ws_->problem.N || validate_node_costs(costs) != nullptr) return Status::InvalidInput;
  NodeCosts& c = ws_->problem.nodes[static_cast<std::size_t>(k)];
  c = costs;
  resolve_references(c);
  return Status::Ok;
}

Status FddpSolver::set_ee_position(int k, double weight, const Vector3& target) noexcept {
  if (!initialised_) return Status::NotInitialised;
  if (k < 0 || k > ws_->problem.N || !std::isfinite(weight) || weight < 0.0 || !target.allFinite())
    return Status::InvalidInput;
  NodeCosts& c = ws_->problem.nodes[static_cast<std::size_t>(k)];
  c.ee_position_weight = weight;
  c.ee_position_target = target;
  return Status::Ok;
}

Status FddpSolver::set_ee_velocity_weight(int k, double weight) noexcept {
  if (!initialised_) return Status::NotInitialised;
  if (k < 0 || k > ws_->problem.N || !std::isfinite(weight) || weight < 0.0) return Status::InvalidInput;
  ws_->problem.nodes[static_cast<std::size_t>(k)].ee_velocity_weight = weight;
  return Status::Ok;
}

void FddpSolver::set_quasi_static_guess() noexcept {
  FddpWorkspace& w = *ws_;
  const int N = w.problem.N;
  VectorU g;
  const VectorQ q0 = w.problem.x0.head<kNq>();
  robot_.gravity(q0, g);
  for (int k = 0; k <= N; ++k) w.xs[w.cur][static_cast<std::size_t>(k)] = w.problem.x0;
  for (int k = 0; k < N; ++k) w.us[w.cur][static_cast<std::size_t>(k)] = g;
  w.dyn_valid[w.cur].fill(false);
  w.is_feasible = false;
}

void FddpSolver::invalidate_linearisation() noexcept {
  ws_->dyn_valid[0].fill(false);
  ws_->dyn_valid[1].fill(false);
}

void FddpSolver::shift_warm_start() noexcept {
  FddpWorkspace& w = *ws_;
  const int N = w.problem.N;
  auto& xs = w.xs[w.cur];
  auto& us = w.us[w.cur];
  auto& xn = w.xnext[w.cur];
  auto& slot = w.slot[w.cur];
  auto& valid = w.dyn_valid[w.cur];
  for (int k = 0; k < N; ++k) xs[static_cast<std::size_t>(k)] = xs[static_cast<std::size_t>(k + 1)];
  const int first = slot[0];
  for (int k = 0; k + 1 < N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    us[i] = us[i + 1];
    xn[i] = xn[i + 1];
    slot[i] = slot[i + 1];
    valid[i] = valid[i + 1];
  }
  // node N-1 now pairs the old x_N with the old u_{N-1}: not linearised yet
  slot[static_cast<std::size_t>(N - 1)] = first;
  valid[static_cast<std::size_t>(N - 1)] = false;
}

Status FddpSolver::shift_warm_start(double phi, bool keep_linearisation) noexcept {
  if (!initialised_) return Status::NotInitialised;
  if (!(phi >= 0.0 && phi <= 1.0)) return Status::InvalidInput;
  FddpWorkspace& w = *ws_;
  const int N = w.problem.N;
  auto& xs = w.xs[w.cur];
  auto& us = w.us[w.cur];
  auto& xn = w.xnext[w.cur];
  auto& slot = w.slot[w.cur];
  auto& valid = w.dyn_valid[w.cur];
  const double c = 1.0 - phi;
  // In place, front to back: node k reads node k + 1 before node k + 1 is updated.
  for (int k = 0; k < N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    xs[i] = c * xs[i] + phi * xs[i + 1];
    if (k + 1 >= N) break;
    us[i] = c * us[i] + phi * us[i + 1];
    const bool interpolate = keep_linearisation && valid[i] && valid[i + 1];
    if (interpolate) {
      RunningLinearisation& a = w.pool[static_cast<std::size_t>(slot[i])];
      const RunningLinearisation& b = w.pool[static_cast<std::size_t>(slot[i + 1])];
      a.At = c * a.At + phi * b.At;
      a.B = c * a.B + phi * b.B;
      a.Bt8 = c * a.Bt8 + phi * b.Bt8;
      xn[i] = c * xn[i] + phi * xn[i + 1];
    }
    valid[i] = interpolate;
  }
  valid[static_cast<std::size_t>(N - 1)] = false;
  if (!keep_linearisation) valid.fill(false);
  w.is_feasible = false;
  return Status::Ok;
}

// ================================================================================================
// The solve loop (Crocoddyl's SolverFDDP::solve)
// ================================================================================================

Status FddpSolver::solve(std::span<const VectorX> xs, std::span<const VectorU> us, bool is_feasible,
                         int max_iterations) noexcept {
  if (!initialised_) return Status::NotInitialised;
  FddpWorkspace& w = *ws_;
  const int N = w.problem.N;
  if (static_cast<int>(xs.size()) != N + 1 || static_cast<int>(us.size()) != N) return Status::InvalidInput;
  for (const VectorX& x : xs)
    if (!x.allFinite()) return Status::InvalidInput;
  for (const VectorU& u : us)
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
  w.is_feasible = is_feasible;
  w.was_feasible = false;
  if (!compute_derivatives()) {
    w.cur = prev;
    w.is_feasible = prev_feasible;
    w.info.status = Status::NonFinite;
    w.info.iterations = 0;
    return Status::NonFinite;
  }
  return run(max_iterations);
}

Status FddpSolver::solve(int max_iterations) noexcept {
  if (!initialised_) return Status::NotInitialised;
  if (max_iterations < -1) return Status::InvalidInput;
  FddpWorkspace& w = *ws_;
  w.is_feasible = false;
  w.was_feasible = false;
  if (!compute_derivatives()) {
    w.info.status = Status::NonFinite;
    w.info.iterations = 0;
    return Status::NonFinite;
  }
  return run(max_iterations);
}

// Iterations, after compute_derivatives() at the starting trajectory succeeded.
Status FddpSolver::run(int max_iterations) noexcept {
  FddpWorkspace& w = *ws_;
  const SolverOptions& o = w.options;
  const int max_iter = max_iterations < 0 ? o.max_iterations : max_iterations;
  const Clock::time_point t0 = Clock::now();
  w.preg = o.reg_min;
  w.stop = 0.0;
  w.steplength = 0.0;
  w.log_size = 0;
  w.info.backward_passes = 0;
  w.info.forward_passes = 0;

  auto finish = [&](Status s, int iterations) noexcept {
    w.info.status = s;
    w.info.iterations = iterations;
    w.info.cost = w.cost;
    w.info.stop = w.stop;
    w.info.preg = w.preg;
    w.info.steplength = w.steplength;
    w.info.is_feasible = w.is_feasible;
    w.info.gap_norm = w.gap_norm;
    return s;
  };

  bool recalc = false;  // derivatives at the starting trajectory are already there
  for (int iter = 0; iter < max_iter; ++iter) {
    // computeDirection, raising the regularisation until the backward pass succeeds
    while (true) {
      if (recalc && !compute_derivatives()) return finish(Status::NonFinite, iter);
      ++w.info.backward_passes;
      if (backward_pass()) break;
      recalc = false;
      increase_regularisation();
      if (w.preg == o.reg_max) return finish(Status::RegularisationLimit, iter);
    }
    const double cost_before = w.cost;
    const double gap_before = w.is_feasible ? 0.0 : w.gap_norm;
    const double preg_used = w.preg;
    // Line search on the expected-improvement model
    recalc = false;
    bool accepted = false;
    int non_finite = 0;
    double d1 = 0.0, d2 = 0.0, dV = 0.0, dVexp = 0.0;
    for (double alpha : kAlphas) {
      w.steplength = alpha;
      ++w.info.forward_passes;
      if (!forward_pass(alpha)) {
        ++non_finite;
        continue;
      }
      dV = w.cost - w.cost_try;
      expected_improvement(d1, d2);
      dVexp = alpha * (d1 + 0.5 * alpha * d2);
      const bool accept = (o.accept_full_step && alpha == 1.0) ||
                          (dVexp >= 0.0 ? (std::abs(d1) < o.th_grad || dV > o.th_acceptstep * dVexp)
                                        : (dV > o.th_acceptnegstep * dVexp));
      if (accept) {
        accept_trial();
        recalc = true;
        accepted = true;
        break;
      }
    }
    if (non_finite == kNumAlphas) return finish(Status::NonFinite, iter);
    if (w.steplength > o.th_stepdec) decrease_regularisation();
    if (w.steplength <= o.th_stepinc) {
      increase_regularisation();
      if (w.preg == o.reg_max) return finish(Status::LineSearchFailed, iter);
    }
    w.stop = std::abs(d1 + 0.5 * d2);
    if (w.log_size < kMaxLoggedIterations) {
      w.log[static_cast<std::size_t>(w.log_size++)] = {cost_before, w.cost, gap_before, w.steplength, dV,
                                                       dVexp,       preg_used, w.stop, accepted, w.was_feasible};
    }
    if (w.was_feasible && w.stop < o.stop_threshold) return finish(Status::Converged, iter);
    if (o.time_limit_s > 0.0 &&
        std::chrono::duration<double>(Clock::now() - t0).count() > o.time_limit_s)
      return finish(Status::Timeout, iter + 1);
  }
  return finish(Status::MaxIterations, max_iter);
}

void FddpSolver::accept_trial() noexcept {
  FddpWorkspace& w = *ws_;
  w.was_feasible = w.is_feasible;
  w.is_feasible = w.was_feasible || w.steplength == 1.0;
  w.cur = 1 - w.cur;
  w.cost = w.cost_try;
}

void FddpSolver::increase_regularisation() noexcept {
  FddpWorkspace& w = *ws_;
  w.preg *= w.options.reg_increase_factor;
  if (w.preg > w.options.reg_max) w.preg = w.options.reg_max;
}

void FddpSolver::decrease_regularisation() noexcept {
  FddpWorkspace& w = *ws_;
  w.preg /= w.options.reg_decrease_factor;
  if (w.preg < w.options.reg_min) w.preg = w.options.reg_min;
}

// ================================================================================================
// Phases
// ================================================================================================

double FddpSolver::calc() noexcept {
  FddpWorkspace& w = *ws_;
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

bool FddpSolver::compute_derivatives() noexcept {
  FddpWorkspace& w = *ws_;
  const int N = w.problem.N;
  const auto& xs = w.xs[w.cur];
  const auto& us = w.us[w.cur];
  auto& xn = w.xnext[w.cur];
  double cost = 0.0;
  double check = 0.0;  // NaN/Inf anywhere in the derivatives propagates into this sum
  auto& valid = w.dyn_valid[w.cur];
  for (int k = 0; k < N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    RunningLinearisation& L = w.pool[static_cast<std::size_t>(w.slot[w.cur][i])];
    if (!valid[i]) {
      running_linearise_dynamics(robot_, w.problem.dt, xs[i], us[i], xn[i], L);
      check += L.At.sum() + L.B.sum() + xn[i].sum();
      valid[i] = true;
    }
    cost += running_linearise_costs(robot_, w.problem.nodes[i], w.problem.dt, xs[i], us[i], L);
    check += L.Lx.sum() + L.Lu.sum() + L.Lxx.diagonal().sum() + L.Lxu.sum();
  }
  cost += terminal_linearise(robot_, w.problem.nodes[static_cast<std::size_t>(N)],
                             xs[static_cast<std::size_t>(N)], w.lin_T);
  check += w.lin_T.Lx.sum() + w.lin_T.Lxx.sum();
  if (!std::isfinite(check) || !(cost < kHuge)) {
    valid.fill(false);
    return false;
  }
  w.cost = cost;
  // Gaps: recomputed while infeasible, zeroed once when the trajectory became feasible.
  if (!w.is_feasible) {
    double gmax = 0.0;
    pad(w.problem.x0 - xs[0], w.fs[0]);
    gmax = w.fs[0].lpNorm<Eigen::Infinity>();
    for (int k = 0; k < N; ++k) {
      const auto i = static_cast<std::size_t>(k);
      pad(xn[i] - xs[i + 1], w.fs[i + 1]);
      gmax = std::max(gmax, w.fs[i + 1].lpNorm<Eigen::Infinity>());
    }
    w.gap_norm = gmax;
  } else if (!w.was_feasible) {
    for (int k = 0; k <= N; ++k) w.fs[static_cast<std::size_t>(k)].setZero();
    w.gap_norm = 0.0;
  }
  return true;
}

bool FddpSolver::backward_pass() noexcept {
  FddpWorkspace& w = *ws_;
  const int N = w.problem.N;
  const double dt = w.problem.dt;
  const double dt2 = dt * dt;
  const double mu = w.preg;
  const bool infeasible = !w.is_feasible;
  const bool use_box = w.box && w.is_feasible;
  PolicyBuffer& pol = w.policy[1 - w.active];
  const PolicyBuffer& prev = w.policy[w.active];
  const auto& us = w.us[w.cur];

  // Value function of the next node (P = V'_xx, p = V'_x) and of this node, ping-ponged.
  MatrixP Vbuf[2];
  int nxt = 0;
  {
    MatrixP& P = Vbuf[nxt];
    P = w.lin_T.Lxx;
    add_to_diagonal(P, mu);
  }
  VectorP p = w.lin_T.Lx;
  double dg = 0.0, dq = 0.0;
  if (infeasible) {
    const VectorP& f = w.fs[static_cast<std::size_t>(N)];
    VectorP& Pf = w.fVxx[static_cast<std::size_t>(N)];
    Pf.noalias() = Vbuf[nxt].lazyProduct(f);
    p += Pf;
    dg -= p.dot(f);
    dq += f.dot(Pf);
  }
  if (!bounded(Vbuf[nxt].sum(), Vbuf[nxt], p)) return false;

  for (int t = N - 1; t >= 0; --t) {
    const auto i = static_cast<std::size_t>(t);
    const RunningLinearisation& L = w.pool[static_cast<std::size_t>(w.slot[w.cur][i])];
    const MatrixP& P = Vbuf[nxt];
    MatrixP& V = Vbuf[1 - nxt];

    // --- Action-value function with Fx = Phi + E A, Fu = E B.
    // PE = P E, W = E^T P E, G = Phi^T P E (E = [dt^2 I; dt I], Phi = [[I, dt I], [0, I]])
    MatrixPU PE;
    PE.noalias() = dt2 * P.middleCols<kNq>(0) + dt * P.middleCols<kNv>(kVOff);
    Eigen::Matrix<double, 8, kNu> W8;
    W8.noalias() = dt2 * PE.topRows<8>() + dt * PE.bottomRows<8>();
    MatrixPU G;
    G.topRows<8>() = PE.topRows<8>();
    G.bottomRows<8>() = dt * PE.topRows<8>() + PE.bottomRows<8>();
    // Phi^T p and E^T p
    VectorP Phip;
    Phip.head<8>() = p.head<8>();
    Phip.tail<8>() = dt * p.head<8>() + p.tail<8>();
    const VectorU Ep = dt2 * p.head<kNq>() + dt * p.segment<kNv>(kVOff);

    MatrixPU AtW;
    detail::gemm16x7<kNu, false>(L.At, detail::col_major(W8.data(), 8), AtW.data());
    const MatrixPU Y = G + AtW;        // Fx^T P E
    const MatrixPU Z = G + 0.5 * AtW;  // Fx^T P Fx = Phi^T P Phi + Z A + (Z A)^T

    VectorP Qx = L.Lx + Phip;
    Qx.noalias() += L.At.lazyProduct(Ep);
    VectorU& Qu = w.Qu[i];
    Eigen::Matrix<double, 8, 1> BtEp;
    BtEp.noalias() = L.Bt8.lazyProduct(Ep);
    Qu = L.Lu + BtEp.head<kNu>();
    MatrixPU Qxu = L.Lxu;
    detail::gemm16x7<kNu, true>(Y, detail::col_major(L.B.data(), kNu), Qxu.data());
    Eigen::Matrix<double, 8, kNu> WB8, BtWB8;
    WB8.noalias() = W8.lazyProduct(L.B);  // row 7 is zero
    BtWB8.noalias() = L.Bt8.lazyProduct(WB8.topRows<kNu>());
    MatrixU Quu = L.Luu + BtWB8.topRows<kNu>();
    Quu.diagonal().array() += mu;

    // --- Gains (computeGains): k = Quu^-1 Qu, K^T = Qxu Quu^-1 (box: free-block inverse). The product
    // R = Z A, which does not depend on the gains, is issued right after the factorisation so that it
    // executes in the shadow of the pivot chain's latency.
    VectorU& k = pol.k[i];
    MatrixPU& Kt = pol.Kt[i];
    MatrixP R;
    if (use_box) {
      if (!Quu.allFinite()) return false;
      const VectorU lb = w.problem.u_lower - us[i];
      const VectorU ub = w.problem.u_upper - us[i];
      BoxQpSolution sol;
      const VectorU xinit = w.options.box_qp_crocoddyl_warm_start ? VectorU(prev.k[i]) : VectorU(-prev.k[i]);
      if (!box_qp_solve(Quu, Qu, lb, ub, xinit, w.box_options, sol)) return false;
      detail::gemm16x7<kNp, false>(Z, detail::transposed16(L.At), R.data());
      k = -sol.x;
      for (int j = 0; j < kNu; ++j)
        if (sol.clamped[static_cast<std::size_t>(j)]) Qu(j) = 0.0;
      detail::gemm16x7<kNu, false>(Qxu, detail::col_major(sol.Hff_inv.data(), kNu), Kt.data());  // symmetric
    } else {
      detail::Ldlt7 f;
      const bool pd = detail::ldlt7(Quu, f);
      detail::gemm16x7<kNp, false>(Z, detail::transposed16(L.At), R.data());
      if (!pd) return false;
      MatrixU Hinv;
      detail::ldlt7_inverse(f, Hinv);
      k.noalias() = Hinv.lazyProduct(Qu);
      detail::gemm16x7<kNu, false>(Qxu, detail::col_major(Hinv.data(), kNu), Kt.data());
    }

    // --- Value function: V = Qxx - Qxu K (symmetric by construction) + mu I,  Vx = Qx - K^T Qu
    //     with R = Z A - Kt Qxu^T / 2:  V = Lxx + Phi^T P Phi + R + R^T
    const MatrixPU Kh = -0.5 * Kt;
    detail::gemm16x7<kNp, true>(Kh, detail::transposed16(Qxu), R.data());
    const double vsum = detail::assemble_value_function(L.Lxx, P, R, dt, mu, V);
    p = Qx;
    p.noalias() -= Kt.lazyProduct(Qu);

    // --- updateExpectedImprovement terms
    VectorU& Quuk = w.Quuk[i];
    Quuk.noalias() = Quu.lazyProduct(k);
    dg += Qu.dot(k);
    dq -= k.dot(Quuk);
    if (infeasible) {
      const VectorP& f = w.fs[i];
      VectorP& Pf = w.fVxx[i];
      Pf.noalias() = V.lazyProduct(f);
      p += Pf;
      dg -= p.dot(f);
      dq += f.dot(Pf);
    }
    if (!bounded(vsum, V, p)) return false;
    nxt = 1 - nxt;
  }
  w.active = 1 - w.active;
  w.dg = dg;
  w.dq = dq;
  return true;
}

bool FddpSolver::forward_pass(double alpha, double* cost_try) noexcept {
  FddpWorkspace& w = *ws_;
  const int N = w.problem.N;
  const double dt = w.problem.dt;
  const int trial = 1 - w.cur;
  const auto& xs = w.xs[w.cur];
  const auto& us = w.us[w.cur];
  auto& xt = w.xs[trial];
  auto& ut = w.us[trial];
  auto& xn = w.xnext[trial];
  const PolicyBuffer& pol = w.policy[w.active];
  const bool rollout = w.is_feasible || alpha == 1.0;
  const bool linearise = w.options.reuse_rollout_derivatives && alpha == 1.0;
  const double gap_scale = alpha - 1.0;
  auto& valid = w.dyn_valid[trial];
  const auto& valid_cur = w.dyn_valid[w.cur];
  // Re-linearisation window (all nodes, or relin nodes from relin_start, cyclic).
  const int relin = w.options.rollout_relinearise_nodes;
  const bool partial = linearise && relin >= 0 && relin < N;
  const int win_begin = partial ? w.relin_start % N : 0;
  // Node 0 is always re-linearised: its feedback gain acts on the measurement in MPC.
  auto in_window = [&](int t) noexcept { return !partial || t == 0 || ((t - win_begin + N) % N) < relin; };
  if (partial) w.relin_start = (win_begin + relin) % N;

  double cost = 0.0;
  VectorX xnext = w.problem.x0;
  for (int t = 0; t < N; ++t) {
    const auto i = static_cast<std::size_t>(t);
    VectorX& x = xt[i];
    x = xnext;
    if (!rollout) {
      x.head<kNq>() += gap_scale * w.fs[i].head<kNq>();
      x.tail<kNv>() += gap_scale * w.fs[i].segment<kNv>(kVOff);
    }
    const VectorP dx = padded(x - xs[i]);
    VectorU& u = ut[i];
    u = us[i] - alpha * pol.k[i];
    u.noalias() -= pol.Kt[i].transpose().lazyProduct(dx);
    if (w.box) u = u.cwiseMax(w.problem.u_lower).cwiseMin(w.problem.u_upper);
    bool lin_valid = false;
    if (linearise && (in_window(t) || !valid_cur[i])) {
      RunningLinearisation& lin = w.pool[static_cast<std::size_t>(w.slot[trial][i])];
      running_linearise_dynamics(robot_, dt, x, u, xn[i], lin);
      cost += running_cost(robot_, w.problem.nodes[i], dt, x, u, &lin);  // the kinematics of the same pass
      lin_valid = true;
    } else {
      cost += running_calc(robot_, w.problem.nodes[i], dt, x, u, xn[i]);
      if (linearise) {  // keep the current node's A, B for the trial point (inexact, see SolverOptions)
        const RunningLinearisation& from = w.pool[static_cast<std::size_t>(w.slot[w.cur][i])];
        RunningLinearisation& to = w.pool[static_cast<std::size_t>(w.slot[trial][i])];
        to.At = from.At;
        to.B = from.B;
        to.Bt8 = from.Bt8;
        lin_valid = true;
      }
    }
    valid[i] = lin_valid;
    if (!(cost < kHuge) || !bounded(xn[i])) {
      for (int j = t; j < N; ++j) valid[static_cast<std::size_t>(j)] = false;
      return false;
    }
    xnext = xn[i];
  }
  VectorX& xN = xt[static_cast<std::size_t>(N)];
  xN = xnext;
  if (!rollout) {
    xN.head<kNq>() += gap_scale * w.fs[static_cast<std::size_t>(N)].head<kNq>();
    xN.tail<kNv>() += gap_scale * w.fs[static_cast<std::size_t>(N)].segment<kNv>(kVOff);
  }
  cost += terminal_calc(robot_, w.problem.nodes[static_cast<std::size_t>(N)], xN);
  if (!(cost < kHuge)) return false;
  w.cost_try = cost;
  if (cost_try != nullptr) *cost_try = cost;
  return true;
}

void FddpSolver::expected_improvement(double& d1, double& d2) const noexcept {
  const FddpWorkspace& w = *ws_;
  double dv = 0.0;
  if (!w.is_feasible) {
    const auto& xs = w.xs[w.cur];
    const auto& xt = w.xs[1 - w.cur];
    for (int k = 0; k <= w.problem.N; ++k) {
      const auto i = static_cast<std::size_t>(k);
      dv -= w.fVxx[i].dot(padded(xs[i] - xt[i]));
    }
  }
  d1 = w.dg + dv;
  d2 = w.dq - 2.0 * dv;
}

// ================================================================================================
// Results
// ================================================================================================

int FddpSolver::horizon() const noexcept { return ws_->problem.N; }
const OcpProblem& FddpSolver::problem() const noexcept { return ws_->problem; }
const SolverOptions& FddpSolver::options() const noexcept { return ws_->options; }
const SolveInfo& FddpSolver::info() const noexcept { return ws_->info; }

std::span<const VectorX> FddpSolver::xs() const noexcept {
  return {ws_->xs[ws_->cur].data(), static_cast<std::size_t>(ws_->problem.N + 1)};
}
std::span<const VectorU> FddpSolver::us() const noexcept {
  return {ws_->us[ws_->cur].data(), static_cast<std::size_t>(ws_->problem.N)};
}
const VectorU& FddpSolver::feedforward(int k) const noexcept {
  return ws_->policy[ws_->active].k[static_cast<std::size_t>(k)];
}
MatrixUX FddpSolver::feedback(int k) const noexcept {
  const MatrixPU& Kt = ws_->policy[ws_->active].Kt[static_cast<std::size_t>(k)];
  MatrixUX K;
  K.leftCols<kNq>() = Kt.topRows<kNq>().transpose();
  K.rightCols<kNv>() = Kt.middleRows<kNv>(kVOff).transpose();
  return K;
}
VectorX FddpSolver::gap(int k) const noexcept {
  VectorX g;
  unpad(ws_->fs[static_cast<std::size_t>(k)], g);
  return g;
}
std::span<const VectorX> FddpSolver::trial_xs() const noexcept {
  return {ws_->xs[1 - ws_->cur].data(), static_cast<std::size_t>(ws_->problem.N + 1)};
}
std::span<const VectorU> FddpSolver::trial_us() const noexcept {
  return {ws_->us[1 - ws_->cur].data(), static_cast<std::size_t>(ws_->problem.N)};
}
std::span<const IterationRecord> FddpSolver::iteration_log() const noexcept {
  return {ws_->log.data(), static_cast<std::size_t>(ws_->log_size)};
}

}  // namespace iiwa_solver
