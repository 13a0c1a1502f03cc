#include "control/task_costs.hpp"

namespace control {

namespace generic {

template <int Nq>
solver::Status set_task_costs(solver::generic::FddpSolver<Nq>& s, const task::Task& task, double t0) noexcept {
  const int N = s.horizon();
  const double dt = s.problem().dt;
  for (int k = 0; k <= N; ++k) {
    const task::EeObjective w = task.objective(t0 + k * dt, dt);
    solver::Status st = s.set_ee_position(k, w.position_weight, w.target);
    if (st != solver::Status::Ok) return st;
    st = s.set_ee_velocity_weight(k, w.velocity_weight);
    if (st != solver::Status::Ok) return st;
  }
  return solver::Status::Ok;
}

#define CONTROL_TASK_COSTS(n) \
  template solver::Status set_task_costs<n>(solver::generic::FddpSolver<n>&, const task::Task&, double) noexcept;
SOLVER_JOINT_COUNTS(CONTROL_TASK_COSTS)
#undef CONTROL_TASK_COSTS

}  // namespace generic

}  // namespace control
