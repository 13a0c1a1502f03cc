// Private: the FddpSolver's workspace (the "Data" of its Model/Data split), allocated once by the
// constructor, and the small helpers the solver's two sources share (fddp.cpp: the solve loop and its
// phases; fddp_setup.cpp: set-up, updates between solves, warm-start shifts and results).
#pragma once

#include <array>
#include <chrono>
#include <cmath>

#include "solver/box_qp.hpp"
#include "solver/fddp.hpp"
#include "solver/node.hpp"
#include "solver/node_worker.hpp"
#include "kernels.hpp"

namespace solver::generic {

namespace detail {

inline constexpr int kNumAlphas = kLineSearchTrials;
inline constexpr double kAlphas[kNumAlphas] = {1.0,     0.5,      0.25,      0.125,      0.0625,
                                               0.03125, 0.015625, 0.0078125, 0.00390625, 0.001953125};
inline constexpr double kHuge = 1e30;  // Crocoddyl's raiseIfNaN threshold

template <int Nq>
inline VectorP padded(const VectorX<Nq>& x) noexcept {
  VectorP p;
  pad<Nq>(x, p);
  return p;
}

// pad(a - b, out); with AVX-512 (AVX2) as two (four) whole-register stores, so that a wide load of out
// right after is forwarded from them (from the narrower pieces pad() stores it is not: it waits for them).
template <int Nq>
inline void pad_difference(const VectorX<Nq>& a, const VectorX<Nq>& b, VectorP& out) noexcept {
#if defined(__AVX512F__)
  constexpr __mmask8 m = static_cast<__mmask8>((1u << Nq) - 1u);
  const __m512d q = _mm512_sub_pd(_mm512_maskz_loadu_pd(m, a.data()), _mm512_maskz_loadu_pd(m, b.data()));
  const __m512d v = _mm512_sub_pd(_mm512_maskz_loadu_pd(m, a.data() + Nq), _mm512_maskz_loadu_pd(m, b.data() + Nq));
  _mm512_storeu_pd(out.data(), q);
  _mm512_storeu_pd(out.data() + kVOff, v);
#elif defined(__AVX2__)
  // four whole-register stores; the masked loads read nothing past the Nq entries of each half
  const __m256i lane = _mm256_setr_epi64x(0, 1, 2, 3);
  const __m256i lo = _mm256_cmpgt_epi64(_mm256_set1_epi64x(Nq), lane);
  const __m256i hi = _mm256_cmpgt_epi64(_mm256_set1_epi64x(Nq - 4), lane);
  const double* pa = a.data();
  const double* pb = b.data();
  double* o = out.data();
  _mm256_storeu_pd(o, _mm256_sub_pd(_mm256_maskload_pd(pa, lo), _mm256_maskload_pd(pb, lo)));
  _mm256_storeu_pd(o + 4, _mm256_sub_pd(_mm256_maskload_pd(pa + 4, hi), _mm256_maskload_pd(pb + 4, hi)));
  _mm256_storeu_pd(o + kVOff, _mm256_sub_pd(_mm256_maskload_pd(pa + Nq, lo), _mm256_maskload_pd(pb + Nq, lo)));
  _mm256_storeu_pd(o + kVOff + 4, _mm256_sub_pd(_mm256_maskload_pd(pa + Nq + 4, hi), _mm256_maskload_pd(pb + Nq + 4, hi)));
#else
  pad<Nq>(a - b, out);
#endif
}

// Crocoddyl's raiseIfNaN on a state: NaN/Inf or an entry beyond 1e30 fails.
template <int Nq>
inline bool bounded(const VectorX<Nq>& x) noexcept {
  for (int i = 0; i < kNx<Nq>; ++i)
    if (!(std::abs(x(i)) < kHuge)) return false;
  return true;
}

}  // namespace detail

template <int Nq>
struct PolicyBuffer {
  std::array<VectorU<Nq>, kMaxHorizon> k;
  std::array<MatrixPU<Nq>, kMaxHorizon> Kt;  // K^T in the padded layout (u = u_k - k - Kt^T dx)
};

// One thread's share of the derivative phase's nodes (node_pass.cpp): [begin, end), the deadline it
// checks before each node (a copy: the worker never reads the solver's), what it did.
struct NodeRange {
  int begin = 0, end = 0;
  bool has_deadline = false;
  std::chrono::steady_clock::time_point deadline{};
  int linearised = 0;  // dynamics linearisations (SolveInfo::linearised_nodes)
  bool cut = false;    // stopped at the deadline
};

// A node's terms of the derivative phase's sums, added in node order after the pass (node_pass.cpp), so
// that the sums do not depend on which thread did the node.
struct NodeSums {
  double cost = 0.0;
  double check_dynamics = 0.0;  // the finiteness check's terms of a linearisation done in this pass
  double check_costs = 0.0;
};

// Per-node terms of the expected improvement (fddp.hpp), summed by update_expected_improvement().
struct ImprovementTerms {
  double Qu_k = 0.0;     // Q_u . k
  double k_Quu_k = 0.0;  // k . Q_uu k
  double Vx_f = 0.0;     // V_x . f          (infeasible only)
  double f_Vxx_f = 0.0;  // f . V_xx f       (infeasible only)
};

template <int Nq>
struct FddpWorkspace {
  OcpProblem<Nq> problem;
  SolverOptions options;
  SolveInfo info;
  BoxQpOptions box_options;

