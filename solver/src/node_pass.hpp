// The derivative phase's loop over the running nodes (FddpSolver::compute_derivatives) and its partition
// between the calling thread and the optional node worker (solver/node_worker.hpp).
//
// Node k: its dynamics linearised at (x_k, u_k) unless kept from the rollout (dyn_valid), or copied from
// node k - 1 when that node was just linearised at the same point (the quasi-static guess), then its cost
// terms. The nodes are independent but for that copy, so with a worker the calling thread takes nodes
// [0, s) and the terminal node and the worker [s, N): s balances the two shares (a node whose dynamics
// are linearised counts three) and is moved past any node that would copy its predecessor. Each node's
// cost and finiteness terms are stored and summed in node order afterwards: the results are bit for bit
// those of one thread, whatever the split and whichever thread ran a node.
//
// Bounds: the deadline (set_deadline) is checked before every node by both threads. The calling thread
// waits for the worker until the deadline plus kWorkerGraceNs (the worker stops within one node's work
// of it), without a deadline until the worker's stall limit after the release (NodeWorker, 1 ms by
// default). A worker that has not finished
// by then has missed its barrier: the pass is cut (Timeout, budget_cut, SolveInfo::worker_missed) and the
// worker's nodes are not taken over (it may still be writing them); until it is idle again every
// solver call that touches the nodes returns Timeout (FddpSolver::worker_busy).
#pragma once

#include <cstdint>

#include "fddp_workspace.hpp"

namespace solver::generic::detail {

inline constexpr std::int64_t kWorkerGraceNs = 20'000;  // after the deadline

// The first node the worker takes (N: none, the calling thread does them all).
template <int Nq>
int node_pass_split(const FddpWorkspace<Nq>& w) noexcept;

// Every running node and the terminal node: cost (sum of the node values) and check (NaN/Inf anywhere in
// the derivatives propagates into it). false when the deadline cut the pass or the worker missed its
// barrier (w.cut is then set; a non-finite result is the caller's test on cost and check).
template <int Nq>
bool node_pass(FddpWorkspace<Nq>& w, double& cost, double& check) noexcept;

}  // namespace solver::generic::detail
