// The task's end-effector terms written into the OCP: node k (0..N) of a solver with node step dt gets
// the task's objective over [t0 + k dt, t0 + (k + 1) dt] (task/task.hpp), the terminal node included.
// Called by the MPC between solves; noexcept, no allocation.
#pragma once

#include <solver/fddp.hpp>
#include <task/task.hpp>

namespace control {

namespace generic {
template <int Nq>
solver::Status set_task_costs(solver::generic::FddpSolver<Nq>& s, const task::Task& task, double t0) noexcept;
}  // namespace generic

using generic::set_task_costs;

}  // namespace control
