#include "solver/reach.hpp"

#include <ur5/dynamics.hpp>

#include "solver/generated_robot.hpp"
#include "solver/iiwa_robot.hpp"

namespace solver {

namespace generic {

template <int Nq>
std::unique_ptr<OcpProblem<Nq>> make_reach_problem(const ReachTask<Nq>& task, const ReachOptions& options) {
  auto p = std::make_unique<OcpProblem<Nq>>();
  p->N = options.N;
  p->dt = 0.03;
  p->x0.setZero();
  p->x0.template head<Nq>() = task.q0;

  NodeCosts<Nq> run;
  run.ee_position_weight = 1.0;
  run.ee_position_target = task.target;
  run.state_weight = 1.0;
  run.state_ref = p->x0;
  run.state_activation.template head<Nq>().setConstant(0.01);
  run.state_activation.template tail<Nq>().setConstant(0.1);
  run.control_weight = 0.01;
  run.control_ref = options.gravity_q_and_velocity ? ControlReference::GravityQ : ControlReference::GravityQ0;
  run.limits_weight = 50.0;
  task.limits.state_box(run.limits_lower, run.limits_upper);
  NodeCosts<Nq> term = run;
  term.ee_position_weight = 100.0;
  term.control_weight = 0.0;
  if (options.gravity_q_and_velocity) {
    run.ee_velocity_weight = 0.02;
    term.ee_velocity_weight = 2.0;
  }
  p->set_costs(run, term);
  return p;
}

#define SOLVER_INSTANTIATE(Nq) \
  template std::unique_ptr<OcpProblem<Nq>> make_reach_problem(const ReachTask<Nq>&, const ReachOptions&);
SOLVER_JOINT_COUNTS(SOLVER_INSTANTIATE)
#undef SOLVER_INSTANTIATE

}  // namespace generic

generic::ReachTask<kNq> iiwa14_reach_task() {
  generic::ReachTask<kNq> task;
  task.q0 << 0.1, 0.7, 0.0, 0.7, -0.5, 1.5, 0.0;
  task.target = Vector3(0.45, 0.15, 1.0);
  task.limits = iiwa14_limits();
  return task;
}

generic::ReachTask<6> ur5_reach_task() {
  static_assert(ur5::Model::kNq == 6);
  generic::ReachTask<6> task;
  task.q0 << 0.0, -1.2, 1.4, -1.8, -1.57, 0.0;
  task.target = Vector3(0.4, 0.2, 0.4);
  task.limits = generated_limits<ur5::Model>();
  return task;
}

std::unique_ptr<OcpProblem> make_reach_problem(const ReachOptions& options) {
  return generic::make_reach_problem(iiwa14_reach_task(), options);
}

}  // namespace solver