  // Trajectories, double-buffered: [cur] is the accepted one, [1 - cur] the line-search trial.
  std::array<VectorX<Nq>, kMaxHorizon + 1> xs[2];
  std::array<VectorU<Nq>, kMaxHorizon> us[2];
  std::array<VectorX<Nq>, kMaxHorizon> xnext[2];  // f(x_k, u_k) of each buffer
  int cur = 0;

  // Node linearisations live in a pool addressed through slot[buffer][node], so that the trial rollout
  // can linearise the dynamics next to the accepted trajectory, and a shift only moves indices.
  // dyn_valid[buffer][node]: the slot's dynamics part (A, B, xnext) belongs to (xs, us)[buffer][node].
  std::array<RunningLinearisation<Nq>, 2 * kMaxHorizon> pool;
  std::array<int, kMaxHorizon> slot[2];
  std::array<bool, kMaxHorizon> dyn_valid[2];
  TerminalLinearisation lin_T;
  std::array<VectorP, kMaxHorizon + 1> fs;  // gaps (padded)

  // The backward pass's products: the policy (double buffered, [active] is the last complete pass),
  // Q_u (clamped entries zeroed by box-FDDP), V_xx,k f_k (for the line-search expectation) and the
  // expected-improvement terms.
  PolicyBuffer<Nq> policy[2];
  int active = 0;
  std::array<VectorU<Nq>, kMaxHorizon> Qu;
  std::array<VectorP, kMaxHorizon + 1> fVxx;
  std::array<ImprovementTerms, kMaxHorizon + 1> terms;

  double cost = 0.0, cost_try = 0.0;
  double preg = 0.0;
  double dg = 0.0, dq = 0.0;  // updateExpectedImprovement terms
  double dv_try = 0.0;        // the last rollout's sum of V_xx,k f_k . (x^_k - x_k) (expected_improvement)
  double stop = 0.0, steplength = 0.0, gap_norm = 0.0;
  bool is_feasible = false, was_feasible = false;
  bool box = false;
  bool full_step_accepted = true;  // the last accepted step had alpha = 1 (rollout linearisation rule)
  int relin_start = 0;             // first node of the rollout's re-linearisation window
  bool direction_ready = false;    // policy[active].k belongs to the current trajectory (RTI)

  // Deadline (set_deadline) and whether it cut the current call; the test hook (set_node_hook).
  bool has_deadline = false;
  std::chrono::steady_clock::time_point deadline{};
  bool cut = false;
  typename FddpSolver<Nq>::NodeHook node_hook = nullptr;
  void* node_hook_user = nullptr;

  // The derivative phase's node pass (node_pass.cpp): the robot, each node's sums, the optional worker
  // (set_node_worker) and its share.
  const RobotModel<Nq>* robot = nullptr;
  std::array<NodeSums, kMaxHorizon> node_sums;
  NodeWorker* worker = nullptr;
  NodeRange worker_range;

  std::array<IterationRecord, kMaxLoggedIterations> log;
  int log_size = 0;
};

namespace detail {

// True (and the call marked as cut) once the deadline has passed; one clock read when a deadline is set.
template <int Nq>
inline bool past_deadline(FddpWorkspace<Nq>& w) noexcept {
  if (!w.has_deadline || std::chrono::steady_clock::now() < w.deadline) return false;
  w.cut = true;
  w.info.budget_cut = true;
  return true;
}

template <int Nq>
inline void node_hook(const FddpWorkspace<Nq>& w, int node) noexcept {
  if (w.node_hook != nullptr) w.node_hook(node, w.node_hook_user);
}

// The accepted trajectory's node arrays (buffer [cur]), for the warm-start shifts.
template <int Nq>
struct AcceptedTrajectory {
  std::array<VectorX<Nq>, kMaxHorizon + 1>& xs;
  std::array<VectorU<Nq>, kMaxHorizon>& us;
  std::array<VectorX<Nq>, kMaxHorizon>& xnext;
  std::array<int, kMaxHorizon>& slot;
  std::array<bool, kMaxHorizon>& dyn_valid;
};
template <int Nq>
inline AcceptedTrajectory<Nq> accepted(FddpWorkspace<Nq>& w) noexcept {
  return {w.xs[w.cur], w.us[w.cur], w.xnext[w.cur], w.slot[w.cur], w.dyn_valid[w.cur]};
}

}  // namespace detail

}  // namespace solver::generic
