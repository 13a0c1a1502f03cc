#include "solver/problem.hpp"

#include <cmath>
#include <iterator>

namespace solver {

const char* to_string(Status s) noexcept {
  static constexpr const char* kNames[] = {"Ok", "Converged", "MaxIterations",
                                           "Timeout", "NonFinite", "LineSearchFailed",
                                           "RegularisationLimit", "InvalidInput", "NotInitialised"};  // in enumerator order
  const auto i = static_cast<std::size_t>(s);
  return i < std::size(kNames) ? kNames[i] : "Unknown";
}

namespace generic {

template <int Nq>
void OcpProblem<Nq>::set_costs(const NodeCosts<Nq>& running_costs, const NodeCosts<Nq>& terminal_costs) {
  for (int k = 0; k < N; ++k) nodes[static_cast<std::size_t>(k)] = running_costs;
  nodes[static_cast<std::size_t>(N)] = terminal_costs;
}

template <int Nq>
ProblemError validate_problem(const OcpProblem<Nq>& p) noexcept {
  if (p.N < 1 || p.N > kMaxHorizon) return {"N", -1};
  if (!std::isfinite(p.dt) || p.dt <= 0.0) return {"dt", -1};
  if (!p.x0.allFinite()) return {"x0", -1};
  for (int k = 0; k <= p.N; ++k) {
    if (const char* f = validate_node_costs(p.node(k))) return {f, k};
  }
  if (p.has_torque_limits) {
    if (!p.u_lower.allFinite()) return {"torque_limits.lower", -1};
    if (!p.u_upper.allFinite()) return {"torque_limits.upper", -1};
    if ((p.u_lower.array() > p.u_upper.array()).any()) return {"torque_limits.lower>upper", -1};
  }
  return {};
}

#define SOLVER_INSTANTIATE(Nq)                                         \
  template struct OcpProblem<Nq>;                                      \
  template ProblemError validate_problem(const OcpProblem<Nq>&) noexcept;
SOLVER_JOINT_COUNTS(SOLVER_INSTANTIATE)
#undef SOLVER_INSTANTIATE

}  // namespace generic

}  // namespace solver
