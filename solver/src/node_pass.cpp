#include "node_pass.hpp"

#include <algorithm>
#include <chrono>

namespace solver::generic::detail {

namespace {

using Clock = std::chrono::steady_clock;

template <int Nq>
inline bool same_point(const VectorX<Nq>& xa, const VectorU<Nq>& ua, const VectorX<Nq>& xb, const VectorU<Nq>& ub) noexcept {
  return xa == xb && ua == ub;  // bitwise (NaN never equal)
}

// Node k would copy node k - 1's linearisation (both unlinearised, the same point).
template <int Nq>
bool copies_predecessor(const FddpWorkspace<Nq>& w, int k) noexcept {
  if (k == 0) return false;
  const auto i = static_cast<std::size_t>(k);
  const auto& valid = w.dyn_valid[w.cur];
  const auto& xs = w.xs[w.cur];
  const auto& us = w.us[w.cur];
  return !valid[i] && !valid[i - 1] && same_point(xs[i], us[i], xs[i - 1], us[i - 1]);
}

std::int64_t to_ns(Clock::time_point t) noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
}

// Node k's dynamics (unless kept or copied) and cost terms; its sums into w.node_sums[k].
template <int Nq>
void derive_node(FddpWorkspace<Nq>& w, int k, bool copy, int& linearised) noexcept {
  const auto i = static_cast<std::size_t>(k);
  const auto& xs = w.xs[w.cur];
  const auto& us = w.us[w.cur];
  auto& xn = w.xnext[w.cur];
  auto& valid = w.dyn_valid[w.cur];
  const auto& slot = w.slot[w.cur];
  RunningLinearisation<Nq>& L = w.pool[static_cast<std::size_t>(slot[i])];
  NodeSums& s = w.node_sums[i];
  s.check_dynamics = 0.0;
  if (!valid[i]) {
    if (copy) {
      const RunningLinearisation<Nq>& P = w.pool[static_cast<std::size_t>(slot[i - 1])];
      L.At = P.At;
      L.B = P.B;
      L.Bt8 = P.Bt8;
      L.kin = P.kin;  // the cost terms' robot quantities of the same point
      L.kin_at = P.kin_at;
      xn[i] = xn[i - 1];
    } else {
      node_hook(w, k);
      running_linearise_dynamics(*w.robot, w.problem.dt, xs[i], us[i], xn[i], L);
      ++linearised;
    }
    s.check_dynamics = L.At.sum() + L.B.sum() + xn[i].sum();
    valid[i] = true;
  }
  s.cost = running_linearise_costs(*w.robot, w.problem.nodes[i], w.problem.dt, xs[i], us[i], L);
  s.check_costs = L.Lx.sum() + L.Lu.sum() + L.Lxx.diagonal().sum() + L.Lxu.sum();
}

// The nodes [r.begin, r.end) in order; stops before a node once r's deadline has passed.
template <int Nq>
void derive_range(FddpWorkspace<Nq>& w, NodeRange& r) noexcept {
  const auto& valid = w.dyn_valid[w.cur];
  const auto& xs = w.xs[w.cur];
  const auto& us = w.us[w.cur];
  bool prev_exact = false;  // node k - 1 was linearised at its point in this pass
  for (int k = r.begin; k < r.end; ++k) {
    if (r.has_deadline && Clock::now() >= r.deadline) {
      r.cut = true;
      return;
    }
    const auto i = static_cast<std::size_t>(k);
    const bool copy = prev_exact && same_point(xs[i], us[i], xs[i - 1], us[i - 1]);
    prev_exact = !valid[i];
    derive_node(w, k, copy, r.linearised);
  }
}

// The worker's job: its share of the nodes.
template <int Nq>
void worker_job(void* context) noexcept {
  FddpWorkspace<Nq>& w = *static_cast<FddpWorkspace<Nq>*>(context);
  derive_range(w, w.worker_range);
}

// The caller's wait for the worker; false when it missed its barrier.
template <int Nq>
bool join_worker(FddpWorkspace<Nq>& w, std::int64_t release_ns) noexcept {
  const std::int64_t until = w.has_deadline ? to_ns(w.deadline) + kWorkerGraceNs : release_ns + w.worker->stall_limit_ns();
  if (w.worker->wait_until(until)) return true;
  w.info.worker_missed = true;
  return false;
}

}  // namespace

template <int Nq>
int node_pass_split(const FddpWorkspace<Nq>& w) noexcept {
  const int N = w.problem.N;
  const auto& valid = w.dyn_valid[w.cur];
  auto weight = [&](int k) noexcept { return valid[static_cast<std::size_t>(k)] ? 1 : 3; };
  int total = 1;  // the terminal node, on the calling thread
  for (int k = 0; k < N; ++k) total += weight(k);
  int split = 0, mine = 1;
  while (split < N && 2 * (mine + weight(split)) <= total) mine += weight(split++);
  split = std::max(split, 1);
  while (split < N && copies_predecessor(w, split)) ++split;
  return split;
}

template <int Nq>
bool node_pass(FddpWorkspace<Nq>& w, double& cost, double& check) noexcept {
  const int N = w.problem.N;
  NodeRange mine{0, N, w.has_deadline, w.deadline, 0, false};
  const int split = w.worker != nullptr && N >= 2 ? node_pass_split(w) : N;
  const bool parallel = split < N;
  std::int64_t release_ns = 0;
  if (parallel) {
    w.worker_range = NodeRange{split, N, w.has_deadline, w.deadline, 0, false};
    mine.end = split;
    release_ns = NodeWorker::now_ns();
    w.worker->release(&worker_job<Nq>, &w, release_ns);
  }
  derive_range(w, mine);
  const auto n = static_cast<std::size_t>(N);
  double cost_T = 0.0;
  if (!mine.cut) cost_T = terminal_linearise(*w.robot, w.problem.nodes[n], w.xs[w.cur][n], w.lin_T);
  const bool joined = !parallel || join_worker(w, release_ns);
  w.info.linearised_nodes += mine.linearised + (parallel && joined ? w.worker_range.linearised : 0);
  if (mine.cut || !joined || (parallel && w.worker_range.cut)) {
    w.cut = true;
    w.info.budget_cut = true;
    return false;
  }
  cost = 0.0;
  check = 0.0;
  for (int k = 0; k < N; ++k) {
    const NodeSums& s = w.node_sums[static_cast<std::size_t>(k)];
    check += s.check_dynamics;
    check += s.check_costs;
    cost += s.cost;
  }
  cost += cost_T;
  check += w.lin_T.Lx.sum() + w.lin_T.Lxx.sum();
  return true;
}

#define SOLVER_INSTANTIATE(Nq)                                      \
  template int node_pass_split(const FddpWorkspace<Nq>&) noexcept; \
  template bool node_pass(FddpWorkspace<Nq>&, double&, double&) noexcept;
SOLVER_JOINT_COUNTS(SOLVER_INSTANTIATE)
#undef SOLVER_INSTANTIATE

}  // namespace solver::generic::detail
