// FddpSolver set-up (maths in fddp.hpp): the workspace, init and options, the updates between solves,
// the warm-start shifts for MPC, and the results. The solve loop and its phases are in fddp.cpp.
#include <algorithm>
#include <cmath>

#include "fddp_workspace.hpp"

namespace solver {


using generic::detail::kAlphas;
using generic::detail::kNumAlphas;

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

int max_backward_passes(const SolverOptions& o) noexcept {
  // compute_direction's schedule: a pass at mu, then mu = min(mu * factor, reg_max), until reg_max.
  int passes = 0;
  double mu = o.reg_min;
  do {
    ++passes;
    mu = std::min(mu * o.reg_increase_factor, o.reg_max);
  } while (mu < o.reg_max);
  return passes;
}

namespace generic {

namespace {

// a <- c a + phi b for the robot quantities the cost terms read (the first-order values at the
// interpolated point, as for A and B).
template <int Nq>
void interpolate_kinematics(NodeKinematics<Nq>& a, const NodeKinematics<Nq>& b, double c, double phi) noexcept {
  a.p = c * a.p + phi * b.p;
  a.J = c * a.J + phi * b.J;
  a.vel = c * a.vel + phi * b.vel;
  a.dvel_dq = c * a.dvel_dq + phi * b.dvel_dq;
  a.dvel_dv = c * a.dvel_dv + phi * b.dvel_dv;
  a.g = c * a.g + phi * b.g;
  a.dg_dq = c * a.dg_dq + phi * b.dg_dq;
}

}  // namespace

namespace {
BoxQpOptions box_qp_options(const SolverOptions& o) noexcept {
  return {o.box_qp_max_iterations, o.box_qp_th_acceptstep, o.box_qp_th_grad, 0.0, o.force.box_qp_max_iterations};
}
}  // namespace

// ================================================================================================
// Set-up and updates
// ================================================================================================

template <int Nq>
FddpSolver<Nq>::FddpSolver(const RobotModel<Nq>& robot) : robot_(robot), ws_(std::make_unique<FddpWorkspace<Nq>>()) {
  ws_->robot = &robot;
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

template <int Nq>
FddpSolver<Nq>::~FddpSolver() = default;

template <int Nq>
void FddpSolver<Nq>::resolve_references(NodeCosts<Nq>& c) const noexcept {
  if (c.control_ref == ControlReference::GravityQ0) {
    const VectorQ<Nq> q0 = ws_->problem.x0.template head<kNq<Nq>>();
    robot_.gravity(q0, c.control_ref_value);
    c.control_ref = ControlReference::Constant;
  }
}

template <int Nq>
Status FddpSolver<Nq>::init(const OcpProblem<Nq>& problem, const SolverOptions& options) noexcept {
  if (worker_busy()) return Status::Timeout;
  if (validate_problem(problem).field != nullptr || validate_options(options) != nullptr)
    return Status::InvalidInput;
  FddpWorkspace<Nq>& w = *ws_;
  w.problem = problem;
  w.options = options;
  for (int k = 0; k <= problem.N; ++k) resolve_references(w.problem.nodes[static_cast<std::size_t>(k)]);
  w.box = problem.has_torque_limits;
  w.box_options = box_qp_options(options);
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
  w.full_step_accepted = true;
  w.direction_ready = false;
  initialised_ = true;
  set_quasi_static_guess();
  return Status::Ok;
}

template <int Nq>
Status FddpSolver<Nq>::set_options(const SolverOptions& options) noexcept {
  if (validate_options(options) != nullptr) return Status::InvalidInput;
  ws_->options = options;
  ws_->box_options = box_qp_options(options);
  return Status::Ok;
}

template <int Nq>
Status FddpSolver<Nq>::set_x0(const VectorX<Nq>& x0) noexcept {
  if (!initialised_) return Status::NotInitialised;
  if (!x0.allFinite()) return Status::InvalidInput;
  ws_->problem.x0 = x0;
  return Status::Ok;
}

template <int Nq>
Status FddpSolver<Nq>::set_node_costs(int k, const NodeCosts<Nq>& costs) noexcept {
  if (!initialised_) return Status::NotInitialised;
  if (worker_busy()) return Status::Timeout;
  if (k < 0 || k > ws_->problem.N || validate_node_costs(costs) != nullptr) return Status::InvalidInput;
  NodeCosts<Nq>& c = ws_->problem.nodes[static_cast<std::size_t>(k)];
  c = costs;
  resolve_references(c);
  return Status::Ok;
}

template <int Nq>
Status FddpSolver<Nq>::set_ee_position(int k, double weight, const Vector3& target) noexcept {
  if (!initialised_) return Status::NotInitialised;
  if (worker_busy()) return Status::Timeout;
  if (k < 0 || k > ws_->problem.N || !std::isfinite(weight) || weight < 0.0 || !target.allFinite())
    return Status::InvalidInput;
  NodeCosts<Nq>& c = ws_->problem.nodes[static_cast<std::size_t>(k)];
  c.ee_position_weight = weight;
  c.ee_position_target = target;
  return Status::Ok;
}

template <int Nq>
Status FddpSolver<Nq>::set_ee_velocity_weight(int k, double weight) noexcept {
  if (!initialised_) return Status::NotInitialised;
  if (worker_busy()) return Status::Timeout;
  if (k < 0 || k > ws_->problem.N || !std::isfinite(weight) || weight < 0.0) return Status::InvalidInput;
  ws_->problem.nodes[static_cast<std::size_t>(k)].ee_velocity_weight = weight;
  return Status::Ok;
}

template <int Nq>
void FddpSolver<Nq>::set_quasi_static_guess() noexcept {
  if (worker_busy()) return;
  FddpWorkspace<Nq>& w = *ws_;
  const int N = w.problem.N;
  VectorU<Nq> g;
  const VectorQ<Nq> q0 = w.problem.x0.template head<kNq<Nq>>();
  robot_.gravity(q0, g);
  for (int k = 0; k <= N; ++k) w.xs[w.cur][static_cast<std::size_t>(k)] = w.problem.x0;
  for (int k = 0; k < N; ++k) w.us[w.cur][static_cast<std::size_t>(k)] = g;
  w.dyn_valid[w.cur].fill(false);
  w.is_feasible = false;
  w.direction_ready = false;
}

template <int Nq>
void FddpSolver<Nq>::invalidate_linearisation() noexcept {
  if (worker_busy()) return;
  ws_->dyn_valid[0].fill(false);
  ws_->dyn_valid[1].fill(false);
}

template <int Nq>
void FddpSolver<Nq>::shift_warm_start() noexcept {
  if (worker_busy()) return;
  FddpWorkspace<Nq>& w = *ws_;
  const int N = w.problem.N;
  auto [xs, us, xn, slot, valid] = detail::accepted(w);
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
  w.direction_ready = false;
}

template <int Nq>
Status FddpSolver<Nq>::shift_warm_start(double phi, bool keep_linearisation) noexcept {
  if (!initialised_) return Status::NotInitialised;
  if (worker_busy()) return Status::Timeout;
  if (!(phi >= 0.0 && phi <= 1.0)) return Status::InvalidInput;
  FddpWorkspace<Nq>& w = *ws_;
  const int N = w.problem.N;
  auto [xs, us, xn, slot, valid] = detail::accepted(w);
  const double c = 1.0 - phi;
  // In place, front to back: node k reads node k + 1 before node k + 1 is updated.
  for (int k = 0; k + 1 < N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const bool interpolate = keep_linearisation && valid[i] && valid[i + 1];
    RunningLinearisation<Nq>* kin_of = nullptr;  // node k's robot quantities, interpolated with its point
    if (interpolate) {
      RunningLinearisation<Nq>& a = w.pool[static_cast<std::size_t>(slot[i])];
      const RunningLinearisation<Nq>& b = w.pool[static_cast<std::size_t>(slot[i + 1])];
      a.At = c * a.At + phi * b.At;
      a.B = c * a.B + phi * b.B;
      a.Bt8 = c * a.Bt8 + phi * b.Bt8;
      xn[i] = c * xn[i] + phi * xn[i + 1];
      // The cost terms' robot quantities too, when both are those of their nodes' points.
      if ((a.kin_at.array() == xs[i].array()).all() && (b.kin_at.array() == xs[i + 1].array()).all()) {
        interpolate_kinematics(a.kin, b.kin, c, phi);
        kin_of = &a;
      }
    }
    xs[i] = c * xs[i] + phi * xs[i + 1];
    if (kin_of != nullptr) kin_of->kin_at = xs[i];
    us[i] = c * us[i] + phi * us[i + 1];
    valid[i] = interpolate;
  }
  const auto last = static_cast<std::size_t>(N - 1);  // x_{N-1} moves toward the held x_N, u_{N-1} is held
  xs[last] = c * xs[last] + phi * xs[last + 1];
  valid[last] = false;
  if (!keep_linearisation) valid.fill(false);
  w.is_feasible = false;
  w.direction_ready = false;
  return Status::Ok;
}

template <int Nq>
bool FddpSolver<Nq>::direction_ready() const noexcept { return ws_->direction_ready; }

// u = u_0 - k_0 - K_0 (x - x_0), the same operations as the rollout's first node (trial_point with
// alpha = 1), so the two agree bitwise.
template <int Nq>
void FddpSolver<Nq>::first_control(const VectorX<Nq>& x, VectorU<Nq>& u) const noexcept {
  const FddpWorkspace<Nq>& w = *ws_;
  const PolicyBuffer<Nq>& pol = w.policy[w.active];
  const VectorP dx = detail::padded<Nq>(x - w.xs[w.cur][0]);
  u = w.us[w.cur][0] - (w.direction_ready ? 1.0 : 0.0) * pol.k[0];
  u.noalias() -= pol.Kt[0].transpose().lazyProduct(dx);
  if (w.box) u = u.cwiseMax(w.problem.u_lower).cwiseMin(w.problem.u_upper);
}

template <int Nq>
void FddpSolver<Nq>::set_deadline(std::chrono::steady_clock::time_point t) noexcept {
  ws_->has_deadline = true;
  ws_->deadline = t;
}
template <int Nq>
void FddpSolver<Nq>::clear_deadline() noexcept { ws_->has_deadline = false; }

template <int Nq>
void FddpSolver<Nq>::set_node_hook(NodeHook hook, void* user) noexcept {
  if (worker_busy()) return;
  ws_->node_hook = hook;
  ws_->node_hook_user = user;
}

template <int Nq>
bool FddpSolver<Nq>::set_node_worker(NodeWorker* worker) noexcept {
  if (worker_busy()) return false;
  if (worker != nullptr && !worker->running()) return false;
  ws_->worker = worker;
  return true;
}

template <int Nq>
NodeWorker* FddpSolver<Nq>::node_worker() const noexcept { return ws_->worker; }

template <int Nq>
bool FddpSolver<Nq>::node_worker_idle() const noexcept { return ws_->worker == nullptr || ws_->worker->idle(); }

// A call while the worker still runs a job it missed the barrier of: refused (nothing changes), recorded
// as a budget cut.
template <int Nq>
bool FddpSolver<Nq>::worker_busy() noexcept {
  FddpWorkspace<Nq>& w = *ws_;
  if (w.worker == nullptr || w.worker->idle()) return false;
  w.cut = true;
  w.info.status = Status::Timeout;
  w.info.budget_cut = true;
  w.info.worker_missed = false;  // not a new miss: the one that is still running
  w.info.backward_passes = w.info.forward_passes = w.info.derivative_passes = w.info.linearised_nodes = 0;
  return true;
}

// ================================================================================================
// Results
// ================================================================================================

template <int Nq>
int FddpSolver<Nq>::horizon() const noexcept { return ws_->problem.N; }
template <int Nq>
const OcpProblem<Nq>& FddpSolver<Nq>::problem() const noexcept { return ws_->problem; }
template <int Nq>
const SolverOptions& FddpSolver<Nq>::options() const noexcept { return ws_->options; }
template <int Nq>
const SolveInfo& FddpSolver<Nq>::info() const noexcept { return ws_->info; }

template <int Nq>
std::span<const VectorX<Nq>> FddpSolver<Nq>::xs() const noexcept {
  return {ws_->xs[ws_->cur].data(), static_cast<std::size_t>(ws_->problem.N + 1)};
}
template <int Nq>
std::span<const VectorU<Nq>> FddpSolver<Nq>::us() const noexcept {
  return {ws_->us[ws_->cur].data(), static_cast<std::size_t>(ws_->problem.N)};
}
template <int Nq>
const VectorU<Nq>& FddpSolver<Nq>::feedforward(int k) const noexcept {
  return ws_->policy[ws_->active].k[static_cast<std::size_t>(k)];
}
template <int Nq>
MatrixUX<Nq> FddpSolver<Nq>::feedback(int k) const noexcept {
  const MatrixPU<Nq>& Kt = ws_->policy[ws_->active].Kt[static_cast<std::size_t>(k)];
  MatrixUX<Nq> K;
  K.template leftCols<kNq<Nq>>() = Kt.template topRows<kNq<Nq>>().transpose();
  K.template rightCols<kNv<Nq>>() = Kt.template middleRows<kNv<Nq>>(kVOff).transpose();
  return K;
}
template <int Nq>
VectorX<Nq> FddpSolver<Nq>::gap(int k) const noexcept {
  VectorX<Nq> g;
  unpad<Nq>(ws_->fs[static_cast<std::size_t>(k)], g);
  return g;
}
template <int Nq>
std::span<const VectorX<Nq>> FddpSolver<Nq>::trial_xs() const noexcept {
  return {ws_->xs[1 - ws_->cur].data(), static_cast<std::size_t>(ws_->problem.N + 1)};
}
template <int Nq>
std::span<const VectorU<Nq>> FddpSolver<Nq>::trial_us() const noexcept {
  return {ws_->us[1 - ws_->cur].data(), static_cast<std::size_t>(ws_->problem.N)};
}
template <int Nq>
std::span<const IterationRecord> FddpSolver<Nq>::iteration_log() const noexcept {
  return {ws_->log.data(), static_cast<std::size_t>(ws_->log_size)};
}

// The class, with the members defined here (the only explicit instantiation of the class: fddp.cpp
// instantiates the public members it defines one by one).
#define SOLVER_INSTANTIATE(Nq) template class FddpSolver<Nq>;
SOLVER_JOINT_COUNTS(SOLVER_INSTANTIATE)
#undef SOLVER_INSTANTIATE

}  // namespace generic

}  // namespace solver
