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

// Why a problem is invalid (Status::InvalidInput), for messages. node = -1 when not node-specific.
struct ProblemError {
  const char* field = nullptr;  // nullptr: valid
  int node = -1;
};

namespace generic {

template <int Nq>
struct OcpProblem {
  int N = 0;       // number of running nodes, 1 <= N <= kMaxHorizon
  double dt = 0.;  // time step (s), > 0
  VectorX<Nq> x0 = VectorX<Nq>::Zero();
  std::array<NodeCosts<Nq>, kMaxHorizon + 1> nodes;  // 0..N-1 running, N terminal
  bool has_torque_limits = false;
  VectorU<Nq> u_lower = VectorU<Nq>::Zero();
  VectorU<Nq> u_upper = VectorU<Nq>::Zero();

  NodeCosts<Nq>& running(int k) { return nodes[static_cast<std::size_t>(k)]; }
  NodeCosts<Nq>& terminal() { return nodes[static_cast<std::size_t>(N)]; }
  const NodeCosts<Nq>& node(int k) const { return nodes[static_cast<std::size_t>(k)]; }
  // Sets nodes 0..N-1 to `running` and node N to `terminal`.
  void set_costs(const NodeCosts<Nq>& running, const NodeCosts<Nq>& terminal);
};

template <int Nq>
ProblemError validate_problem(const OcpProblem<Nq>& p) noexcept;

}  // namespace generic

// The 7-joint robot.
using OcpProblem = generic::OcpProblem<7>;
inline ProblemError validate_problem(const OcpProblem& p) noexcept { return generic::validate_problem<7>(p); }

}  // namespace solver
