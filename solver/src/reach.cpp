#include "solver/reach.hpp"

#include "solver/iiwa_robot.hpp"

namespace solver {

std::unique_ptr<OcpProblem> make_reach_problem(const ReachOptions& options) {
  auto p = std::make_unique<OcpProblem>();
  p->N = options.N;
  p->dt = 0.03;
  p->x0.setZero();
  p->x0.head<kNq>() << 0.1, 0.7, 0.0, 0.7, -0.5, 1.5, 0.0;

  NodeCosts run;
  run.ee_position_weight = 1.0;
  run.ee_position_target = Vector3(0.45, 0.15, 1.0);
  run.state_weight = 1.0;
  run.state_ref = p->x0;
  run.state_activation.head<kNq>().setConstant(0.01);
  run.state_activation.tail<kNv>().setConstant(0.1);
  run.control_weight = 0.01;
  run.control_ref = options.gravity_q_and_velocity ? ControlReference::GravityQ : ControlReference::GravityQ0;
  run.limits_weight = 50.0;
  iiwa14_state_limits(run.limits_lower, run.limits_upper);
  NodeCosts term = run;
  term.ee_position_weight = 100.0;
  term.control_weight = 0.0;
  if (options.gravity_q_and_velocity) {
    run.ee_velocity_weight = 0.02;
    term.ee_velocity_weight = 2.0;
  }
  p->set_costs(run, term);
  return p;
}

}  // namespace solver
