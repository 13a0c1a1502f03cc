// The paper's static reaching task on the iiwa 14 (the 'reach-n30' problem of
// shared/reference/reach_public.json, any N): q0 = [0.1, 0.7, 0, 0.7, -0.5, 1.5, 0], target
// (0.45, 0.15, 1.0), dt = 0.03, state regularisation, control regularisation around g(q0), state-limit
// barrier from the URDF limits.
#pragma once

#include <memory>

#include "solver/problem.hpp"

namespace solver {

struct ReachOptions {
  int N = 30;
  bool gravity_q_and_velocity = false;  // 'reach-n30-gravq-vel': u - g(q) reference, ee velocity cost
};
// On the heap (an OcpProblem is ~75 kB).
std::unique_ptr<OcpProblem> make_reach_problem(const ReachOptions& options);

}  // namespace solver
