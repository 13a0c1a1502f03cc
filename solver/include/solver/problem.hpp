// The optimal control problem (the immutable "model" of the Model/Data split):
//
//   min_{x_0..N, u_0..N-1}  sum_{k<N} dt l_k(x_k, u_k) + l_N(x_N)
//   s.t.  x_0 = x0,  x_{k+1} = f(x_k, u_k)  (symplectic Euler: v+ = v + dt a(q,v,u), q+ = q + dt v+),
//         u_lower <= u_k <= u_upper        (only when has_torque_limits: box-FDDP)
//
// Fixed capacity (kMaxHorizon running nodes), no heap: a problem can be copied or updated in place.
#pragma once

#include <array>

#include "solver/costs.hpp"

namespace solver {

struct OcpProblem {
  int N = 0;       // number of running nodes, 1 <= N <= kMaxHorizon
  double dt = 0.;  // time step (s), > 0
  VectorX x0 = VectorX::Zero();
  std::array<NodeCosts, kMaxHorizon + 1> nodes;  // 0..N-1 running, N terminal
  bool has_torque_limits = false;
  VectorU u_lower = VectorU::Zero();
  VectorU u_upper = VectorU::Zero();

  NodeCosts& running(int k) { return nodes[static_cast<std::size_t>(k)]; }
  NodeCosts& terminal() { return nodes[static_cast<std::size_t>(N)]; }
  const NodeCosts& node(int k) const { return nodes[static_cast<std::size_t>(k)]; }
  // Sets nodes 0..N-1 to `running` and node N to `terminal`.
  void set_costs(const NodeCosts& running, const NodeCosts& terminal);
};

// Why a problem is invalid (Status::InvalidInput), for messages. node = -1 when not node-specific.
struct ProblemError {
  const char* field = nullptr;  // nullptr: valid
  int node = -1;
};
ProblemError validate_problem(const OcpProblem& p) noexcept;

}  // namespace solver
